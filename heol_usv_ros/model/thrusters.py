"""Twin-propeller vessel (Fossen's Otter): thrust curve, wrench, allocation <-> (T_L, T_R).

Shared by both sides of the contract: the allocator node, and the simulated vessel whose
driver takes a wrench (as Otter drivers do). A static map with the thrusters' limits, not a
control law.

Body frame `base_link` (x forward, y left, z up): the left propeller sits at y = +ℓ, the
right one at y = −ℓ, both pushing along x. Then

    τ_u = T_L + T_R,    τ_r = ℓ (T_R − T_L)    [N, N·m]

(a stronger right propeller turns the bow left, counter-clockwise, τ_r > 0). Each thrust is
limited to [T_min, T_max] with T_min < 0 < T_max (a propeller pushes less astern).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class TwinThrusters:
    """Two fixed propellers at ±arm_m [m] from the centreline.

    thrust_max_n / thrust_min_n [N] per propeller; time_constant_s [s] first-order lag of
    the propeller speed; k_pos / k_neg [N/(rad/s)²] thrust coefficients ahead / astern
    (T = k n|n|, Fossen's Otter: 0.02216/2 and 0.01289/2).
    """

    arm_m: float = 0.395
    thrust_max_n: float = 119.7
    thrust_min_n: float = -66.7
    time_constant_s: float = 0.1
    k_pos: float = 0.02216 / 2
    k_neg: float = 0.01289 / 2

    def validated(self) -> TwinThrusters:
        if not (self.arm_m > 0.0 and math.isfinite(self.arm_m)):
            raise ValueError(f"arm_m: must be a positive distance in m, got {self.arm_m}")
        if not (self.thrust_min_n < 0.0 < self.thrust_max_n
                and math.isfinite(self.thrust_max_n - self.thrust_min_n)):
            raise ValueError(f"thrust limits: need thrust_min_n < 0 < thrust_max_n, got "
                             f"{self.thrust_min_n}, {self.thrust_max_n}")
        if not (self.time_constant_s >= 0.0 and self.k_pos > 0.0 and self.k_neg > 0.0):
            raise ValueError("time_constant_s must be >= 0 and k_pos, k_neg > 0")
        return self

    @property
    def yaw_moment_max(self) -> float:
        """Largest |τ_r| [N·m] the pair can give (one full ahead, the other full astern)."""
        return self.arm_m * (self.thrust_max_n - self.thrust_min_n)

    @property
    def surge_force_max(self) -> float:
        return 2.0 * self.thrust_max_n

    @property
    def surge_force_min(self) -> float:
        return 2.0 * self.thrust_min_n


@dataclass(frozen=True)
class ActuatorLimits:
    """Bounds on the applied commands: τ_u in [surge_force_min, surge_force_max] [N],
    |τ_r| <= yaw_moment_max [N·m]."""

    surge_force_max: float = math.inf
    surge_force_min: float = -math.inf
    yaw_moment_max: float = math.inf

    def clip(self, tau_u: float, tau_r: float) -> tuple[float, float]:
        tau_u = min(self.surge_force_max, max(self.surge_force_min, tau_u))
        tau_r = min(self.yaw_moment_max, max(-self.yaw_moment_max, tau_r))
        return tau_u, tau_r


def wrench(left: float, right: float, th: TwinThrusters) -> tuple[float, float]:
    """(τ_u [N], τ_r [N·m]) of the thrusts (T_L, T_R) [N]."""
    return left + right, th.arm_m * (right - left)


def allocate(tau_u: float, tau_r: float, th: TwinThrusters) -> tuple[float, float]:
    """(T_L, T_R) [N] inside the limits for the wrench (τ_u, τ_r): exact when feasible,
    else yaw first, then surge.

    With common mode s = (T_L + T_R)/2 and differential d = (T_R − T_L)/2 = τ_r/(2ℓ), both
    thrusts are feasible iff T_min + |d| <= s <= T_max − |d|. The yaw moment is kept
    whenever |d| <= (T_max − T_min)/2, and s = τ_u/2 is clipped to what is left; otherwise
    d is clipped and s is the middle of the range (the largest yaw moment there is).
    Non-finite inputs give zero thrust.
    """
    if not (math.isfinite(tau_u) and math.isfinite(tau_r)):
        return 0.0, 0.0
    lo, hi = th.thrust_min_n, th.thrust_max_n
    half_span = 0.5 * (hi - lo)
    d = tau_r / (2.0 * th.arm_m)
    if abs(d) > half_span:
        d = math.copysign(half_span, d)
    s = min(hi - abs(d), max(lo + abs(d), 0.5 * tau_u))
    left, right = s - d, s + d
    # Rounding must not push a thrust out of its range.
    return min(hi, max(lo, left)), min(hi, max(lo, right))


def propeller_speed(thrust: float, th: TwinThrusters) -> float:
    """Propeller speed n [rad/s] giving `thrust` [N] (T = k n|n|), inside the limits."""
    thrust = min(th.thrust_max_n, max(th.thrust_min_n, thrust))
    k = th.k_pos if thrust >= 0.0 else th.k_neg
    return math.copysign(math.sqrt(abs(thrust) / k), thrust)


def thrust_of_speed(n: float, th: TwinThrusters) -> float:
    """Thrust [N] of a propeller turning at n [rad/s]."""
    return (th.k_pos if n >= 0.0 else th.k_neg) * n * abs(n)
