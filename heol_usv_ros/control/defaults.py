"""Controller defaults that follow from the vessel: the one place they are derived.

β = β_u (the paper's choice on a non-hovercraft vessel), the masses m_u and I_r, the yaw
damping γ, the actuator limits and, for a thruster vessel, the propeller lag.
"""

from __future__ import annotations

import math
from dataclasses import replace

from heol_usv_ros.control.autopilot import AutopilotParams
from heol_usv_ros.control.controller import ControllerConfig
from heol_usv_ros.control.guidance import GuidanceParams
from heol_usv_ros.control.los import LosParams
from heol_usv_ros.model.thrusters import ActuatorLimits
from heol_usv_ros.model.vessel import VesselParams


def _surge_min(limits: ActuatorLimits) -> float:
    return limits.surge_force_min if limits.surge_force_min < 0.0 else -math.inf


def guidance_defaults(vessel: VesselParams, limits: ActuatorLimits,
                      period_s: float) -> ControllerConfig:
    """Every law's defaults, with the flatness map and limits of this vessel."""
    th = vessel.thrusters
    guidance = GuidanceParams(beta=vessel.beta_u, period_s=period_s, m_u=vessel.m_u,
                              actuator_lag_s=th.time_constant_s if th else 0.0,
                              surge_force_max=limits.surge_force_max,
                              surge_force_min=_surge_min(limits))
    return ControllerConfig(guidance=guidance)


def autopilot_defaults(vessel: VesselParams, limits: ActuatorLimits,
                       odom_latency_s: float = 0.0) -> AutopilotParams:
    """The heading autopilot's yaw damping, inertia, moment limit and propeller lag for
    this vessel, and the odometry latency the guidance is told of."""
    th = vessel.thrusters
    return AutopilotParams(gamma=vessel.gamma, I_r=vessel.I_r,
                           yaw_moment_max=limits.yaw_moment_max,
                           odom_latency_s=odom_latency_s,
                           actuator_lag_s=th.time_constant_s if th else 0.0)


def los_defaults(vessel: VesselParams, guidance: GuidanceParams) -> LosParams:
    """The LOS baseline's β_u, m_u, surge limits and period: those of the vessel's guidance."""
    return LosParams(beta_u=vessel.beta_u, m_u=vessel.m_u,
                     surge_force_max=guidance.surge_force_max,
                     surge_force_min=guidance.surge_force_min, period_s=guidance.period_s)


def los_autopilot(autopilot: AutopilotParams) -> AutopilotParams:
    """The handbook's heading loop for the LOS baseline: the scenario's PD plus an integral."""
    return replace(autopilot, type="pid", k_i=max(autopilot.k_i, 1.0))
