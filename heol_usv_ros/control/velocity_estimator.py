"""Estimate F̂ of ζ̈ = w + F from the measured velocity (ultra-local model of order 1, SPEC §8).

Read ζ̈ = w + F as d/dt ζ̇ = w + F: with W(t) = ∫ w (the input the vessel got), the signal
y = ζ̇ − W has slope F. F̂ is the least-squares slope of y over the samples of the last
T seconds, at their actual stamps:

    F̂ = Σ (τ_i − τ̄) y_i / Σ (τ_i − τ̄)²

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

import numpy as np

from heol_usv_ros.control.estimator import WindowEvent


def velocity_noise_of_window(window_s: float, period_s: float, velocity_std: float) -> float:
    """Standard deviation [m/s²] of F̂ per axis for white velocity noise σ_v [m/s]."""
    return velocity_std * math.sqrt(12.0 * period_s / window_s**3)


def auto_window(period_s: float, velocity_std: float, fhat_std: float,
                lo_s: float = 0.1, hi_s: float = 2.0) -> float:
    """The shortest window [s] whose F̂ noise is at most `fhat_std` [m/s²] for velocity
    noise σ_v (T³ = 12 T_s σ_v² / σ_F²), within [lo_s, hi_s], rounded up to an even
    number of periods. The lag of F̂ (about T/2) is what a longer window costs."""
    if velocity_std <= 0.0:
        T = lo_s
    else:
        T = (12.0 * period_s * velocity_std**2 / fhat_std**2) ** (1.0 / 3.0)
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

    restarts_on_gap = True

    def __init__(self, window_s: float, period_s: float, lag_s: float = 0.0):
        if not (window_s > 0.0 and period_s > 0.0):
            raise ValueError("window and period must be > 0 s")
        self.window_s = float(window_s)
        self.period_s = float(period_s)
        self.lag_s = float(lag_s)
        cap = int(math.ceil(window_s / period_s)) * 4 + 16
        self._cap = cap
        # Each sample is written twice (i and i + cap): the window is one contiguous slice.
        self._t = np.zeros(2 * cap)
        self._y = np.zeros(2 * cap, dtype=complex)
        self.restarts = 0
        self.bridged = 0
        self.reset()

    def reset(self) -> None:
        """Empty the window and forget the input history: F̂ = 0 until it has refilled."""
        self._head = -1  # index of the newest sample
        self._n = 0  # samples in the buffer
        self._t_last: float | None = None
        self._segments: deque[tuple[float, complex]] = deque()
        self._w = 0j  # input acting at _t_int
        self._wf = 0j  # lagged input at _t_int
        self._t_int: float | None = None  # W is integrated up to here
        self._W = 0j
        self.F_hat = 0j
        self.live = False

    @property
    def full(self) -> bool:
        return self.live

    def apply(self, t0: float, w: complex) -> None:
        """The input w acts from t0 [s] on (until the next `apply`)."""
        if self._segments and t0 < self._segments[-1][0]:
            t0 = self._segments[-1][0]
        self._segments.append((t0, w))

    def _advance(self, t: float) -> None:
        d = t - self._t_int
        if d <= 0.0:
            return
        w = self._w
        if self.lag_s > 0.0:
            decay = math.exp(-d / self.lag_s)
            start = self._wf - w
            self._W += w * d + start * self.lag_s * (1.0 - decay)
            self._wf = w + start * decay
        else:
            self._W += w * d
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
                w, wf = self._w, self._wf
                self.reset()
                self.restarts += 1
                if dt > 0.0:  # what acts on the vessel goes on acting
                    self._segments.extend(segs)
                    self._w, self._wf = w, wf
        if self._t_int is None:
            self._t_int = t
        self._integrate_to(t)
        cap = self._cap
        self._head = (self._head + 1) % cap
        i = self._head
        y = zeta_dot - self._W
        self._t[i] = self._t[i + cap] = t
        self._y[i] = self._y[i + cap] = y
        self._n = min(self._n + 1, cap)
        self._t_last = t
        # The window: the samples of the last T seconds and the newest one at or before
        # t − T (a uniform grid: N + 1 samples, as the position kernel's; uneven stamps:
        # it still spans T). Live once there is such a sample.
        lo = i + cap - self._n + 1
        ts = self._t[lo:i + cap + 1]
        k = int(np.searchsorted(ts, t - self.window_s + 0.25 * self.period_s,
                                side="right")) - 1
        self.live = k >= 0 and ts.size - k >= 3
        if k > 0:
            self._n -= k
            ts = ts[k:]
        if not self.live:
            self.F_hat = 0j
            return event
        ys = self._y[lo + max(k, 0):i + cap + 1] - y
        d = ts - ts.mean()
        # Relative to the newest y (the weights sum to zero: the slope is unchanged), which
        # keeps the dot product well conditioned however large W has grown.
        self.F_hat = complex(np.dot(d, ys) / np.dot(d, d))
        return event
