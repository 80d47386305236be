"""Measured position blended with the integrated measured velocity (declared sensor noise).

K_p e sees the position noise unfiltered: with standalone GNSS (0.5 m) that is 0.5 m/s²
on w, ψ* swings and the propellers saturate. The odometry's velocity (Doppler, DVL, the
driver's own filter) is far quieter, and its integral is a position whose error grows
only slowly. The steady-state Kalman filter of the random walk ζ_k = ζ_{k−1} + ζ̇ Δt
blends the two:

    ζ⁻ = ζ̂_{k−1} + ½ (ζ̇_{k−1} + ζ̇_k) Δt,   ζ̂_k = ζ⁻ + K (ζ_k − ζ⁻)

with Q = (σ_v Δt)², R = σ_p², P⁻ = (Q + √(Q² + 4QR))/2, K = P⁻/(P⁻ + R) for each actual
Δt (uneven stamps, a gap: K grows towards 1). Its time constant is about Δt/K: 0.7 s for
RTK (0.02 m, 0.03 m/s at 100 Hz), 17 s for standalone GNSS. It removes white position
noise, not a slowly wandering GNSS bias (nothing on board can), and it trusts the
velocity: a velocity bias b becomes a position bias b Δt/K.
"""

from __future__ import annotations

import math


def blend_gain(position_std: float, velocity_std: float, dt: float) -> float:
    """Steady-state Kalman gain K ∈ (0, 1] of the position for a step of dt [s], position
    noise σ_p [m] and velocity noise σ_v [m/s] (σ_v = 0 with σ_p > 0: the velocity is
    exact and K = 0)."""
    R = position_std * position_std
    if R <= 0.0:
        return 1.0
    Q = (velocity_std * dt) ** 2
    P = 0.5 * (Q + math.sqrt(Q * Q + 4.0 * Q * R))
    return P / (P + R)


class PositionFilter:
    """ζ̂ from (t, ζ, ζ̇) samples, planar complex [m], [m/s]; σ_p = 0: ζ̂ = ζ."""

    def __init__(self, position_std: float, velocity_std: float):
        self.position_std = float(position_std)
        self.velocity_std = float(velocity_std)
        self.reset()

    def reset(self) -> None:
        self._t: float | None = None
        self._zeta = 0j
        self._zeta_dot = 0j

    def update(self, t: float, zeta: complex, zeta_dot: complex) -> complex:
        """The filtered position at t [s] from the measured ζ [m] and ζ̇ [m/s]."""
        if self.position_std <= 0.0:
            return zeta
        dt = None if self._t is None else t - self._t
        if dt is None or dt <= 0.0:
            estimate = zeta  # first sample, or time went back: start over from it
        else:
            predicted = self._zeta + 0.5 * (self._zeta_dot + zeta_dot) * dt
            K = blend_gain(self.position_std, self.velocity_std, dt)
            estimate = predicted + K * (zeta - predicted)
        self._t, self._zeta, self._zeta_dot = t, estimate, zeta_dot
        return estimate
