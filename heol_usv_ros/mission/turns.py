"""Turns of continuous curvature (ROS-free).

A smooth turn by an angle Δ at peak curvature κ and sharpness σ = dκ/ds (both from the
vessel's declared limits, `limits.TurnLimits`): a clothoid 0 → κ, an arc, a clothoid κ → 0
(with no room for the arc, clothoids alone at a lower peak). Curvature, so ζ̈ and the
heading rate, stay continuous.

A U-turn between antiparallel survey lines a lane width w apart starts at the end of one
line's run-out and ends at the start of the next line's lead-in, so it lies wholly beyond
the lines' ends, outside the survey area. It is symmetric about the mid-line between the
lanes: its first half leaves heading along the line and reaches the mid-line at right
angles to it. When w is wide enough for a quarter turn, that half is a quarter turn and a
straight; when it is not, the half first turns away (an "omega" turn, the bulb outside
the lanes), by as much as brings it to the mid-line (brentq on a one-parameter family
continuous from the quarter turn). The second half is
the first one's curvature profile reversed, so the turn ends on the next line's pose to
rounding.
"""

from __future__ import annotations

import cmath
import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from heol_usv_ros.mission.curves import Segment, chain


def smooth_turn_shape(angle: float, kappa: float, sharpness: float
                      ) -> list[tuple[float, float, float]]:
    """Curvature profile [(length, k0, k1)] of a turn by `angle` [rad] (> 0 left) at peak
    curvature kappa [1/m] and sharpness [1/m²]."""
    a = abs(angle)
    if a == 0.0:
        return []
    sign = 1.0 if angle > 0.0 else -1.0
    k = kappa
    if k * k / sharpness > a:  # the two clothoids alone turn more: a lower peak
        k = math.sqrt(a * sharpness)
    lc = k / sharpness
    arc = (a - k * lc) / k
    return [(lc, 0.0, sign * k), (arc, sign * k, sign * k), (lc, sign * k, 0.0)]


def _reversed(shape: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
    return [(length, k1, k0) for length, k0, k1 in reversed(shape)]


def _end(shape, start: complex = 0j, theta: float = 0.0) -> tuple[complex, float]:
    segs = chain(start, theta, shape)
    return segs[-1].end() if segs else (complex(start), float(theta))


def u_turn_shape(lane_m: float, kappa: float, sharpness: float
                 ) -> list[tuple[float, float, float]]:
    """Curvature profile of the U-turn onto a line lane_m [m] to the left (> 0) or right
    (< 0) of the one it leaves, antiparallel to it, starting and ending level with each
    other along the line. ValueError when no turn within the limits fits."""
    if lane_m == 0.0:
        raise ValueError("survey lines on top of each other: no turn between them")
    side = 1.0 if lane_m > 0.0 else -1.0
    half_w = 0.5 * abs(lane_m)
    kappa = min(kappa, math.sqrt(0.5 * math.pi * sharpness))  # a quarter turn fits
    quarter = smooth_turn_shape(side * math.pi / 2, kappa, sharpness)
    y_q = side * _end(quarter)[0].imag  # the quarter turn's offset toward the next lane
    if y_q <= half_w:
        half = quarter + [(half_w - y_q, 0.0, 0.0)]
        return half + _reversed(half)

    def offset(lam: float) -> float:
        return side * _end(_away_half(lam, side, kappa, sharpness))[0].imag - half_w

    hi = 1.0 + math.pi / kappa
    if offset(hi) > 0.0:
        raise ValueError(f"no turn onto a line {abs(lane_m):.2f} m away within the declared "
                         "limits")
    lam = brentq(offset, 0.0, hi, xtol=1e-13, rtol=1e-15)
    half = _away_half(lam, side, kappa, sharpness)
    return half + _reversed(half)


def _away_half(lam: float, side: float, kappa: float, sharpness: float
               ) -> list[tuple[float, float, float]]:
    """Half a U-turn that first turns away from the next lane, by λ ∈ [0, 1 + π/κ]: up to
    λ = 1 the curvature dips to −λκ (a clothoid there and back), beyond it it holds −κ
    over an arc of λ − 1 [m]; then it turns toward the lane, net π/2. λ = 0 is the quarter
    turn, so the family is continuous from it."""
    k = kappa
    k_a = k * min(lam, 1.0)
    away = max(lam - 1.0, 0.0)
    arc = (0.5 * math.pi + k_a * away + (k_a * k_a - k * k) / sharpness) / k
    return [(k_a / sharpness, 0.0, -side * k_a), (away, -side * k_a, -side * k_a),
            ((k_a + k) / sharpness, -side * k_a, side * k), (arc, side * k, side * k),
            (k / sharpness, side * k, 0.0)]


def u_turn(start: complex, theta: float, lane_m: float, kappa: float, sharpness: float
           ) -> list[Segment]:
    """The U-turn's segments from (start [m], theta [rad])."""
    return chain(start, theta, u_turn_shape(lane_m, kappa, sharpness))


def corner_tangent_m(angle: float, kappa: float, sharpness: float) -> float:
    """Distance [m] from a route's corner to where its smooth turn by `angle` begins (and
    ends) on either leg: the turn is symmetric, so its ends lie on the two legs as far
    from their intersection."""
    end, _ = _end(smooth_turn_shape(angle, kappa, sharpness))
    # From the start along heading 0 to the corner c, then from c along `angle`:
    # end = c + t e^{i angle}, c = t  =>  t = end / (1 + e^{i angle}).
    return abs(end / (1.0 + complex(math.cos(angle), math.sin(angle))))


@lru_cache(maxsize=4096)
def _clothoid_end(k: float, sharpness: float) -> complex:
    """End of the clothoid from curvature 0 to k at `sharpness`, from the origin at 0."""
    length = k / sharpness
    return complex(Segment(0j, 0.0, length, 0.0, k).position(np.array(length)))


def _chord(angle: float, kappa: float, sharpness: float) -> complex:
    """End point of `smooth_turn_shape(angle, ...)` from the origin at heading 0: the
    entry clothoid P, the arc, and the exit clothoid, which is the entry one mirrored
    about the turn's bisector: e^{iΔ} conj(P)."""
    a = abs(angle)
    if a == 0.0:
        return 0j
    k = kappa if kappa * kappa / sharpness <= a else math.sqrt(a * sharpness)
    pa = _clothoid_end(k, sharpness)
    beta = 0.5 * k * k / sharpness
    arc = (cmath.exp(1j * (a - beta)) - cmath.exp(1j * beta)) / (1j * k)
    c = pa + arc + cmath.exp(1j * a) * pa.conjugate()
    return c if angle > 0.0 else c.conjugate()


def join_shape(start: complex, theta0: float, target: complex, theta1: float, kappa: float,
               sharpness: float, free_start: bool = False
               ) -> tuple[float, list[tuple[float, float, float]]] | None:
    """(start heading, curvature profile) of the shortest turn–straight–turn path
    (Dubins' CSC, with smooth turns) from (start, theta0) to (target, theta1); with
    `free_start` (a boat at rest turns in place) no first turn: straight, then turn, the
    start heading that of the straight. None when no such path has a straight of
    positive length (the target too close: move it back)."""
    best: tuple[float, float, list] | None = None
    sides = ((0.0, 1.0), (0.0, -1.0)) if free_start else (
        (1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    tau = 2.0 * math.pi

    def turn_angle(frm: float, to: float, side: float) -> float:
        if side == 0.0:
            return 0.0
        return side * (((to - frm) if side > 0 else (frm - to)) % tau)

    def residual(phi: float, s1: float, s2: float) -> complex:
        """target − start − the two turns' chords, in the frame of the straight."""
        a1 = turn_angle(theta0, phi, s1)
        a2 = turn_angle(phi, theta1, s2)
        c1 = _chord(a1, kappa, sharpness) * complex(math.cos(theta0), math.sin(theta0))
        c2 = _chord(a2, kappa, sharpness) * complex(math.cos(phi), math.sin(phi))
        return (target - start - c1 - c2) * complex(math.cos(phi), -math.sin(phi))

    grid = [tau * k / 360 for k in range(361)]
    for s1, s2 in sides:
        f = [residual(phi, s1, s2).imag for phi in grid]
        for k in range(360):
            if f[k] == 0.0 or f[k] * f[k + 1] < 0.0:
                phi = grid[k] if f[k] == 0.0 else brentq(
                    lambda x: residual(x, s1, s2).imag, grid[k], grid[k + 1], xtol=1e-14)
                length = residual(phi, s1, s2).real
                if length <= 0.0:
                    continue
                a1, a2 = turn_angle(theta0, phi, s1), turn_angle(phi, theta1, s2)
                shape = (smooth_turn_shape(a1, kappa, sharpness) + [(length, 0.0, 0.0)]
                         + smooth_turn_shape(a2, kappa, sharpness))
                total = sum(seg[0] for seg in shape)
                if best is None or total < best[0]:
                    best = (total, phi if free_start else theta0, shape)
    return None if best is None else (best[1], best[2])
