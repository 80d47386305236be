"""What the actuators deliver of a commanded input (fed to the estimators, SPEC §4)."""

from __future__ import annotations

import math


class FirstOrderLag:
    """w_f with time constant τ [s] behind the commanded w (τ = 0: the command itself).

    Over an interval of length d with w held: w_f(s) = w + (w_f(0) − w) e^(−s/τ).
    `integral(w, d)` is its exact integral over the interval (what the velocity estimator
    accumulates, for any stamps); `delivered(w)` its mean over one period T_s (what a
    zero-order-hold tap of the position estimator integrates). Both keep the end value.
    """

    def __init__(self, time_constant_s: float, period_s: float):
        self.state = 0j
        self.set(time_constant_s, period_s)

    def set(self, time_constant_s: float, period_s: float) -> None:
        self.time_constant_s = float(time_constant_s)
        self.period_s = float(period_s)

    def reset(self) -> None:
        self.state = 0j

    def integral(self, w: complex, d: float) -> complex:
        """∫ w_f over the coming d [s], w being held over it; the state moves to its end."""
        tau = self.time_constant_s
        if tau <= 0.0:
            return w * d
        decay = math.exp(-d / tau)
        start = self.state - w
        self.state = w + start * decay
        return w * d + start * tau * (1.0 - decay)

    def integrals(self, w: complex, d: float) -> tuple[complex, complex]:
        """(∫₀ᵈ w_f ds, ∫₀ᵈ (d − s) w_f ds) over the coming d [s], w held: what w_f adds to
        a velocity and to a position; the state moves to its end."""
        tau = self.time_constant_s
        if tau <= 0.0:
            return w * d, 0.5 * w * d * d
        decay = math.exp(-d / tau)
        start = self.state - w
        self.state = w + start * decay
        first = w * d + start * tau * (1.0 - decay)
        second = 0.5 * w * d * d + start * tau * (d - tau * (1.0 - decay))
        return first, second

    def delivered(self, w: complex) -> complex:
        """Mean of w_f over the coming period, w being held over it."""
        if self.time_constant_s <= 0.0:
            return w
        return self.integral(w, self.period_s) / self.period_s
