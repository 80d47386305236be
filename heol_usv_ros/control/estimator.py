"""Algebraic estimator of the lumped disturbance F of a second-order homeostat (SPEC §4).

For ζ̈ = w + F over a sliding window of length T (σ = 0 oldest, σ = T newest):

    F̂(t) = 60/T⁵ ∫₀ᵀ (T² − 6Tσ + 6σ²) ζ(t−T+σ) dσ − 30/T⁵ ∫₀ᵀ σ²(T−σ)² w(t−T+σ) dσ

Planar signals are carried as complex numbers ζ = x + i·y: the taps are real, so one
dot product estimates both axes at once and each axis is computed exactly as alone.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

# 3-point Gauss-Legendre is exact up to degree 5: the products integrated below have degree 4.
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(3)


def kernel_zeta(sigma: np.ndarray, T: float) -> np.ndarray:
    """Kernel applied to ζ, 60/T⁵ (T² − 6Tσ + 6σ²) [1/s⁵·s² = s⁻³]."""
    return 60.0 / T**5 * (T * T - 6.0 * T * sigma + 6.0 * sigma * sigma)


def kernel_w(sigma: np.ndarray, T: float) -> np.ndarray:
    """Kernel applied to w, 30/T⁵ σ²(T − σ)² [1/s]."""
    return 30.0 / T**5 * sigma * sigma * (T - sigma) ** 2


def _integrate(f, lo: float, hi: float) -> float:
    half = 0.5 * (hi - lo)
    return float(half * np.dot(_GAUSS_W, f(lo + half * (_GAUSS_X + 1.0))))


def estimator_taps(window_s: float, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Taps (tap_zeta, tap_w) of the discrete estimator, oldest sample first.

    ζ is interpolated piecewise-quadratically over pairs of intervals (N = T/T_s even, N+1
    taps); w is held over each interval (zero-order hold, N taps: the w applied from each
    sample to the next). Each kernel is integrated exactly against that interpolation, so
    F̂ = Σ tap_zeta·ζ − Σ tap_w·w is exact whenever ζ is quadratic and w constant.
    """
    n = window_samples(window_s, period_s)
    T = n * period_s
    h = period_s
    tap_z = np.zeros(n + 1)
    for k in range(0, n, 2):
        s0, s1, s2 = k * h, (k + 1) * h, (k + 2) * h
        # Lagrange basis on (s0, s1, s2), each multiplied by the kernel and integrated.
        basis = (
            lambda s: (s - s1) * (s - s2) / ((s0 - s1) * (s0 - s2)),
            lambda s: (s - s0) * (s - s2) / ((s1 - s0) * (s1 - s2)),
            lambda s: (s - s0) * (s - s1) / ((s2 - s0) * (s2 - s1)),
        )
        for j, lj in enumerate(basis):
            tap_z[k + j] += _integrate(lambda s, lj=lj: kernel_zeta(s, T) * lj(s), s0, s2)
    tap_w = np.array(
        [_integrate(lambda s: kernel_w(s, T), j * h, (j + 1) * h) for j in range(n)]
    )
    return tap_z, tap_w


def window_samples(window_s: float, period_s: float) -> int:
    """Number N of sample intervals in the window; raises ValueError unless N is even ≥ 2."""
    if not (period_s > 0.0 and np.isfinite(period_s)):
        raise ValueError(f"control period must be a positive number of seconds, got {period_s}")
    if not (window_s > 0.0 and np.isfinite(window_s)):
        raise ValueError(f"estimator window must be a positive number of seconds, got {window_s}")
    ratio = window_s / period_s
    n = round(ratio)
    if abs(ratio - n) > 1e-6 * max(1.0, ratio):
        raise ValueError(
            f"estimator window {window_s} s is not a whole number of control periods ({period_s} s)"
        )
    if n < 2 or n % 2:
        raise ValueError(
            f"estimator window must span an even number (>= 2) of control periods, got {n}"
        )
    return n


@dataclass(frozen=True)
class WindowEvent:
    """Why the estimator window restarted (None when it did not)."""

    reason: str


GAP_POLICIES = ("bridge", "hold", "restart")


class AlgebraicEstimator:
    """Sliding-window estimate F̂ of ζ̈ = w + F for a planar (complex) signal ζ.

    Each step: `update(t, zeta)` with the newest sample, read `F_hat`, then
    `push_input(w)` with the w applied from t until the next sample. F̂ is 0 until the
    window first holds N+1 samples of ζ and the N inputs between them.

    A gap (> 1.5 T_s) restarts the window and is reported (SPEC §4). `gap_policy` says what
    F̂ is meanwhile:

    - ``restart``: 0 until the window is full again (SPEC §4 read literally);
    - ``hold``: the last full-window F̂ while the window refills, if the gap is shorter
      than the window (a longer gap, time going back or `reset` give F̂ = 0);
    - ``bridge`` (default): as ``hold``, and a single missed sample (gap ≈ 2 T_s) does not
      restart the window: ζ there is the quadratic through ζ_{k−2}, ζ_{k−1}, ζ_{k+1}
      (−ζ_{k−2}/3 + ζ_{k−1} + ζ_{k+1}/3, exact for quadratic ζ) and w is the input
      applied before, which the vessel held over the missed period.

    Why not ``restart``: with 10 % of odometry lost at random, S2's window restarts about
    a thousand times and F̂ = 0 for a tenth of a second each time; the RMS error grows
    from 5 cm to 31 m. ``hold`` gives 0.15 m and ``bridge`` 0.06 m (see doc/safety.md).
    """

    def __init__(self, window_s: float, period_s: float, gap_factor: float = 1.5,
                 gap_policy: str = "bridge"):
        if gap_policy not in GAP_POLICIES:
            raise ValueError(f"gap_policy {gap_policy!r} is not one of {', '.join(GAP_POLICIES)}")
        self.period_s = float(period_s)
        self.n = window_samples(window_s, period_s)
        self.gap_policy = gap_policy
        tap_z, tap_w = estimator_taps(window_s, period_s)
        self.tap_zeta = tuple(float(v) for v in tap_z)
        self.tap_w = tuple(float(v) for v in tap_w)
        self._max_gap = gap_factor * self.period_s
        self._zeta: deque[complex] = deque(maxlen=self.n + 1)
        self._w: deque[complex] = deque(maxlen=self.n)
        self._t_last: float | None = None
        self._awaiting_input = False
        self._held: complex | None = None
        self.restarts = 0
        self.bridged = 0
        self.F_hat = 0j

    def reset(self) -> None:
        """Empty the window: F̂ is 0 until it has filled again (nothing is held)."""
        self._restart(hold=False)

    def _restart(self, hold: bool) -> None:
        if hold and self.full:
            self._held = self.F_hat
        elif not hold:
            self._held = None
        self._zeta.clear()
        self._w.clear()
        self._t_last = None
        self._awaiting_input = False
        self.F_hat = self._held if self._held is not None else 0j

    @property
    def full(self) -> bool:
        return len(self._zeta) == self.n + 1

    @property
    def live(self) -> bool:
        """True when F̂ is an estimate: the window is full or a full-window F̂ is held."""
        return self.full or self._held is not None

    def update(self, t: float, zeta: complex) -> WindowEvent | None:
        """Add the sample ζ(t) and recompute F̂; returns the reason if the window restarted."""
        event = None
        if self._t_last is not None:
            dt = t - self._t_last
            hold = False
            if dt <= 0.0:
                event = WindowEvent(f"time went backwards or repeated ({dt:+.6f} s)")
            elif self._awaiting_input:
                event = WindowEvent("no input was recorded for the previous sample")
            elif dt > self._max_gap:
                if not self._bridge(dt, zeta):
                    event = WindowEvent(
                        f"gap of {dt:.4f} s in the samples (period {self.period_s} s)")
                    hold = self.gap_policy != "restart" and dt <= self.n * self.period_s
            if event is not None:
                self._restart(hold)
                self.restarts += 1
        self._zeta.append(zeta)
        self._t_last = t
        self._awaiting_input = True
        if len(self._zeta) == self.n + 1:
            # Subtract the newest sample: the taps sum to zero, and far from the origin
            # this keeps the dot product well conditioned.
            acc = 0j
            for c, z in zip(self.tap_zeta, self._zeta):
                acc += c * (z - zeta)
            for c, w in zip(self.tap_w, self._w):
                acc -= c * w
            self.F_hat = acc
            self._held = None
        else:
            self.F_hat = self._held if self._held is not None else 0j
        return event

    def _bridge(self, dt: float, zeta: complex) -> bool:
        """Fill one missed sample (gap ≈ 2 T_s) before ζ(t) is appended; False if it can't."""
        if self.gap_policy != "bridge" or abs(dt - 2.0 * self.period_s) > 0.5 * self.period_s:
            return False
        if len(self._zeta) < 2 or not self._w:
            return False
        z2, z1 = self._zeta[-2], self._zeta[-1]
        self._zeta.append(-z2 / 3.0 + z1 + zeta / 3.0)
        self._w.append(self._w[-1])
        self.bridged += 1
        return True

    def push_input(self, w: complex) -> None:
        """Record the input w applied from the latest sample until the next one."""
        if self._awaiting_input:
            self._w.append(w)
            self._awaiting_input = False


def estimate_naive(zeta: np.ndarray, w: np.ndarray, window_s: float, period_s: float) -> complex:
    """F̂ at the newest sample, recomputing the quadrature from scratch (for benchmarks).

    The straightforward per-sample evaluation the tap form replaces: same numbers, but
    the kernel integrals are redone at every call. `zeta` holds N+1 samples, `w` N inputs.
    """
    tap_z, tap_w = estimator_taps(window_s, period_s)
    return complex(np.dot(tap_z, zeta - zeta[-1]) - np.dot(tap_w, w))
