"""What a vessel declares to the mission layer, and the turns that follow (ROS-free)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from heol_usv_ros.declare import declared
from heol_usv_ros.validation import require_declared

#: [s] the default lead-in is this long at the cruise speed (the boat's settling time
#: onto a line after a turn, with margin)
SETTLING_S = 5.0


@dataclass(frozen=True)
class MissionLimits:
    """The vessel's declared limits and the mission's allowances (the trajectory node's
    `mission_*` parameters)."""

    mission_speed_mps: float = declared(
        1.0, "missions: cruise speed along the lines and legs [m/s]", 0.01, 20.0)
    mission_accel_mps2: float = declared(
        0.1, "missions: peak surge acceleration of each change of speed [m/s^2] (keep it "
        "within a share of what the surge force gives beyond the drag: 60 % by default in "
        "heol-usv params --boat)", 1e-3, 10.0)
    mission_turn_accel_mps2: float = declared(
        0.1, "missions: largest lateral acceleration speed^2 * curvature in turns and joins "
        "[m/s^2]", 1e-3, 10.0)
    mission_yaw_rate_max_rps: float = declared(
        0.1, "missions: largest yaw rate the turns ask for [rad/s] (a share of what the "
        "yaw moment gives; the default: about a quarter of the Otter's, at which HEOL keeps "
        "it within 2 cm through a turn)", 1e-3, 10.0)
    mission_yaw_accel_max_rps2: float = declared(
        0.02, "missions: largest yaw acceleration the turns ask for [rad/s^2]: sets how "
        "fast the curvature builds up (clothoids)", 1e-4, 100.0)
    mission_lead_in_m: float = declared(
        0.0, "missions: straight run on each survey line's extension before it starts [m] "
        f"(0: {SETTLING_S:g} s at the cruise speed, the boat's settling distance)",
        0.0, 1e4)
    mission_run_out_m: float = declared(
        2.0, "missions: straight run on each survey line's extension after it ends, before "
        "the turn [m]", 0.0, 1e4)
    mission_turn_allowance_m: float = declared(
        6.0, "missions: the reference never leaves the survey lines (extended) by more than "
        "this [m]; a survey whose turns would is refused", 0.1, 1e4)
    mission_turn_radius_m: float = declared(
        0.0, "missions: radius of a route's corner turns [m] (0: the tightest the limits "
        "allow); survey turns are always the tightest", 0.0, 1e4)

    def validated(self) -> MissionLimits:
        require_declared(self)
        return self

    @property
    def lead_in_m(self) -> float:
        return self.mission_lead_in_m or SETTLING_S * self.mission_speed_mps

    def turn_curvature(self, speed: float | None = None) -> float:
        """Largest curvature [1/m] at `speed` (the cruise speed by default): the yaw rate
        v κ and the lateral acceleration v² κ within their limits."""
        v = speed or self.mission_speed_mps
        return min(self.mission_yaw_rate_max_rps / v, self.mission_turn_accel_mps2 / (v * v))

    def sharpness(self, speed: float | None = None) -> float:
        """Largest dκ/ds [1/m²] at `speed`: the yaw acceleration v² dκ/ds within its
        limit."""
        v = speed or self.mission_speed_mps
        return self.mission_yaw_accel_max_rps2 / (v * v)

    def turn_radius_m(self) -> float:
        return 1.0 / self.turn_curvature()


def limits_from(values: dict) -> MissionLimits:
    """MissionLimits from a node's parameter values (ConfigError naming a bad one)."""
    return MissionLimits(**{k: values[k] for k in MissionLimits.__dataclass_fields__}
                         ).validated()


def is_finite_limits(m: MissionLimits) -> bool:
    return all(math.isfinite(getattr(m, k)) for k in m.__dataclass_fields__)
