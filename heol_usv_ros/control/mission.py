"""Missions: waypoints become a timed reference that starts where the boat is.

A mission that arrives at t0 [s] while the boat is at ζ0 [m] moving at ζ̇0 [m/s] is the
C² path through ζ0 and the waypoints (`WaypointPath`'s geometry; with `corner_m`, along
the straight legs between them, each corner turned within corner_m of its waypoint:
`corner_knots`), travelled along its arc
length s(t): from the boat's speed along the path to the cruise speed, then to rest at
the last waypoint, each change of speed a quintic smoothstep whose peak acceleration is
`accel_max`, so the boat is never asked for a full-thrust chase. The rest of the boat's
velocity (a drift across or against the path) is carried at first and taken out within
the same acceleration (`DriftBlend`): the reference does not leave a drifting boat behind
while it turns. After the last waypoint the reference holds it: station keeping, where
ψ* = arg q points into the weather (F̂'s way). Planar vectors are complex x + iy in the
world frame `odom` (ENU).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from heol_usv_ros.control.reference import WaypointPath

#: Peak acceleration of a quintic smoothstep S(x) = 10x³ − 15x⁴ + 6x⁵ over Δv in T:
#: S'(1/2) Δv / T = 1.875 Δv / T.
SMOOTHSTEP_PEAK = 1.875
#: Waypoints closer than this to the previous point [m] are dropped (the boat is there).
MIN_SPACING_M = 0.05
#: A corner's turn begins and ends at most this share of either leg from its waypoint.
CORNER_SHARE = 0.4
#: Knots along a leg at most this many corner_m apart: a cubic spline rings between sparse
#: knots (spaced 2 corner_m, a lawnmower's legs were 0.33 m off 6 m from a turn; spaced
#: corner_m / 2, 1 cm).
KNOT_SPACING = 0.5


def corner_knots(points: Sequence[complex], corner_m: float) -> list[complex]:
    """Knots [m] for a C² spline that keeps each leg of the polyline `points` straight and
    turns at each interior waypoint between corner_m before it and corner_m after it (at
    most CORNER_SHARE of either leg): the corner is cut, not overshot. Knots along a leg
    lie at most KNOT_SPACING corner_m apart, so the spline has no room to bulge between
    corners (a cubic spline through the waypoints alone swung 22 m off a lawnmower's 12 m
    legs). A 90° corner's radius is then about 0.9 corner_m. The
    first and last points are kept; corner_m = 0 gives the points themselves."""
    pts = [complex(q) for q in points]
    if corner_m <= 0.0 or len(pts) < 3:
        return pts
    legs = [abs(b - a) for a, b in zip(pts[:-1], pts[1:])]

    def cut(i: int) -> float:  # at waypoint i (interior), between legs i - 1 and i
        return min(corner_m, CORNER_SHARE * legs[i - 1], CORNER_SHARE * legs[i])

    knots = [pts[0]]
    last = len(pts) - 1
    for i, (a, b) in enumerate(zip(pts[:-1], pts[1:])):
        u = (b - a) / legs[i]
        s0 = cut(i) if i > 0 else 0.0
        s1 = legs[i] - (cut(i + 1) if i + 1 < last else 0.0)
        n = max(1, math.ceil((s1 - s0) / (KNOT_SPACING * corner_m)))
        for k in range(0 if i > 0 else 1, n + 1):
            knots.append(a + u * (s0 + (s1 - s0) * k / n))
    return knots


def turn_zones(path: WaypointPath, cruise: float, turn_accel: float, accel_max: float,
               ds: float = 0.05) -> list[tuple[float, float, float]]:
    """Where the path turns too tightly for `cruise` [m/s] at a lateral acceleration of
    `turn_accel` [m/s²]: (s_a, s_b, v) arc-length intervals [m] and the speed there,
    v = √(turn_accel / κ_max) over the interval (κ = |ζ̈| at unit speed, sampled every ds
    [m]). Intervals too close to change speed between them at accel_max are merged."""
    n = max(2, math.ceil(path.length / ds) + 1)
    zones: list[list[float]] = []
    for i in range(n):
        s = path.length * i / (n - 1)
        kappa = abs(path.kinematics(s, 1.0, 0.0)[2])
        if kappa * cruise * cruise <= turn_accel:
            continue
        v = (turn_accel / kappa) ** 0.5
        if zones and s - zones[-1][1] <= 1.5 * ds:
            zones[-1][1], zones[-1][2] = s, min(zones[-1][2], v)
        else:
            zones.append([s, s, v])
    k = SMOOTHSTEP_PEAK / accel_max
    merged: list[list[float]] = []
    for z in zones:
        if merged:
            last = merged[-1]
            lo, hi = sorted((last[2], z[2]))
            if z[0] - last[1] < 0.5 * k * (hi * hi - lo * lo) + 0.5 * k * (cruise - hi) ** 2:
                last[1], last[2] = z[1], lo
                continue
        merged.append(z)
    return [tuple(z) for z in merged]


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
            if s_b > s:
                self.phases.append(_Phase(t, s, v, v, (s_b - s) / v))
                t, s = t + (s_b - s) / v, s_b
        self._reach(t, s, v, cruise, length, 0.0)
        self.length = length
        last = self.phases[-1]
        self.duration_s = last.t0 + last.T

    def _reach(self, t: float, s: float, v: float, cruise: float, s_end: float,
               v_end: float) -> tuple[float, float, float]:
        """Phases from (t, s, v) to speed v_end at arc length s_end: up to `cruise` (lower
        if the distance is short) and down, or one change over the whole distance (harder
        than accel_max) when even that does not fit. Returns the (t, s, v) reached."""
        k, L = self._k, s_end - s
        if L <= 0.0:
            return t, s, v
        V = min(cruise, (L / k + 0.5 * (v * v + v_end * v_end)) ** 0.5)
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


class Mission:
    """The timed reference of a mission (a `Reference`): `sample(t)` on the node's clock."""

    def __init__(self, waypoints: Sequence[complex], t0: float, position: complex,
                 velocity: complex, cruise: float, accel_max: float,
                 corner_m: float = 0.0, turn_accel: float = 0.0):
        pts = [complex(position)]
        for w in waypoints:
            if abs(complex(w) - pts[-1]) > MIN_SPACING_M:
                pts.append(complex(w))
        self.t0 = t0
        self.goal = pts[-1]
        if len(pts) < 2:  # already there: hold it (the drift taken out first)
            self.path = None
            self.drift = DriftBlend(complex(velocity), accel_max)
            self.duration_s = self.drift.T
            return
        self.path = WaypointPath(corner_knots(pts, corner_m), 1.0)
        _, tangent, _ = self.path.kinematics(0.0, 1.0, 0.0)
        along = max(0.0, (velocity * tangent.conjugate()).real)  # boat's speed along it
        slow = (turn_zones(self.path, cruise, turn_accel, accel_max) if turn_accel > 0.0
                else [])
        self.profile = SpeedProfile(along, cruise, self.path.length, accel_max, slow)
        self.drift = DriftBlend(complex(velocity) - along * tangent, accel_max)
        self.duration_s = max(self.profile.duration_s, self.drift.T)

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        """(ζ*, ζ̇*, ζ̈*) at t [s]; the start point before t0, the goal once arrived."""
        tau = t - self.t0
        if tau >= self.duration_s:
            return self.goal, 0j, 0j
        d, d_dot, d_ddot = self.drift(max(tau, 0.0))
        if self.path is None:
            return self.goal + d, d_dot, d_ddot
        s, s_dot, s_ddot = self.profile(tau)
        p, v, a = self.path.kinematics(min(max(s, 0.0), self.path.length), s_dot, s_ddot)
        return p + d, v + d_dot, a + d_ddot
