"""Curvature-continuous planar paths by arc length (ROS-free).

A path is a chain of segments, each giving at arc length s its position ζ(s) [m], unit
tangent T(s) and curvature κ(s) [1/m] (planar vectors complex x + iy in `odom`, ENU):

- `Segment`: linear curvature κ(σ) = k0 + (k1 − k0) σ/L: a straight (k0 = k1 = 0) and an
  arc (k0 = k1) in closed form, a clothoid (k0 ≠ k1) by Gauss–Legendre quadrature of
  e^{iθ(σ)}, θ quadratic (16 nodes per half radian: exact to rounding);

Travelled at speed ṡ with acceleration s̈: ζ̇ = ṡ T, ζ̈ = s̈ T + ṡ² κ iT (`Path.kinematics`),
so a chain whose curvature is continuous gives a continuous ζ̈ and heading rate ṡ κ.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
#: [rad] a clothoid's quadrature covers at most this much turn per sub-interval
_TURN_PER_NODESET = 0.5


@dataclass(frozen=True)
class Segment:
    """Linear curvature from k0 to k1 [1/m] over `length` [m], from `start` [m] at heading
    `theta0` [rad]."""

    start: complex
    theta0: float
    length: float
    k0: float = 0.0
    k1: float = 0.0

    def theta(self, s: np.ndarray) -> np.ndarray:
        """Heading θ(s) [rad]."""
        c = (self.k1 - self.k0) / self.length if self.length > 0.0 else 0.0
        return self.theta0 + self.k0 * s + 0.5 * c * s * s

    def kappa(self, s: np.ndarray) -> np.ndarray:
        """Curvature κ(s) [1/m] (> 0 turning left)."""
        c = (self.k1 - self.k0) / self.length if self.length > 0.0 else 0.0
        return self.k0 + c * np.asarray(s, dtype=float)

    def position(self, s: np.ndarray) -> np.ndarray:
        """ζ(s) [m] = start + ∫₀ˢ e^{iθ(σ)} dσ."""
        s = np.asarray(s, dtype=float)
        if self.k0 == self.k1:
            if self.k0 == 0.0:
                return self.start + s * np.exp(1j * self.theta0)
            return self.start + (np.exp(1j * self.theta(s)) - np.exp(1j * self.theta0)) / (
                1j * self.k0)
        turn = max(abs(self.k0), abs(self.k1)) * self.length
        n = max(1, math.ceil(turn / _TURN_PER_NODESET))
        out = np.zeros(s.shape, dtype=complex)
        for j in range(n):  # composite rule on [s j/n, s (j+1)/n]
            lo = s * (j / n)
            half = 0.5 * s / n
            nodes = lo[..., None] + half[..., None] * (_GL_X + 1.0)
            out += half * np.sum(_GL_W * np.exp(1j * self.theta(nodes)), axis=-1)
        return self.start + out

    def end(self) -> tuple[complex, float]:
        """(ζ, θ) at the end."""
        return complex(self.position(np.array(self.length))), float(
            self.theta(np.array(self.length)))

    def frames(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ζ, T, κ) at arc lengths s ∈ [0, length]."""
        s = np.asarray(s, dtype=float)
        return self.position(s), np.exp(1j * self.theta(s)), self.kappa(s)


def straight(start: complex, theta: float, length: float) -> Segment:
    return Segment(complex(start), float(theta), float(length))


class Path:
    """Pieces chained by arc length; `kinematics` as `control.reference.WaypointPath`'s,
    so that `timing.SpeedProfile` times it."""

    def __init__(self, pieces: Sequence[Segment]):
        self.pieces = [p for p in pieces if p.length > 0.0]
        if not self.pieces:
            raise ValueError("a path needs a piece of positive length")
        self.starts = np.concatenate(([0.0], np.cumsum([p.length for p in self.pieces])))
        self.length = float(self.starts[-1])

    def frames(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ζ, T, κ) at arc lengths s (clipped to [0, length])."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        i = np.clip(np.searchsorted(self.starts, s, side="right") - 1, 0,
                    len(self.pieces) - 1)
        p = np.empty(s.shape, complex)
        t = np.empty(s.shape, complex)
        k = np.empty(s.shape, float)
        for j in np.unique(i):
            m = i == j
            p[m], t[m], k[m] = self.pieces[j].frames(s[m] - self.starts[j])
        return p, t, k

    def tail(self, s0: float) -> Path:
        """The path from arc length s0 [m] on (the same points, arc length less s0)."""
        s0 = min(max(s0, 0.0), self.length)
        i = int(np.clip(np.searchsorted(self.starts, s0, side="right") - 1, 0,
                        len(self.pieces) - 1))
        first = self.pieces[i]
        cut = s0 - self.starts[i]
        p, th = first.position(np.array(cut)), first.theta(np.array(cut))
        rest = Segment(complex(p), float(th), first.length - cut,
                       float(first.kappa(np.array(cut))), first.k1)
        return Path([rest, *self.pieces[i + 1:]])

    def nearest(self, z: complex, s_lo: float, s_hi: float, ds: float = 0.1
                ) -> tuple[float, float]:
        """(s, distance [m]) of the point of the path nearest z between s_lo and s_hi."""
        s = np.linspace(max(s_lo, 0.0), min(s_hi, self.length),
                        max(2, int((s_hi - s_lo) / ds) + 1))
        d = np.abs(self.frames(s)[0] - z)
        i = int(np.argmin(d))
        return float(s[i]), float(d[i])

    def kinematics(self, s: float, s_dot: float, s_ddot: float
                   ) -> tuple[complex, complex, complex]:
        """(ζ, ζ̇, ζ̈) at arc length s [m] travelled at ṡ [m/s], s̈ [m/s²]."""
        p, t, k = self.frames(np.array([s]))
        T = complex(t[0])
        return complex(p[0]), s_dot * T, s_ddot * T + s_dot * s_dot * float(k[0]) * 1j * T


def chain(start: complex, theta: float, shape: Sequence[tuple[float, float, float]]
          ) -> list[Segment]:
    """Segments of curvature profile `shape` [(length, k0, k1), ...] placed end to end from
    (start, theta): each begins where the one before ends."""
    out, p, th = [], complex(start), float(theta)
    for length, k0, k1 in shape:
        if length <= 0.0:
            continue
        seg = Segment(p, th, float(length), float(k0), float(k1))
        out.append(seg)
        p, th = seg.end()
    return out
