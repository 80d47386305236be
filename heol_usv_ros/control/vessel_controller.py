"""One vessel's controller: guidance → heading autopilot → allocation, one step per
odometry sample.

The offline simulator, the replay and the benchmarks run this object whole; in the ROS
graph each node hosts one of its stages (the guidance `Guide`, the autopilot `Steer`, the
allocator `Allocate`) and the topics carry what a stage hands the next, stamped with the
odometry it came from. A stage's computation is written here once (test_layers holds it).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from heol_usv_ros.control.autopilot import HeadingAutopilot
from heol_usv_ros.control.command import GuidanceCommand
from heol_usv_ros.control.interface import Guidance
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.model.thrusters import TwinThrusters, allocate


class VesselCommand(NamedTuple):
    """What one step sends to the vessel, for the odometry stamped t [s]: the guidance's
    command (τ_u* [N], ψ* [rad], F̂, ...), the yaw moment τ_r [N·m] and, for a
    twin-propeller vessel, the propeller thrusts (T_L, T_R) [N] (else None)."""

    t: float
    guidance: GuidanceCommand
    tau_r: float
    thrust: tuple[float, float] | None


class Guide:
    """The guidance stage: (τ_u* [N], ψ* [rad], F̂, ...) from an odometry sample and the
    reference, `reference(t)` giving (ζ*, ζ̇*, ζ̈*) at t [s] (complex, world frame)."""

    def __init__(self, guidance: Guidance):
        self.guidance = guidance

    def __call__(self, odom: OdometrySample,
                 reference: Callable[[float], tuple[complex, complex, complex]]
                 ) -> GuidanceCommand:
        t, x, y, psi, u, v, r = odom
        g = self.guidance
        return g.step(t, x, y, psi, u, v, *reference(g.reference_time(t)), r)


class Steer:
    """The heading stage: τ_r [N·m] towards ψ* [rad] from the heading ψ [rad] and yaw rate
    r [rad/s] of the odometry sample stamped t [s]."""

    def __init__(self, autopilot: HeadingAutopilot):
        self.autopilot = autopilot

    def __call__(self, t: float, psi: float, r: float, psi_ref: float) -> float:
        return self.autopilot.step(t, psi, r, psi_ref)


class Allocate:
    """The allocation stage: (τ_u [N], τ_r [N·m]) -> (T_L, T_R) [N] for a twin-propeller
    vessel, None for a vessel that takes the wrench (`thrusters` None)."""

    def __init__(self, thrusters: TwinThrusters | None):
        self.thrusters = thrusters

    def __call__(self, tau_u: float, tau_r: float) -> tuple[float, float] | None:
        return None if self.thrusters is None else allocate(tau_u, tau_r, self.thrusters)


class VesselController:
    """Guidance, heading autopilot and (optional) twin-propeller allocation of one vessel:
    its three stages, run in order on each odometry sample."""

    def __init__(self, guidance: Guidance, autopilot: HeadingAutopilot,
                 thrusters: TwinThrusters | None = None):
        self.guide = Guide(guidance)
        self.steer = Steer(autopilot)
        self.allocate = Allocate(thrusters)

    @property
    def guidance(self) -> Guidance:
        return self.guide.guidance

    @property
    def autopilot(self) -> HeadingAutopilot:
        return self.steer.autopilot

    @property
    def thrusters(self) -> TwinThrusters | None:
        return self.allocate.thrusters

    def step(self, odom: OdometrySample,
             reference: Callable[[float], tuple[complex, complex, complex]]
             ) -> VesselCommand:
        """The three stages in order, for one odometry sample."""
        cmd = self.guide(odom, reference)
        tau_r = self.steer(odom.t, odom.psi, odom.r, cmd.psi_ref)
        return VesselCommand(odom.t, cmd, tau_r, self.allocate(cmd.tau_u, tau_r))
