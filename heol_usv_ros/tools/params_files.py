"""ROS 2 params files derived from a scenario, so that nodes and `simulate` agree.

Keys are `/**/NODE` so the file applies in any namespace (`-r __ns:=/usv1`); there is no
`/**:` section, so that `--params-file F -p key:=value` overrides the file (see
`scenario_params`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from typing import Any

import yaml

from heol_usv_ros.control.defaults import los_defaults
from heol_usv_ros.control.reference import END_MARGIN_S, SAMPLE_PERIOD_S
from heol_usv_ros.model.vessel import otter_cg_x
from heol_usv_ros.tools.scenario import Scenario


def _finite(d: dict[str, Any]) -> dict[str, Any]:
    # An infinite limit is the node's default; YAML infinities are not portable to rcl.
    return {k: v for k, v in d.items() if not (isinstance(v, float) and math.isinf(v))}


def _plain(value: Any) -> Any:
    """A mapping of a YAML file as plain lists, dicts and floats (for safe_dump)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def reference_params(spec: dict[str, Any], initial_state=None) -> dict[str, Any]:
    """Trajectory-node parameters from a scenario's reference mapping (a scripted mission:
    its mapping as YAML and the state it is planned from, `type: script`)."""
    if spec["type"] == "mission":
        return {"type": "script", "script": json.dumps(_plain(spec)),
                "script_start": [float(c) for c in initial_state[:5]]}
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


#: The odometry adapters `heol-usv params --boat --adapter` writes a section for.
ADAPTERS = ("none", "gnss_odometry", "ned_odometry")


def adapter_section(scenario: Scenario, adapter: str) -> dict[str, Any]:
    """The adapter's parameters from the scenario's declared sensor noise (the receiver's
    and the IMU's; the topics at their defaults, listed so that they are found and
    remapped): the covariances where the driver gives none, the GNSS jump gate's floor."""
    from heol_usv_ros.contract import parameters

    noise = scenario.environment.noise
    declared = scenario.controller.node_values()
    # What the guidance is told about the boat's sensors first, the scenario's noise next.
    position_std = declared.get("position_std") or noise.position_std
    if adapter == "gnss_odometry":
        topics = {p.name: p.default for p in parameters.GNSS_ODOMETRY
                  if p.name in ("fix_topic", "imu_topic", "velocity_topic", "velocity_type",
                                "publish_on")}
        return {**topics, "fix_std_m": position_std,
                "velocity_std_mps": declared.get("velocity_std") or noise.velocity_std,
                "heading_std_rad": noise.heading_std, "yaw_rate_std_rps": noise.yaw_rate_std}
    if adapter == "ned_odometry":
        return {"input_topic": "ned/odom", "fix_std_m": position_std}
    return {}


def scenario_params(scenario: Scenario, scenario_ref: str, mode: str = "lockstep",
                    boat: bool = False, adapter: str = "none") -> dict[str, Any]:
    """The params mapping for sim, guidance, autopilot and trajectory of a scenario.
    `boat`: for the vessel itself (launch/boat.launch.py): no simulator, the wall clock,
    every node disarmed at start, the reference starting when the trajectory node does;
    `adapter`: and a section for that odometry adapter (`adapter_section`)."""
    # The simulated scenarios arm at start; on a vessel the nodes start disarmed.
    armed = not boat
    ctrl = scenario.controller
    guidance = {"law": ctrl.law, **_finite(ctrl.node_values()), "armed": armed}
    vessel = scenario.vessel
    declared = {}
    if boat and vessel.dynamics == "3dof" and vessel.payload_kg > 0.0 and \
            not guidance.get("cg_x_m"):
        # An Otter scenario's 3-DOF plant leaves the CG couplings out; the boat has them.
        declared = {"cg_x_m": otter_cg_x(vessel.payload_kg)}
    guidance.update(declared)
    autopilot = {**_finite(asdict(scenario.autopilot)), "armed": armed}
    trajectory = reference_params(dict(scenario.reference_spec), scenario.initial_state)
    if boat:
        trajectory.update(duration_s=float(scenario.duration_s + END_MARGIN_S),
                          sample_period_s=SAMPLE_PERIOD_S, start_now=True)
    else:
        trajectory.update(duration_s=float(scenario.duration_s + END_MARGIN_S),
                          sample_period_s=SAMPLE_PERIOD_S, start_now=False,
                          start_time_s=0.0)
    sim = {"scenario": scenario_ref, "mode": mode}
    sections = {
        "sim": sim, "guidance": guidance, "autopilot": autopilot, "trajectory": trajectory,
        # The baselines, for `guidance_flatness_pid` and `guidance_los` on the same vessel.
        "flatness_pid_guidance": {**_finite(ctrl.node_values("pid")), **declared,
                                  "armed": armed},
        "los_guidance": {**_finite(asdict(los_defaults(scenario.vessel, ctrl.guidance))),
                         "armed": armed},
        "recorder": {},
    }
    if boat:
        del sections["sim"]
        if adapter != "none":
            sections[adapter] = adapter_section(scenario, adapter)
    th = scenario.vessel.thrusters
    if scenario.vessel.through_allocator:  # as on the boat
        if not boat:
            sim["command_input"] = "thrusters"
        sections["allocator"] = {"arm_m": th.arm_m, "thrust_max_n": th.thrust_max_n,
                                 "thrust_min_n": th.thrust_min_n}
    # One section per node and no `/**:` section: rcl lets a node's own section win over
    # the wildcard one wherever it appears, and `-p key:=value` lands in the wildcard, so a
    # `/**:` section here would make every `-p` after this file silently lose.
    return {f"/**/{node}": {"ros__parameters": {"use_sim_time": not boat, **values}}
            for node, values in sections.items()}


def dump_params(params: dict[str, Any], header: str = "") -> str:
    body = yaml.safe_dump(params, sort_keys=False, default_flow_style=False)
    return (f"# {header}\n" if header else "") + body
