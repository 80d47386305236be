"""Controller defaults that follow from the vessel: the one place they are derived.

β = β_u (the paper's choice on a non-hovercraft vessel), the masses m_u and I_r, the yaw
damping γ, the actuator limits and, for a thruster vessel, the propeller lag; and the
bounds that protect HEOL from noise and runaway, from the declared limits alone (no number
read off a run): F̂ within the thrust's authority (`laws.Ipd.authority`), the heading
error within the yaw moment's (`heading_bound`), the estimator told only what a heading
within that bound gives (`GuidanceParams.heading_reach_rad`).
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


def heading_bound(autopilot: AutopilotParams) -> float:
    """The heading error [rad] at which the heading loop's P term alone asks the whole
    yaw moment, yaw_moment_max / (I_r k_ψ): beyond it the loop cannot answer in proportion
    (inf for a vessel without a yaw limit)."""
    return autopilot.yaw_moment_max / (autopilot.I_r * autopilot.k_psi)


def with_declared_bounds(controller: ControllerConfig, autopilot: AutopilotParams,
                         given_controller: set[str], given_autopilot: set[str]
                         ) -> tuple[ControllerConfig, AutopilotParams]:
    """The autopilot's heading_error_max and the guidance's heading_reach_rad from the
    declared yaw limit (`heading_bound`), where the configuration does not set them."""
    if "heading_error_max" not in given_autopilot:
        autopilot = replace(autopilot, heading_error_max=heading_bound(autopilot)).validated()
    if "heading_reach_rad" not in given_controller:
        controller = controller.updated(heading_reach_rad=autopilot.heading_error_max)
    return controller, autopilot


def los_defaults(vessel: VesselParams, guidance: GuidanceParams) -> LosParams:
    """The LOS baseline's β_u, m_u, surge limits and period: those the vessel's guidance is
    told (the vessel's own by default), so that a campaign telling the controllers a wrong
    mass or damping tells the baseline the same."""
    return LosParams(beta_u=guidance.beta, m_u=guidance.m_u,
                     surge_force_max=guidance.surge_force_max,
                     surge_force_min=guidance.surge_force_min, period_s=guidance.period_s)


def los_autopilot(autopilot: AutopilotParams) -> AutopilotParams:
    """The handbook's heading loop for the LOS baseline: the scenario's PD plus an integral."""
    return replace(autopilot, type="pid", k_i=max(autopilot.k_i, 1.0))
