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
from heol_usv_ros.declare import NO_LIMIT, declares_limit
from heol_usv_ros.model.thrusters import ActuatorLimits
from heol_usv_ros.model.vessel import VesselParams


def _surge_max(limits: ActuatorLimits) -> float:
    """The vessel's forward surge limit [N]; NO_LIMIT where it declares none."""
    return min(limits.surge_force_max, NO_LIMIT)


#: [N] what a controller is told for a vessel that declares no reverse thrust (a reverse
#: limit of 0): the top of surge_force_min's declared range, so that the surge force it
#: commands is held at zero astern instead of unbounded.
NO_REVERSE_N = -1e-3


def _surge_min(limits: ActuatorLimits) -> float:
    """The vessel's reverse surge limit [N], negative; −NO_LIMIT where it declares none,
    NO_REVERSE_N where it declares 0 (a boat that cannot go astern)."""
    if limits.surge_force_min == -math.inf:
        return -NO_LIMIT
    return max(-NO_LIMIT, min(limits.surge_force_min, NO_REVERSE_N))


#: [m/s] below this reference speed a vessel that declares its reverse thrust may use it
#: (holding station, the last of a stop); under way it turns toward an aft q instead of
#: backing, so a join from a drifting boat gets no thrust astern and the hold keeps its
#: reverse (the measurements: doc/missions.md).
ASTERN_BELOW_MPS = 0.05


def guidance_defaults(vessel: VesselParams, limits: ActuatorLimits,
                      period_s: float) -> ControllerConfig:
    """Every law's defaults, with the flatness map and limits of this vessel; astern only
    near rest (ASTERN_BELOW_MPS) for a vessel that declares its reverse limit."""
    th = vessel.thrusters
    astern = ASTERN_BELOW_MPS if math.isfinite(limits.surge_force_min) else math.inf
    guidance = GuidanceParams(beta=vessel.beta_u, period_s=period_s, m_u=vessel.m_u,
                              actuator_lag_s=th.time_constant_s if th else 0.0,
                              cg_x_m=vessel.cg_x_m,
                              surge_force_max=_surge_max(limits),
                              surge_force_min=_surge_min(limits),
                              astern_below_mps=astern)
    return ControllerConfig(guidance=guidance)


def autopilot_defaults(vessel: VesselParams, limits: ActuatorLimits,
                       odom_latency_s: float = 0.0) -> AutopilotParams:
    """The heading autopilot's yaw damping, inertia, moment limit and propeller lag for
    this vessel, and the odometry latency the guidance is told of."""
    th = vessel.thrusters
    return AutopilotParams(gamma=vessel.gamma, I_r=vessel.I_r,
                           yaw_moment_max=min(limits.yaw_moment_max, NO_LIMIT),
                           odom_latency_s=odom_latency_s,
                           actuator_lag_s=th.time_constant_s if th else 0.0)


def heading_bound(autopilot: AutopilotParams) -> float:
    """The heading error [rad] at which the heading loop's P term alone asks the whole
    yaw moment, yaw_moment_max / (I_r k_ψ): beyond it the loop cannot answer in proportion
    (inf for a vessel without a yaw limit)."""
    if not declares_limit(autopilot.yaw_moment_max):
        return math.inf
    return autopilot.yaw_moment_max / (autopilot.I_r * autopilot.k_psi)


# The heading error [rad] the estimator leaves to F̂ (the loop's tracking noise and the
# lag the lead does not remove): one angle for every vessel, not a share of the yaw bound,
# which grows when I_r is told too small and lets F̂ chase the slowed loop (the choice
# among 0.15-0.25: doc/history.md).
HEADING_REACH_RAD = 0.2
# Beyond this heading error [rad] the surge force cannot point along q at all (it pushes
# against it) and the yaw-first allocation takes the surge: F̂ is held
# (`GuidanceParams.hold_beyond_rad`). Geometry, not a tuned number.
HOLD_BEYOND_RAD = 0.5 * math.pi
# [s] The time over which F̂'s hull-fixed part is fitted (`GuidanceParams.hull_fit_s`):
# long beside a turn (S3 turns through π in about 20 s), short beside a change of site. Not
# tuned.
HULL_FIT_S = 60.0
# The share of the yaw moment the heading integral may hold (the rest stays for the PD).
INTEGRAL_SHARE = 0.25


def heading_lead(autopilot: AutopilotParams) -> float:
    """The steady lag [s] of the PD heading loop behind a turn, k_r / k_ψ: its law acts on
    the yaw rate r, not on the rate error, so a turn at ψ̇* leaves ψ̃ = (k_r/k_ψ) ψ̇*."""
    return autopilot.k_r / autopilot.k_psi


def integral_bound(autopilot: AutopilotParams) -> float:
    """The heading integral's bound [rad·s] at which k_i ∫ψ̃ asks INTEGRAL_SHARE of the
    yaw moment, yaw_moment_max / (4 I_r k_i)."""
    return INTEGRAL_SHARE * autopilot.yaw_moment_max / (autopilot.I_r * autopilot.k_i)


def with_declared_bounds(controller: ControllerConfig, autopilot: AutopilotParams,
                         given_controller: set[str], given_autopilot: set[str],
                         yaw_first: bool = True) -> tuple[ControllerConfig, AutopilotParams]:
    """For a vessel with a declared yaw limit, where the configuration does not set them:
    the autopilot's heading_error_max (`heading_bound`) and integral_limit
    (`integral_bound`, pid), the guidance's heading_reach_rad (the smaller of that bound
    and HEADING_REACH_RAD), heading_lead_s (`heading_lead`), hull_fit_s (HULL_FIT_S)
    and, for a vessel whose
    thrusts the yaw-first allocation makes (`yaw_first`), hold_beyond_rad
    (HOLD_BEYOND_RAD): there a turn that lags q by over π/2 has the allocation take the
    surge the law asked, which the estimator cannot see; a plain driver delivers it, and
    F̂ read through the turn is worth more than F̂ held (Fossen's Otter, plain driver,
    current 0.4 m/s toward 135°: 2.06 cm without the hold, 7.32 with it). A vessel without one
    (S1, S2) runs SPEC's law as written."""
    if "heading_error_max" not in given_autopilot:
        autopilot = replace(autopilot, heading_error_max=heading_bound(autopilot)).validated()
    if not declares_limit(autopilot.yaw_moment_max):
        if "heading_reach_rad" not in given_controller:
            controller = controller.updated(heading_reach_rad=autopilot.heading_error_max)
        return controller, autopilot
    if (autopilot.type == "pid" and autopilot.k_i > 0.0
            and "integral_limit" not in given_autopilot):
        autopilot = replace(autopilot, integral_limit=integral_bound(autopilot)).validated()
    if "heading_reach_rad" not in given_controller:
        controller = controller.updated(
            heading_reach_rad=min(autopilot.heading_error_max, HEADING_REACH_RAD))
    if "heading_lead_s" not in given_controller and autopilot.type in ("pd", "pid"):
        controller = controller.updated(heading_lead_s=heading_lead(autopilot))
    if "hull_fit_s" not in given_controller:
        controller = controller.updated(hull_fit_s=HULL_FIT_S)
    if "hold_beyond_rad" not in given_controller and yaw_first:
        controller = controller.updated(hold_beyond_rad=HOLD_BEYOND_RAD)
    return controller, autopilot


def los_defaults(vessel: VesselParams, guidance: GuidanceParams) -> LosParams:
    """The LOS baseline's β_u, m_u, surge limits and period: those the vessel's guidance is
    told (the vessel's own by default), so that a campaign telling the controllers a wrong
    mass or damping tells the baseline the same."""
    return LosParams(beta_u=guidance.beta, m_u=guidance.m_u,
                     surge_force_max=guidance.surge_force_max,
                     surge_force_min=guidance.surge_force_min, period_s=guidance.period_s)


def los_autopilot(autopilot: AutopilotParams) -> AutopilotParams:
    """The handbook's heading loop for the LOS baseline: the scenario's PD plus an integral
    (the scenario's PID as it is)."""
    return replace(autopilot, type="pid", k_i=max(autopilot.k_i, 1.0))
