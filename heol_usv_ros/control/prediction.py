"""State predicted over a known odometry latency from the inputs already sent (a Smith
predictor), for the heading loop.

A sample stamped t reaches the autopilot L seconds late, and the yaw moment computed from
it acts from t + L. The heading loop then closes on a heading L seconds old: with the
Otter's double pole at −3 rad/s, 0.1 s of latency costs about 35° of phase margin. The
yaw moments already sent but not yet visible in the odometry are known (they act from
the stamps t_i + L of the samples they were computed from), so ψ and r at t + L follow
from the model ṙ = Γ_r − γ r and the propellers' first-order lag:

    r(t + L) = r + ∫ (Γ_d − γ r),   ψ(t + L) = ψ + r L + ∫∫ (Γ_d − γ r)

with Γ_d the delivered yaw acceleration [rad/s²]. The Munk moment c u v is left out, as
the autopilot law leaves it out. The guidance predicts ζ, ζ̇ the same way from the flat
inputs w it has sent (ζ̈ = w + F, no damping), F̂ added (`guidance.py`).
"""

from __future__ import annotations

from collections import deque

from heol_usv_ros.control.actuators import FirstOrderLag


class Predictor:
    """(position, rate) at stamp + `latency_s` of ẍ = a_d − γ ẋ, a_d the commanded
    acceleration through the actuators' first-order lag.

    `predict(t, x, v)` for the sample stamped t, then `applied(t + latency_s, a)` with the
    acceleration computed from it. Real (heading) or complex (planar) values alike."""

    def __init__(self, latency_s: float, lag_s: float = 0.0, gamma: float = 0.0):
        self.latency_s = float(latency_s)
        self.lag_s = float(lag_s)
        self.gamma = float(gamma)
        self.reset()

    def reset(self) -> None:
        self._segments: deque[tuple[float, complex]] = deque()  # (t from which a acts, a)
        self._lag = FirstOrderLag(self.lag_s, 1.0)  # the delivered acceleration at _t
        self._a_now: complex = 0.0  # the command acting at _t
        self._t: float | None = None

    def applied(self, t0: float, a: complex) -> None:
        """The acceleration a acts from t0 [s] on. The history is kept only as far back as
        the latest `predict` (its sample's stamp): call `predict` once per sample. Without
        latency nothing is kept (nothing reads it)."""
        if self.latency_s <= 0.0:
            return
        if self._segments and t0 < self._segments[-1][0]:
            t0 = self._segments[-1][0]
        self._segments.append((t0, a))

    def _commit(self, t: float) -> None:
        """Move the delivered acceleration to time t (the segments that began by t)."""
        if self._t is None or t < self._t:
            self._t = t
        segs, lag = self._segments, self._lag
        while segs and segs[0][0] <= t:
            t0, a = segs.popleft()
            if t0 > self._t:
                lag.integral(self._a_now, t0 - self._t)
                self._t = t0
            self._a_now = a
        if t > self._t:
            lag.integral(self._a_now, t - self._t)
            self._t = t

    def predict(self, t: float, x: complex, v: complex) -> tuple[complex, complex]:
        """(x, v) at t + latency_s from the sample (x, v) stamped t [s]."""
        L = self.latency_s
        if L <= 0.0:
            return x, v
        self._commit(t)
        lag = FirstOrderLag(self.lag_s, 1.0)
        lag.state = self._lag.state
        g = self.gamma
        now, a, end = t, self._a_now, t + L
        for t0, a_next in self._segments:
            if t0 >= end:
                break
            if t0 > now:
                x, v = _advance(x, v, lag, a, t0 - now, g)
                now = t0
            a = a_next
        return _advance(x, v, lag, a, end - now, g)


class HeadingPredictor(Predictor):
    """ψ [rad], r [rad/s] at stamp + `latency_s` from the yaw accelerations Γ [rad/s²]
    commanded since."""

    def predict(self, t: float, psi: float, r: float) -> tuple[float, float]:
        psi_p, r_p = super().predict(t, psi, r)
        return float(psi_p.real), float(r_p.real)


def _advance(x: complex, v: complex, lag: FirstOrderLag, a: complex, d: float,
             gamma: float) -> tuple[complex, complex]:
    """x, v after d [s] with a commanded (delivered through `lag`) and damping γ v taken
    at its start value (d is one control period)."""
    first, second = lag.integrals(a, d)
    return x + v * d + second - 0.5 * gamma * v * d * d, v + first - gamma * v * d
