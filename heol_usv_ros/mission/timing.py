"""Timing a path: the speed along it and the drift blend (ROS-free).

`SpeedProfile` gives the arc length s(t) from the boat's speed up to the cruise speed and to
rest at the end, each change of speed a quintic smoothstep peaking at the declared
acceleration (slower through the zones where the path curves more than the limits allow
at cruise). `DriftBlend` carries the part of the boat's velocity the path does not have and
takes it out within the same acceleration, so the reference starts with the boat's whole
velocity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Peak acceleration of a quintic smoothstep S(x) = 10x³ − 15x⁴ + 6x⁵ over Δv in T:
#: S'(1/2) Δv / T = 1.875 Δv / T.
SMOOTHSTEP_PEAK = 1.875
#: [m/s] a speed-up this small before a slow-down (or after a speed-up) is left out: its
#: jerk, a²/Δv at the acceleration a, grows without bound as Δv shrinks
BUMP_MPS = 0.05


@dataclass(frozen=True)
class _Phase:
    t0: float  # start [s], from the mission's start
    s0: float  # arc length at the start [m]
    v_a: float  # speed at the start [m/s]
    v_b: float  # speed at the end [m/s]
    T: float  # duration [s]


class SpeedProfile:
    """Arc length s(t) [m] from speed v0 to `cruise` and to rest after `length` [m], each
    speed change a quintic smoothstep peaking at `accel_max` [m/s²]. The cruise speed is
    lowered when the path is too short to reach it; a boat too fast to stop within the path
    decelerates over the whole of it (then harder than accel_max). `slow` zones (s_a, s_b,
    v) [m, m, m/s], in order and apart, are travelled at v: the speed is down to v by s_a
    and back up after s_b (the turns of a path, `turn_zones`)."""

    def __init__(self, v0: float, cruise: float, length: float, accel_max: float,
                 slow: Sequence[tuple[float, float, float]] = ()):
        if not (cruise > 0.0 and length > 0.0 and accel_max > 0.0 and v0 >= 0.0):
            raise ValueError("speed profile: need cruise, length, accel_max > 0, v0 >= 0")
        self._k = SMOOTHSTEP_PEAK / accel_max  # [s²/m]: T = k |Δv|, distance (v_a+v_b) T / 2
        self.phases: list[_Phase] = []
        t, s, v = 0.0, 0.0, v0
        for s_a, s_b, v_t in slow:
            t, s, v = self._reach(t, s, v, cruise, s_a, v_t)
            if s_b > s and v < v_t:  # slower than the zone allows at its start (from rest)
                t, s, v = self._speed_up(t, s, v, v_t, s_b)
            if s_b > s:
                self.phases.append(_Phase(t, s, v, v, (s_b - s) / v))
                t, s = t + (s_b - s) / v, s_b
        self._reach(t, s, v, cruise, length, 0.0)
        self.length = length
        last = self.phases[-1]
        self.duration_s = last.t0 + last.T

    def _speed_up(self, t: float, s: float, v: float, v_t: float, s_end: float
                  ) -> tuple[float, float, float]:
        """One change of speed from v up to v_t at accel_max, or to what the distance to
        s_end allows: (k/2) Δv² + k v Δv = L."""
        k, L = self._k, s_end - s
        dv = min(v_t - v, -v + (v * v + 2.0 * L / k) ** 0.5)
        T = k * dv
        self.phases.append(_Phase(t, s, v, v + dv, T))
        return t + T, s + (v + 0.5 * dv) * T, v + dv

    def _reach(self, t: float, s: float, v: float, cruise: float, s_end: float,
               v_end: float) -> tuple[float, float, float]:
        """Phases from (t, s, v) to speed v_end at arc length s_end: up to `cruise` (lower
        if the distance is short) and down, or one change over the whole distance (harder
        than accel_max) when even that does not fit. Returns the (t, s, v) reached."""
        k, L = self._k, s_end - s
        if L <= 0.0:
            return t, s, v
        V = min(cruise, (L / k + 0.5 * (v * v + v_end * v_end)) ** 0.5)
        if 0.0 < max(v, v_end) and V - max(v, v_end) < BUMP_MPS and \
                0.5 * k * abs(v_end * v_end - v * v) <= L:
            V = max(v, v_end)  # no bump up and down again (a jerk of a²/Δv): level
        d1, d3 = 0.5 * k * abs(V * V - v * v), 0.5 * k * abs(V * V - v_end * v_end)
        if d1 + d3 > L:  # no room: one change over the whole distance
            T = 2.0 * L / (v + v_end)
            self.phases.append(_Phase(t, s, v, v_end, T))
            return t + T, s_end, v_end
        T1, T3 = k * abs(V - v), k * abs(V - v_end)
        T2 = max(0.0, L - d1 - d3) / V
        self.phases += [_Phase(t, s, v, V, T1), _Phase(t + T1, s + d1, V, V, T2),
                        _Phase(t + T1 + T2, s_end - d3, V, v_end, T3)]
        return t + T1 + T2 + T3, s_end, v_end

    def __call__(self, t: float) -> tuple[float, float, float]:
        """(s [m], ṡ [m/s], s̈ [m/s²]) at t [s] from the start (rest at the ends)."""
        if t <= 0.0:
            p = self.phases[0]
            return 0.0, p.v_a, 0.0
        if t >= self.duration_s:
            return self.length, 0.0, 0.0
        p = next(ph for ph in reversed(self.phases) if t >= ph.t0)
        tau = t - p.t0
        if p.T <= 0.0 or p.v_a == p.v_b:
            return p.s0 + p.v_a * tau, p.v_a, 0.0
        x = tau / p.T
        dv = p.v_b - p.v_a
        S = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
        dS = 30.0 * x * x * (1.0 - x) ** 2
        integral = x**4 * (2.5 + x * (-3.0 + x))  # ∫₀ˣ S
        return p.s0 + p.v_a * tau + dv * p.T * integral, p.v_a + dv * S, dv * dS / p.T


    def many(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`self(t)` for an array of times: (s, ṡ, s̈) arrays."""
        t = np.asarray(t, dtype=float)
        s, v, a = np.zeros(t.shape), np.zeros(t.shape), np.zeros(t.shape)
        first = self.phases[0]
        s[t <= 0.0], v[t <= 0.0] = 0.0, first.v_a
        s[t >= self.duration_s] = self.length
        starts = np.array([ph.t0 for ph in self.phases])
        idx = np.searchsorted(starts, t, side="right") - 1
        inside = (t > 0.0) & (t < self.duration_s)
        for j, p in enumerate(self.phases):
            m = inside & (idx == j)
            if not np.any(m):
                continue
            tau = t[m] - p.t0
            if p.T <= 0.0 or p.v_a == p.v_b:
                s[m], v[m], a[m] = p.s0 + p.v_a * tau, p.v_a, 0.0
                continue
            x = tau / p.T
            dv = p.v_b - p.v_a
            S = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
            dS = 30.0 * x * x * (1.0 - x) ** 2
            integral = x**4 * (2.5 + x * (-3.0 + x))
            s[m] = p.s0 + p.v_a * tau + dv * p.T * integral
            v[m], a[m] = p.v_a + dv * S, dv * dS / p.T
        return s, v, a


class DriftBlend:
    """δ(τ) = Δv g(τ), g = τ (1 − τ/T)³ on [0, T], 0 after [m]: starts at 0 with rate Δv
    [m/s] (the boat's velocity the path does not have) and ends at rest with g = g' = g''
    = 0; T = 6 |Δv| / accel_max bounds |δ̈| (its largest, at τ = 0) by accel_max."""

    def __init__(self, dv: complex, accel_max: float):
        self.dv = dv
        self.T = 6.0 * abs(dv) / accel_max

    def __call__(self, tau: float) -> tuple[complex, complex, complex]:
        T = self.T
        if not 0.0 <= tau < T:
            return 0j, 0j, 0j
        x = tau / T
        u = 1.0 - x
        g = tau * u**3
        dg = u**3 - 3.0 * x * u * u
        ddg = (-6.0 * u * u + 6.0 * x * u) / T
        return self.dv * g, self.dv * dg, self.dv * ddg

    def many(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`self(tau)` for an array of times."""
        tau = np.asarray(tau, dtype=float)
        T = self.T
        inside = (tau >= 0.0) & (tau < T)
        x = np.where(inside, tau / T if T > 0.0 else 0.0, 0.0)
        u = 1.0 - x
        g = np.where(inside, tau * u**3, 0.0)
        dg = np.where(inside, u**3 - 3.0 * x * u * u, 0.0)
        ddg = np.where(inside, (-6.0 * u * u + 6.0 * x * u) / (T if T > 0.0 else 1.0), 0.0)
        return self.dv * g, self.dv * dg, self.dv * ddg
