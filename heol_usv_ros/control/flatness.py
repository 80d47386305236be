"""Flatness of the hovercraft (SPEC §3): (ψ, F_u) <-> (w_x, w_y) with flat output (x, y).

ẍ = F_u cosψ − β ẋ,  ÿ = F_u sinψ − β ẏ: the Brunovský inputs are w = ẍ + i ÿ.
Planar vectors are complex numbers x + iy [world frame `odom`, ENU].
"""

from __future__ import annotations

import math


def wrap_angle(angle: float) -> float:
    """Angle mapped to (−π, π] [rad]."""
    wrapped = math.remainder(angle, math.tau)
    return math.pi if wrapped == -math.pi else wrapped


def q_vector(w: complex, v: complex, beta: float) -> complex:
    """q = w + β v [m/s²]: the acceleration the surge force must produce, world frame."""
    return w + beta * v


def heading_of(q: complex) -> float:
    """ψ = atan2(q_y, q_x) [rad]: the heading that aligns the surge force with q."""
    return math.atan2(q.imag, q.real)


def heading_rate_of(q: complex, q_dot: complex) -> float:
    """d/dt atan2(q_y, q_x) = Im(q̇ q̄) / |q|² [rad/s]: how fast the heading that aligns the
    surge force with q turns, from q [m/s²] and its rate q̇ [m/s³] (0 where q = 0)."""
    n2 = q.real * q.real + q.imag * q.imag
    return (q_dot * q.conjugate()).imag / n2 if n2 > 0.0 else 0.0


def surge_of(q: complex, psi: float) -> float:
    """F_u = q_x cosψ + q_y sinψ [m/s²]: q projected on the heading ψ."""
    return q.real * math.cos(psi) + q.imag * math.sin(psi)


def flat_input_of(F_u: float, psi: float, v: complex, beta: float) -> complex:
    """w = F_u e^{iψ} − β v [m/s²]: the Brunovský inputs produced by (F_u, ψ) at velocity v."""
    return complex(F_u * math.cos(psi), F_u * math.sin(psi)) - beta * v


def heading_follow(q_abs: float, q_noise: float, window_s: float, period_s: float) -> float:
    """The share of the turn toward arg q [0, 1] that ψ* takes in one step of period_s [s]:
    the first-order filter dt / (dt + τ) with τ = (T/2)(σ_q/|q|)² [s], σ_q [m/s²] the
    declared noise of q and T [s] the estimator window (the time over which that noise is
    correlated). arg q carries about σ_q/|q| rad of noise: where q is large (cruise) τ is
    far below a step, where it is small (slowing to rest, holding station) ψ* follows q
    only as fast as its noise allows instead of swinging the bow round on it. 1 (arg q
    itself) for σ_q = 0."""
    if not q_noise > 0.0 or not q_abs > 0.0:
        return 1.0
    tau = 0.5 * window_s * (q_noise / q_abs) ** 2
    return period_s / (period_s + tau)


class HeadingSetpoint:
    """ψ* = atan2(q), unwrapped to be continuous, held while |q| < q_min [m/s²]."""

    def __init__(self, q_min: float = 1e-3):
        if not q_min >= 0.0:
            raise ValueError(f"q_min must be >= 0, got {q_min}")
        self.q_min = q_min
        self.psi_ref: float | None = None

    def reset(self) -> None:
        self.psi_ref = None

    def update(self, q: complex, psi_measured: float, follow: float = 1.0) -> float:
        """The next ψ* [rad]: `follow` [0, 1] of the turn toward arg q (`heading_follow`;
        1: arg q itself); before any usable q, the measured heading is held."""
        last = wrap_angle(psi_measured) if self.psi_ref is None else self.psi_ref
        if abs(q) < self.q_min:
            self.psi_ref = last
        else:  # follow = 1 gives arg q bit for bit: 1.0 · x is x
            self.psi_ref = last + follow * wrap_angle(heading_of(q) - last)
        return self.psi_ref
