"""Scenario files: vessel, environment, reference, controller and run length in one YAML."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml

from sim_node.disturbances import Environment, environment_from_dict
from sim_node.vessel_model import ActuatorLimits

from .autopilot import AutopilotParams, autopilot_params_from_dict
from .guidance import GuidanceParams, guidance_params_from_dict
from .trajectory import Reference, reference_from_dict
from .validation import ConfigError, number, reject_unknown, section
from .vessel import VesselParams, vessel_from_dict

_TOP = {"name", "description", "duration_s", "settle_after_s", "control_period_s", "vessel",
        "limits", "initial_state", "disturbances", "reference", "controller", "autopilot"}
_STATE = ("x", "y", "psi", "u", "v", "r")


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    duration_s: float
    settle_after_s: float
    period_s: float
    vessel: VesselParams
    limits: ActuatorLimits
    initial_state: tuple[float, ...]
    environment: Environment
    reference: Reference
    reference_spec: Mapping[str, Any]
    guidance: GuidanceParams
    autopilot: AutopilotParams

    def with_law(self, law: str) -> Scenario:
        return replace(self, guidance=replace(self.guidance, law=law).validated())


def config_dir() -> Path:
    """The package's `config/` folder: the installed share directory, else the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory("heol_usv_ros")) / "config"
        if share.is_dir():
            return share
    except Exception:  # noqa: BLE001 - no ament index (plain pip install, no ROS): use the tree
        pass
    return Path(__file__).resolve().parent.parent / "config"


def resolve_scenario_path(name_or_path: str) -> Path:
    """A YAML path as given, or `config/<name>.yaml`."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    return config_dir() / f"{name_or_path}.yaml"


def load_scenario(name_or_path: str) -> Scenario:
    """Read and validate a scenario; ConfigError names the file and the offending key."""
    path = resolve_scenario_path(name_or_path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read scenario ({exc.strerror})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{path}:{where} malformed YAML ({problem})") from None
    try:
        return scenario_from_dict(section(data, "scenario"), default_name=path.stem)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def scenario_from_dict(data: Mapping[str, Any], default_name: str = "scenario") -> Scenario:
    reject_unknown(data, _TOP, "")
    period = number(data, "control_period_s", default=0.01, lo=0.0, lo_open=True, hi=1.0)
    duration = number(data, "duration_s", lo=0.0, lo_open=True)
    settle = number(data, "settle_after_s", default=0.0, lo=0.0, hi=duration)
    vessel = vessel_from_dict(section(data.get("vessel"), "vessel"))

    lim = section(data.get("limits"), "limits")
    reject_unknown(lim, set(ActuatorLimits.__dataclass_fields__), "limits.")
    # A thruster vessel's limits are its propellers' (each wrench limit taken alone).
    th = vessel.thrusters
    limits = ActuatorLimits(
        surge_force_max=number(lim, "surge_force_max", "limits.",
                               default=th.surge_force_max if th else math.inf, lo=0.0,
                               lo_open=True),
        surge_force_min=number(lim, "surge_force_min", "limits.",
                               default=th.surge_force_min if th else -math.inf, hi=0.0),
        yaw_moment_max=number(lim, "yaw_moment_max", "limits.",
                              default=th.yaw_moment_max if th else math.inf, lo=0.0,
                              lo_open=True),
    )
    init = section(data.get("initial_state"), "initial_state")
    reject_unknown(init, set(_STATE), "initial_state.")
    state = tuple(number(init, k, "initial_state.", default=0.0) for k in _STATE)

    env = environment_from_dict(data.get("disturbances"))
    ref_spec = section(data.get("reference"), "reference")
    reference = reference_from_dict(ref_spec)

    # The controller knows the vessel: its β defaults to β_u, its masses to the vessel's.
    base = GuidanceParams(beta=vessel.beta_u, period_s=period, m_u=vessel.m_u,
                          actuator_lag_s=th.time_constant_s if th else 0.0,
                          surge_force_max=limits.surge_force_max,
                          surge_force_min=limits.surge_force_min if limits.surge_force_min < 0
                          else -math.inf)
    ctrl = dict(section(data.get("controller"), "controller"))
    if "period_s" in ctrl:
        raise ConfigError("controller.period_s: set control_period_s at the top level instead")
    guidance = guidance_params_from_dict(ctrl, base)
    ap_base = AutopilotParams(gamma=vessel.gamma, I_r=vessel.I_r,
                              yaw_moment_max=limits.yaw_moment_max)
    autopilot = autopilot_params_from_dict(section(data.get("autopilot"), "autopilot"), ap_base)
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise ConfigError(f"name: expected a string, got {name!r}")
    return Scenario(
        name=name, description=str(data.get("description", "")), duration_s=duration,
        settle_after_s=settle, period_s=period, vessel=vessel, limits=limits,
        initial_state=state, environment=env, reference=reference, reference_spec=ref_spec,
        guidance=guidance, autopilot=autopilot,
    )
