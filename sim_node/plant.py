"""The plant's part of a scenario file: vessel, limits, initial state, environment, timing.

The simulator reads only these keys; the controller's sections (`controller`, `autopilot`,
`reference`) are the tools' (`heol_usv_ros.tools.scenario`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from heol_usv_ros.config_files import read_yaml, resolve_scenario_path
from heol_usv_ros.model.thrusters import ActuatorLimits
from heol_usv_ros.model.vessel import VesselParams, vessel_from_dict
from heol_usv_ros.validation import ConfigError, number, reject_unknown, section

from .environment import Environment, environment_from_dict

PLANT_KEYS = {"duration_s", "control_period_s", "integration_step_s", "vessel", "limits",
              "initial_state", "disturbances"}
#: The other sections of a scenario file (read by the tools, not by the simulator).
CONTROLLER_KEYS = {"name", "description", "settle_after_s", "reference", "controller",
                   "autopilot"}
STATE_KEYS = ("x", "y", "psi", "u", "v", "r")
MAX_DURATION_S = 1e6  # [s] 11.6 days of simulated time
MAX_SAMPLES = 5e6  # odometry samples of one run (14 h at 100 Hz; about 2 GB of log)
MAX_STEPS = 1e8  # RK4 steps of one run


@dataclass(frozen=True)
class Plant:
    """name of the scenario; period_s [s] odometry (and control) period; duration_s [s];
    integration_step_s [s] the largest RK4 step of the plant (default: the period); the
    vessel, its actuator limits, its initial state (x, y, ψ, u, v, r), its environment."""

    name: str
    period_s: float
    duration_s: float
    integration_step_s: float
    vessel: VesselParams
    limits: ActuatorLimits
    initial_state: tuple[float, ...]
    environment: Environment


def plant_from_dict(data: Mapping[str, Any], default_name: str = "scenario") -> Plant:
    reject_unknown(data, PLANT_KEYS | CONTROLLER_KEYS, "")
    period = number(data, "control_period_s", default=0.01, lo=0.0, lo_open=True, hi=1.0)
    duration = number(data, "duration_s", lo=0.0, lo_open=True, hi=MAX_DURATION_S)
    h_int = number(data, "integration_step_s", default=period, lo=0.0, lo_open=True, hi=period)
    # Sizes bounded before anything is allocated: one log row per sample, RK4 steps.
    if duration / period > MAX_SAMPLES:
        raise ConfigError(f"duration_s: {duration:g} s at control_period_s {period:g} s is "
                          f"{duration / period:.3g} samples, more than {MAX_SAMPLES:.0e}")
    if duration / h_int > MAX_STEPS:
        raise ConfigError(f"integration_step_s: {h_int:g} s over {duration:g} s is "
                          f"{duration / h_int:.3g} RK4 steps, more than {MAX_STEPS:.0e}")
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
    reject_unknown(init, set(STATE_KEYS), "initial_state.")
    state = tuple(number(init, k, "initial_state.", default=0.0, lo=-1e7, hi=1e7)
                  for k in STATE_KEYS)
    env = environment_from_dict(data.get("disturbances"))
    if env.odometry.stamp_jitter_s > 0.5 * period:
        raise ConfigError(f"disturbances.odometry.stamp_jitter_s: {env.odometry.stamp_jitter_s}"
                          f" s must be at most half the period ({period} s)")
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise ConfigError(f"name: expected a string, got {name!r}")
    return Plant(name, period, duration, h_int, vessel, limits, state, env)


def load_plant(name_or_path: str) -> Plant:
    """The plant of a scenario file; ConfigError names the file and the offending key."""
    path = resolve_scenario_path(name_or_path)
    data = read_yaml(path)
    try:
        return plant_from_dict(section(data, "scenario"), path.stem)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
