"""Reference trajectories: position [m], velocity [m/s], acceleration [m/s²] at any t [s].

Each reference is a callable `sample(t) -> (p, v, a)`, planar vectors as complex x + iy in
the world frame `odom` (ENU).
"""

from __future__ import annotations

import cmath
import math
from bisect import bisect_right
from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from heol_usv_ros.validation import ConfigError, choice, number, reject_unknown, vector2


def duration_s(stamp: Any) -> float:
    """builtin_interfaces Time or Duration [s], correctly rounded from its nanoseconds."""
    return (stamp.sec * 1_000_000_000 + stamp.nanosec) / 1e9


class Reference(Protocol):
    def sample(self, t: float) -> tuple[complex, complex, complex]: ...


class Line:
    """ζ*(t) = start + velocity·t."""

    def __init__(self, start: complex, velocity: complex):
        self.start, self.velocity = complex(start), complex(velocity)

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        return self.start + self.velocity * t, self.velocity, 0j


class Circle:
    """ζ*(t) = centre + R e^{i(ωt + φ₀)}: counter-clockwise for ω > 0."""

    def __init__(self, centre: complex, radius: float, omega: float, phase: float = 0.0):
        if not radius > 0.0:
            raise ValueError(f"circle radius must be > 0 m, got {radius}")
        self.centre, self.radius, self.omega, self.phase = complex(centre), radius, omega, phase

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        rot = self.radius * cmath.exp(1j * (self.omega * t + self.phase))
        return self.centre + rot, 1j * self.omega * rot, -self.omega**2 * rot


class FigureEight:
    """Lemniscate of Gerono: x = L/2 sin(ωt), y = W/2 sin(2ωt) about `centre`.

    ω is chosen so that the top speed, reached at the crossing, equals `speed` [m/s].
    """

    def __init__(self, centre: complex, length: float, width: float, speed: float):
        if not (length > 0.0 and width > 0.0 and speed > 0.0):
            raise ValueError("figure-eight length, width and speed must be > 0")
        self.centre, self.ax, self.ay = complex(centre), 0.5 * length, 0.5 * width
        # |ζ̇|² = ω²(ax² cos²ωt + 4 ay² cos²2ωt) is largest at t = 0.
        self.omega = speed / math.hypot(self.ax, 2.0 * self.ay)

    @property
    def lap_s(self) -> float:
        return math.tau / self.omega

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        w = self.omega
        s1, c1 = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        p = self.centre + complex(self.ax * s1, self.ay * s2)
        v = complex(self.ax * w * c1, 2 * self.ay * w * c2)
        a = complex(-self.ax * w * w * s1, -4 * self.ay * w * w * s2)
        return p, v, a


class WaypointPath:
    """A C²-smooth path through waypoints, travelled at constant speed [m/s].

    A cubic spline through the waypoints (parametrized by chord length, not-a-knot ends)
    is re-parametrized by arc length s = speed·t, so |ζ̇*| = speed exactly. Before 0 and
    after the last waypoint the reference stands still at the ends; at 0 and at the end it
    is moving.
    """

    def __init__(self, waypoints: Sequence[complex], speed: float):
        pts = np.array([complex(p) for p in waypoints])
        if len(pts) < 2:
            raise ValueError("a waypoint path needs at least 2 waypoints")
        if not speed > 0.0:
            raise ValueError(f"waypoint speed must be > 0 m/s, got {speed}")
        chords = np.abs(np.diff(pts))
        if np.any(chords <= 0.0):
            raise ValueError("consecutive waypoints must differ")
        lam = np.concatenate(([0.0], np.cumsum(chords)))
        bc = "not-a-knot" if len(pts) > 3 else "natural"
        self._spline = CubicSpline(lam, np.column_stack((pts.real, pts.imag)), bc_type=bc)
        self._d1 = self._spline.derivative(1)
        self._d2 = self._spline.derivative(2)
        self.speed = float(speed)

        def dlam_ds(_s, lam_):
            d = self._d1(lam_[0])
            return [1.0 / math.hypot(d[0], d[1])]

        # Arc length of the whole path, then λ(s) on a dense grid integrated tightly.
        lam_end = lam[-1]
        length = float(np.sum([
            _gauss_length(self._d1, lam[i], lam[i + 1]) for i in range(len(lam) - 1)
        ]))
        sol = solve_ivp(dlam_ds, (0.0, length), [0.0], dense_output=True, rtol=1e-11,
                        atol=1e-11, max_step=length / 200.0)
        self._lam_of_s = sol.sol
        self.length = length
        self._lam_end = lam_end
        self.duration_s = length / self.speed

    def kinematics(self, s: float, s_dot: float, s_ddot: float
                   ) -> tuple[complex, complex, complex]:
        """(ζ, ζ̇, ζ̈) travelling the path at arc length s ∈ [0, length] [m] with speed
        s_dot [m/s] and acceleration s_ddot [m/s²] along it."""
        lam = float(self._lam_of_s(s)[0])
        p, d1, d2 = self._spline(lam), self._d1(lam), self._d2(lam)
        dp = complex(d1[0], d1[1])
        ddp = complex(d2[0], d2[1])
        n2 = abs(dp) ** 2
        lam_dot = s_dot / math.sqrt(n2)
        # λ̈ = s̈/|p'| − ṡ² (p'·p'')/|p'|⁴ keeps |ζ̇| = ṡ.
        lam_ddot = -s_dot**2 * (dp.real * ddp.real + dp.imag * ddp.imag) / (n2 * n2)
        if s_ddot:
            lam_ddot += s_ddot / math.sqrt(n2)
        return complex(p[0], p[1]), dp * lam_dot, ddp * lam_dot**2 + dp * lam_ddot

    def end_point(self, at_end: bool) -> complex:
        """The first (False) or last (True) waypoint [m]."""
        p = self._spline(self._lam_end if at_end else 0.0)
        return complex(p[0], p[1])

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        # It starts (t = 0) and arrives (t = duration) moving: a sample there is the
        # moving one, so that an interpolation of samples does not start from rest.
        if t < 0.0 or t > self.duration_s:
            return self.end_point(t > 0.0), 0j, 0j
        return self.kinematics(self.speed * t, self.speed, 0.0)


def _gauss_length(d1, lo: float, hi: float) -> float:
    x, w = np.polynomial.legendre.leggauss(20)
    s = 0.5 * (hi - lo) * (x + 1.0) + lo
    d = d1(s)
    return float(0.5 * (hi - lo) * np.dot(w, np.hypot(d[:, 0], d[:, 1])))


_KEYS = {
    "line": {"type", "start", "velocity"},
    "circle": {"type", "centre", "radius", "omega", "phase"},
    "figure8": {"type", "centre", "length", "width", "speed"},
    "waypoints": {"type", "points", "speed"},
}


def reference_from_dict(data: Mapping[str, Any], prefix: str = "reference.") -> Reference:
    """Parse `{type: line|circle|figure8|waypoints, ...}` into a reference."""
    kind = choice(data, "type", tuple(_KEYS), prefix)
    reject_unknown(data, _KEYS[kind], prefix)
    try:
        if kind == "line":
            return Line(vector2(data, "start", prefix, default=0j),
                        vector2(data, "velocity", prefix))
        if kind == "circle":
            return Circle(vector2(data, "centre", prefix, default=0j),
                          number(data, "radius", prefix, lo=0.0, lo_open=True),
                          number(data, "omega", prefix),
                          number(data, "phase", prefix, default=0.0))
        if kind == "figure8":
            return FigureEight(vector2(data, "centre", prefix, default=0j),
                               number(data, "length", prefix, lo=0.0, lo_open=True),
                               number(data, "width", prefix, lo=0.0, lo_open=True),
                               number(data, "speed", prefix, lo=0.0, lo_open=True))
        points = data.get("points")
        if not isinstance(points, list) or len(points) < 2:
            raise ConfigError(f"{prefix}points: expected a list of at least 2 [x, y] pairs")
        pts = [vector2({f"points[{i}]": pt}, f"points[{i}]", prefix) for i, pt in enumerate(points)]
        return WaypointPath(pts, number(data, "speed", prefix, lo=0.0, lo_open=True))
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{prefix}type: {exc}") from None


#: References travel as samples this far apart [s] (`reference/trajectory`) and are
#: evaluated between them by quintic Hermite interpolation, offline as in the nodes.
SAMPLE_PERIOD_S = 0.1
#: How long past the run a published reference reaches [s] (then it stands still).
END_MARGIN_S = 10.0


def _hermite_coefficients(p0, v0, a0, p1, v1, a1, h):
    """Coefficients (c0..c5, in the interval's fraction s) of the quintic Hermite through
    (p, v, a) at both ends of an interval of length h. Scalars or numpy arrays alike."""
    c1, c2 = h * v0, 0.5 * h * h * a0
    P = p1 - (p0 + c1 + c2)
    V = h * v1 - (c1 + 2.0 * c2)
    A = h * h * a1 - 2.0 * c2
    return (p0, c1, c2, 10.0 * P - 4.0 * V + 0.5 * A, -15.0 * P + 7.0 * V - A,
            6.0 * P - 3.0 * V + 0.5 * A)


def _hermite_at(c, h, s):
    """(p, ṗ, p̈) of the quintic with coefficients c at the fraction s of its interval."""
    c0, c1, c2, c3, c4, c5 = c
    p = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    dp = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
    ddp = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))
    return p, dp / h, ddp / (h * h)


class SampledReference:
    """A reference known at sample times t0 + τ_i, evaluated between them by quintic
    Hermite interpolation of (p, v, a): exact for quintic polynomials, C² across samples,
    and returning the samples themselves at the sample times.

    Before the first sample the first point is held with zero velocity and acceleration,
    after the last one the last position (station keeping).
    """

    def __init__(self, t0: float, offsets: Sequence[float], position: Sequence[complex],
                 velocity: Sequence[complex], acceleration: Sequence[complex]):
        n = len(offsets)
        if n == 0 or not (len(position) == len(velocity) == len(acceleration) == n):
            raise ValueError("a sampled reference needs as many positions, velocities and "
                             "accelerations as sample times, and at least one")
        if any(b <= a for a, b in zip(offsets, offsets[1:])):
            raise ValueError("reference sample times must increase strictly")
        self.t0 = float(t0)
        self.times = [self.t0 + float(o) for o in offsets]
        self.p, self.v, self.a = list(position), list(velocity), list(acceleration)
        self._arrays = None
        self._segment: tuple[int, tuple] | None = None  # the last interval's coefficients

    @classmethod
    def from_msg(cls, msg) -> SampledReference:
        """From a trajectory_msgs/MultiDOFJointTrajectory (rclpy or rosbags message; first
        joint). ValueError when it has no points, a point without transform, a
        non-finite value or times that do not increase."""
        if not msg.points:
            raise ValueError("reference/trajectory has no points")
        offsets, p, v, a = [], [], [], []
        for i, pt in enumerate(msg.points):
            if not pt.transforms:
                raise ValueError(f"reference/trajectory point {i} has no transform")
            tr = pt.transforms[0].translation
            lv = pt.velocities[0].linear if pt.velocities else None
            la = pt.accelerations[0].linear if pt.accelerations else None
            offsets.append(duration_s(pt.time_from_start))
            p.append(complex(tr.x, tr.y))
            v.append(complex(lv.x, lv.y) if lv is not None else 0j)
            a.append(complex(la.x, la.y) if la is not None else 0j)
        if not all(math.isfinite(c) for z in p + v + a for c in (z.real, z.imag)):
            raise ValueError("reference/trajectory has a non-finite value")
        return cls(duration_s(msg.header.stamp), offsets, p, v, a)

    @classmethod
    def from_arrays(cls, t0: float, offsets: np.ndarray, position: np.ndarray,
                    velocity: np.ndarray, acceleration: np.ndarray) -> SampledReference:
        """From arrays of offsets [s] and complex samples (`contract.cdr.trajectory_arrays`);
        ValueError as `from_msg`."""
        if not all(np.all(np.isfinite(x)) for x in (position, velocity, acceleration)):
            raise ValueError("reference/trajectory has a non-finite value")
        return cls(t0, np.asarray(offsets, dtype=float).tolist(), position.tolist(),
                   velocity.tolist(), acceleration.tolist())

    @property
    def t_end(self) -> float:
        return self.times[-1]

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        times = self.times
        if t <= times[0]:
            return (self.p[0], self.v[0], self.a[0]) if t == times[0] else (self.p[0], 0j, 0j)
        if t >= times[-1]:
            return (self.p[-1], self.v[-1], self.a[-1]) if t == times[-1] else (self.p[-1], 0j, 0j)
        i = bisect_right(times, t) - 1
        t_i = times[i]
        if t == t_i:
            return self.p[i], self.v[i], self.a[i]
        h = times[i + 1] - t_i
        if self._segment is None or self._segment[0] != i:  # sequential calls: one per interval
            p, v, a = self.p, self.v, self.a
            self._segment = (i, _hermite_coefficients(p[i], v[i], a[i], p[i + 1], v[i + 1],
                                                      a[i + 1], h))
        return _hermite_at(self._segment[1], h, (t - t_i) / h)

    def positions(self, t: np.ndarray) -> np.ndarray:
        """ζ*(t) for an array of times (the interpolation of `sample`, vectorized)."""
        if self._arrays is None:
            self._arrays = (np.asarray(self.times),
                            *(np.asarray(x, dtype=complex) for x in (self.p, self.v, self.a)))
        times, p, v, a = self._arrays
        t = np.asarray(t, dtype=float)
        out = np.empty(t.shape, dtype=complex)
        before, after = t <= times[0], t >= times[-1]
        out[before], out[after] = p[0], p[-1]
        inside = ~(before | after)
        ti = t[inside]
        i = np.searchsorted(times, ti, side="right") - 1
        h = times[i + 1] - times[i]
        c = _hermite_coefficients(p[i], v[i], a[i], p[i + 1], v[i + 1], a[i + 1], h)
        out[inside] = _hermite_at(c, h, (ti - times[i]) / h)[0]
        return out


def sample_reference(ref: Reference, duration_s: float, period_s: float,
                     t0: float = 0.0) -> SampledReference:
    """Sample `ref` at 0, period_s, ... up to duration_s (inclusive), times relative to t0."""
    if not (period_s > 0.0 and duration_s >= 0.0):
        raise ValueError("sampling needs period_s > 0 and duration_s >= 0")
    n = int(math.floor(duration_s / period_s + 1e-9)) + 1
    offsets = [k * period_s for k in range(n)]
    samples = [ref.sample(o) for o in offsets]
    return SampledReference(t0, offsets, [s[0] for s in samples], [s[1] for s in samples],
                            [s[2] for s in samples])


class Offset:
    """Another reference translated by a constant offset [m] (one per vessel of a fleet)."""

    def __init__(self, ref: Reference, offset: complex):
        self.ref, self.offset = ref, complex(offset)

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        p, v, a = self.ref.sample(t)
        return p + self.offset, v, a
