"""One vessel's controller: guidance → heading autopilot → allocation, one step per
odometry sample.

The offline simulator, the replay and the benchmarks run this object whole. In the ROS
graph the nodes do not host it yet (issue 37): guidance, autopilot and allocator call the
core pieces its stages (`guide`, `steer`, `allocate`) call, and the topics carry what a
stage hands the next, stamped with the odometry it came from.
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


class VesselController:
    """Guidance, heading autopilot and (optional) twin-propeller allocation of one vessel.

    `reference(t)` gives (ζ*, ζ̇*, ζ̈*) at t [s], complex [m, m/s, m/s²], world frame.
    """

    def __init__(self, guidance: Guidance, autopilot: HeadingAutopilot,
                 thrusters: TwinThrusters | None = None):
        self.guidance = guidance
        self.autopilot = autopilot
        self.thrusters = thrusters

    def guide(self, odom: OdometrySample,
              reference: Callable[[float], tuple[complex, complex, complex]]
              ) -> GuidanceCommand:
        """The guidance stage: (τ_u*, ψ*) from the sample and the reference."""
        t, x, y, psi, u, v, r = odom
        g = self.guidance
        return g.step(t, x, y, psi, u, v, *reference(g.reference_time(t)), r)

    def steer(self, odom: OdometrySample, psi_ref: float) -> float:
        """The heading stage: τ_r [N·m] towards ψ* [rad] from the sample's ψ, r."""
        return self.autopilot.step(odom.t, odom.psi, odom.r, psi_ref)

    def allocate(self, tau_u: float, tau_r: float) -> tuple[float, float] | None:
        """The allocation stage: (T_L, T_R) [N], or None for a vessel taking the wrench."""
        return None if self.thrusters is None else allocate(tau_u, tau_r, self.thrusters)

    def step(self, odom: OdometrySample,
             reference: Callable[[float], tuple[complex, complex, complex]]
             ) -> VesselCommand:
        """The three stages in order, for one odometry sample."""
        cmd = self.guide(odom, reference)
        tau_r = self.steer(odom, cmd.psi_ref)
        return VesselCommand(odom.t, cmd, tau_r, self.allocate(cmd.tau_u, tau_r))
