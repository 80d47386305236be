"""Estimate F̂ of ζ̈ = w + F from the measured velocity (ultra-local model of order 1, SPEC §8).

Read ζ̈ = w + F as d/dt ζ̇ = w + F: with W(t) = ∫ w (the input the vessel got), the signal
y = ζ̇ − W has slope F. F̂ is the least-squares slope of y over the samples of the last
T seconds, at their actual stamps:

    F̂ = Σ (τ_i − τ̄) y_i / Σ (τ_i − τ̄)² = (n Στy − Στ Σy) / (n Στ² − (Στ)²)

(the sums kept incrementally: O(1) per sample).

On a uniform grid this is the discrete form of SPEC §8's kernel 6/T³ (2σ − T) (the
least-squares slope is what that kernel computes in the continuous limit): one
differentiation instead of the position kernel's two, noise ≈ σ_v √(12 T_s / T³).
Exact for constant F whatever the stamps (jitter, a late or a lost sample), because W is
integrated over the actual times: the input is piecewise constant from the time each
command starts acting (`apply`), through an optional first-order actuator lag.

Planar signals are complex ζ̇ = ẋ + i ẏ [m/s], world frame.
"""

from __future__ import annotations

import math
from collections import deque

from heol_usv_ros.control.actuators import FirstOrderLag
from heol_usv_ros.control.estimator import WindowEvent


def velocity_noise_of_window(window_s: float, period_s: float, velocity_std: float,
                             velocity_period_s: float = 0.0) -> float:
    """Standard deviation [m/s²] of F̂ per axis for velocity noise σ_v [m/s], white from one
    velocity measurement to the next: every sample (period_s [s]) or, when the odometry
    carries a receiver's velocity between its fixes, every `velocity_period_s` [s] (the
    window then holds T / velocity_period_s independent values, not T / period_s)."""
    return velocity_std * math.sqrt(12.0 * max(period_s, velocity_period_s) / window_s**3)


def auto_window(period_s: float, velocity_std: float, fhat_std: float,
                lo_s: float = 0.1, hi_s: float = 2.0, velocity_period_s: float = 0.0) -> float:
    """The shortest window [s] whose F̂ noise is at most `fhat_std` [m/s²] for velocity
    noise σ_v (T³ = 12 T_v σ_v² / σ_F², T_v the period of new velocity measurements: the
    larger of period_s and velocity_period_s), within [lo_s, hi_s], rounded up to an even
    number of periods. The lag of F̂ (about T/2) is what a longer window costs."""
    if velocity_std <= 0.0:
        T = lo_s
    else:
        T_v = max(period_s, velocity_period_s)
        T = (12.0 * T_v * velocity_std**2 / fhat_std**2) ** (1.0 / 3.0)
    T = min(hi_s, max(lo_s, T))
    n = math.ceil(T / period_s - 1e-9)
    n += n % 2
    return n * period_s


class VelocityEstimator:
    """Sliding least-squares slope of y = ζ̇ − ∫w over the last `window_s` seconds.

    Each step: `update(t, zeta_dot)` with the newest sample, read `F_hat`; `apply(t0, w)`
    says that w acts from t0 on (t0 = the stamp, or the stamp plus a known latency). F̂ is
    0 until the samples span the window. Gaps shorter than the window cost nothing; a
    longer gap, or time going back, restarts the window (reported).
    """

    def __init__(self, window_s: float, period_s: float, lag_s: float = 0.0):
        if not (window_s > 0.0 and period_s > 0.0):
            raise ValueError("window and period must be > 0 s")
        self.window_s = float(window_s)
        self.period_s = float(period_s)
        self.lag_s = float(lag_s)
        # The sums are kept incrementally (O(1) per sample) and recomputed from the window
        # about once a window, so that rounding cannot accumulate.
        self._rebase_every = int(math.ceil(window_s / period_s)) + 1
        self.restarts = 0
        self.bridged = 0
        self.reset()

    def reset(self) -> None:
        """Empty the window and forget the input history: F̂ = 0 until it has refilled."""
        self._win: deque[tuple[float, complex]] = deque()  # (t, y) in the window
        self._t_last: float | None = None
        self._origin: tuple[float, complex] | None = None
        self._sums = [0.0, 0.0, 0.0, 0j, 0j]  # n, Στ, Στ², Σy, Στy (τ, y from the origin)
        self._updates = 0
        self._segments: deque[tuple[float, complex]] = deque()
        self._w = 0j  # input acting at _t_int
        self._lag = FirstOrderLag(self.lag_s, self.period_s)  # the input delivered at _t_int
        self._t_int: float | None = None  # W is integrated up to here
        self._W = 0j
        self.F_hat = 0j
        self.live = False

    def _add(self, t: float, y: complex, sign: float) -> None:
        if self._origin is None:
            self._origin = (t, y)
        tau, yy = t - self._origin[0], y - self._origin[1]
        S = self._sums
        S[0] += sign
        S[1] += sign * tau
        S[2] += sign * tau * tau
        S[3] += sign * yy
        S[4] += sign * tau * yy

    def _rebase(self) -> None:
        """Sums recomputed from the window, about its oldest sample (well conditioned
        however far t and W have grown)."""
        self._updates = 0
        self._origin = self._win[0]
        self._sums = [0.0, 0.0, 0.0, 0j, 0j]
        for t, y in self._win:
            self._add(t, y, 1.0)

    def apply(self, t0: float, w: complex) -> None:
        """The input w acts from t0 [s] on (until the next `apply`)."""
        if self._segments and t0 < self._segments[-1][0]:
            t0 = self._segments[-1][0]
        self._segments.append((t0, w))

    def _advance(self, t: float) -> None:
        d = t - self._t_int
        if d <= 0.0:
            return
        self._W += self._lag.integral(self._w, d)
        self._t_int = t

    def _integrate_to(self, t: float) -> None:
        segs = self._segments
        while segs and segs[0][0] <= t:
            t0, w = segs.popleft()
            if t0 > self._t_int:
                self._advance(t0)
            self._w = w
        self._advance(t)

    def update(self, t: float, zeta_dot: complex) -> WindowEvent | None:
        """Add the sample ζ̇(t) and recompute F̂; returns the reason if the window restarted."""
        event = None
        if self._t_last is not None:
            dt = t - self._t_last
            if dt <= 0.0:
                event = WindowEvent(f"time went backwards or repeated ({dt:+.6f} s)")
            elif dt > self.window_s:
                event = WindowEvent(f"gap of {dt:.4f} s in the samples (window "
                                    f"{self.window_s} s)")
            if event is not None:
                segs = list(self._segments)
                w, lag = self._w, self._lag
                self.reset()
                self.restarts += 1
                if dt > 0.0:  # what acts on the vessel goes on acting
                    self._segments.extend(segs)
                    self._w, self._lag = w, lag
        if self._t_int is None:
            self._t_int = t
        self._integrate_to(t)
        y = zeta_dot - self._W
        self._t_last = t
        win = self._win
        win.append((t, y))
        if self._origin is None:
            self._add(t, y, 1.0)
        else:  # `_add` written out: this is the estimator's hot path
            t0, y0 = self._origin
            tau, yy = t - t0, y - y0
            S = self._sums
            S[0] += 1.0
            S[1] += tau
            S[2] += tau * tau
            S[3] += yy
            S[4] += tau * yy
        # The window: the samples of the last T seconds and the newest one at or before
        # t − T (a uniform grid: N + 1 samples, as the position kernel's; uneven stamps:
        # it still spans T). Live once there is such a sample.
        cutoff = t - self.window_s + 0.25 * self.period_s
        while len(win) > 1 and win[1][0] <= cutoff:
            self._add(*win.popleft(), -1.0)
        self.live = win[0][0] <= cutoff and len(win) >= 3
        self._updates += 1
        if self._updates >= self._rebase_every:
            self._rebase()
        if not self.live:
            self.F_hat = 0j
            return event
        n, St, Stt, Sy, Sty = self._sums
        self.F_hat = (n * Sty - St * Sy) / (n * Stt - St * St)
        return event
