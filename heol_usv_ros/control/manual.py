"""Manual override: who drives the propellers, the guidance or the operator (issue 38).

The operator's command (a wrench, or a joystick with its dead-man button held) takes the
boat at once, over the guidance; the boat stays manual until the operator asks for
automatic again. An operator gone quiet for `timeout_s` (the dead-man) gets zero thrust,
never the guidance back. ROS-free: the allocator node feeds it and applies what it says.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

AUTOMATIC, MANUAL = "automatic", "manual"


@dataclass(frozen=True)
class JoyMapping:
    """Which joystick axes and button drive the boat: surge [N] = axis × the surge the
    propellers give that way, yaw moment [N·m] = axis × the yaw moment they give (axes in
    [-1, 1], as sensor_msgs/Joy has them); nothing while `deadman_button` is not held."""

    surge_axis: int = 1
    yaw_axis: int = 3
    deadman_button: int = 4


def joy_wrench(axes: list[float], buttons: list[int], mapping: JoyMapping,
               surge_max: float, surge_min: float, yaw_max: float
               ) -> tuple[float, float] | None:
    """(τ_u [N], τ_r [N·m]) a joystick message asks, or None while its dead-man button is
    not held (or the message lacks the axes or button, or carries NaN). surge_min < 0 is
    the surge astern the propellers give, surge_max > 0 ahead, yaw_max > 0."""
    m = mapping
    if max(m.surge_axis, m.yaw_axis) >= len(axes) or m.deadman_button >= len(buttons):
        return None
    if not buttons[m.deadman_button]:
        return None
    a_u, a_r = axes[m.surge_axis], axes[m.yaw_axis]
    if not (math.isfinite(a_u) and math.isfinite(a_r)):
        return None
    a_u, a_r = min(1.0, max(-1.0, a_u)), min(1.0, max(-1.0, a_r))
    return (a_u * surge_max if a_u >= 0.0 else -a_u * surge_min), a_r * yaw_max


class ManualOverride:
    """AUTOMATIC until an operator command comes, then MANUAL until `release()`.

    `command(now_s)`: None in AUTOMATIC (the guidance's commands apply); in MANUAL the
    operator's last command, or (0, 0) once it is older than `timeout_s` (`dead(now_s)`).
    Times [s] on one monotonic clock."""

    def __init__(self, timeout_s: float) -> None:
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f"manual_timeout_s: a time > 0 s, got {timeout_s}")
        self.timeout_s = timeout_s
        self.state = AUTOMATIC
        self._last: tuple[float, float, float] | None = None  # (t, τ_u, τ_r)

    def take(self, now_s: float, tau_u: float, tau_r: float) -> None:
        """An operator command: the boat is manual from now."""
        self.state = MANUAL
        self._last = (now_s, tau_u, tau_r)

    def hold(self) -> None:
        """Manual asked with no command yet (a service call): zero thrust until one comes."""
        if self.state != MANUAL:
            self.state, self._last = MANUAL, None

    def release(self) -> None:
        """Back to automatic: only on the operator's request."""
        self.state, self._last = AUTOMATIC, None

    def dead(self, now_s: float) -> bool:
        """Manual and no operator command for over timeout_s (or none yet)."""
        return self.state == MANUAL and (self._last is None
                                         or now_s - self._last[0] > self.timeout_s)

    def command(self, now_s: float) -> tuple[float, float] | None:
        if self.state != MANUAL:
            return None
        if self.dead(now_s):
            return 0.0, 0.0
        return self._last[1], self._last[2]
