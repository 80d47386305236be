"""ROS 2 params files derived from a scenario, so that nodes and `simulate` agree.

Keys are `/**/NODE` so the file applies in any namespace (`-r __ns:=/usv1`).
"""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

import yaml

from heol_usv_ros.control.defaults import los_defaults
from heol_usv_ros.control.reference import END_MARGIN_S, SAMPLE_PERIOD_S
from heol_usv_ros.tools.scenario import Scenario


def _finite(d: dict[str, Any]) -> dict[str, Any]:
    # An infinite limit is the node's default; YAML infinities are not portable to rcl.
    return {k: v for k, v in d.items() if not (isinstance(v, float) and math.isinf(v))}


def reference_params(spec: dict[str, Any]) -> dict[str, Any]:
    """Trajectory-node parameters from a scenario's reference mapping."""
    out: dict[str, Any] = {"type": spec["type"]}
    for key, value in spec.items():
        if key == "type":
            continue
        if key == "points":
            out[key] = [float(c) for pt in value for c in pt]
        elif isinstance(value, (list, tuple)):
            out[key] = [float(c) for c in value]
        else:
            out[key] = float(value)
    return out


def scenario_params(scenario: Scenario, scenario_ref: str, mode: str = "lockstep"
                    ) -> dict[str, Any]:
    """The params mapping for sim, guidance, autopilot and trajectory of a scenario."""
    # The simulated scenarios arm at start; on a vessel the nodes start disarmed.
    ctrl = scenario.controller
    guidance = {"law": ctrl.law, **_finite(ctrl.node_values()), "armed": True}
    autopilot = {**_finite(asdict(scenario.autopilot)), "armed": True}
    trajectory = reference_params(dict(scenario.reference_spec))
    trajectory.update(duration_s=float(scenario.duration_s + END_MARGIN_S),
                      sample_period_s=SAMPLE_PERIOD_S, start_now=False, start_time_s=0.0)
    sim = {"scenario": scenario_ref, "mode": mode}
    out = {
        "/**": {"ros__parameters": {"use_sim_time": True}},
        "/**/sim": {"ros__parameters": sim},
        "/**/guidance": {"ros__parameters": guidance},
        "/**/autopilot": {"ros__parameters": autopilot},
        "/**/trajectory": {"ros__parameters": trajectory},
    }
    # The baselines, for `guidance_flatness_pid` and `guidance_los` on the same vessel.
    out["/**/flatness_pid_guidance"] = {"ros__parameters": {
        **_finite(ctrl.node_values("pid")), "armed": True}}
    los = los_defaults(scenario.vessel, ctrl.guidance)
    out["/**/los_guidance"] = {"ros__parameters": {**_finite(asdict(los)), "armed": True}}
    th = scenario.vessel.thrusters
    if th is not None:  # driven through the allocator, as on the boat
        sim["command_input"] = "thrusters"
        out["/**/allocator"] = {"ros__parameters": {
            "arm_m": th.arm_m, "thrust_max_n": th.thrust_max_n,
            "thrust_min_n": th.thrust_min_n}}
    return out


def dump_params(params: dict[str, Any], header: str = "") -> str:
    body = yaml.safe_dump(params, sort_keys=False, default_flow_style=False)
    return (f"# {header}\n" if header else "") + body
