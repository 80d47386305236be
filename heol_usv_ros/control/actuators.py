"""What the actuators deliver of a commanded input (fed to the estimators, SPEC §4)."""

from __future__ import annotations

import math


class FirstOrderLag:
    """w_f with time constant τ [s] behind the commanded w, sampled every T_s [s].

    Over one period with w held: w_f(s) = w + (w_f(0) − w) e^(−s/τ); `delivered(w)` returns
    its mean over the period (what a zero-order-hold estimator tap integrates) and keeps its
    end value. τ = 0: the command itself.
    """

    def __init__(self, time_constant_s: float, period_s: float):
        self.state = 0j
        self.set(time_constant_s, period_s)

    def set(self, time_constant_s: float, period_s: float) -> None:
        if time_constant_s > 0.0:
            decay = math.exp(-period_s / time_constant_s)
            self._coef: tuple[float, float] | None = (
                decay, time_constant_s / period_s * (1.0 - decay))
        else:
            self._coef = None

    def reset(self) -> None:
        self.state = 0j

    def delivered(self, w: complex) -> complex:
        """Mean of w_f over the coming period, w being held over it."""
        if self._coef is None:
            return w
        decay, mean = self._coef
        start = self.state - w
        self.state = w + start * decay
        return w + start * mean
