"""A mission's waypoints checked and read as survey lines, a route or a goal (ROS-free).

Every refusal is a ValueError of one line that names the waypoint and the problem, raised
before anything is built from the input (the node keeps the mission it has).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Sequence

#: [m] consecutive waypoints closer than this are refused (a zero-length leg or line)
MIN_SPACING_M = 0.5
#: [rad] survey lines within this of antiparallel are a lawnmower's lanes
ANTIPARALLEL_RAD = math.radians(1.0)
SHAPES = ("auto", "survey", "route", "goto", "line")


def checked_points(points: Sequence[complex], max_waypoints: int,
                   max_distance_m: float) -> list[complex]:
    """The waypoints [m], or ValueError: none, too many, not finite, too far from the
    frame's origin, or two consecutive ones closer than MIN_SPACING_M."""
    pts = [complex(p) for p in points]
    if not pts:
        raise ValueError("a mission needs at least one waypoint")
    if len(pts) > max_waypoints:
        raise ValueError(f"{len(pts)} waypoints (more than mission_max_waypoints "
                         f"{max_waypoints})")
    for i, p in enumerate(pts):
        if not (math.isfinite(p.real) and math.isfinite(p.imag)):
            raise ValueError(f"waypoint {i} is not finite")
        if abs(p) > max_distance_m:
            raise ValueError(f"waypoint {i} is {abs(p):.0f} m from the origin of the frame "
                             f"(more than {max_distance_m:g} m)")
    for i, (a, b) in enumerate(zip(pts, pts[1:])):
        if abs(b - a) < MIN_SPACING_M:
            raise ValueError(f"waypoints {i} and {i + 1} are {abs(b - a):.3g} m apart (less "
                             f"than {MIN_SPACING_M:g} m: a zero-length leg)")
    return pts


def survey_lines(pts: Sequence[complex]) -> list[tuple[complex, complex]]:
    """Survey lines from waypoints taken in pairs (line i from pts[2i] to pts[2i+1]: a
    lawnmower's corners in order), or ValueError."""
    if len(pts) < 2 or len(pts) % 2:
        raise ValueError(f"a survey needs its lines' ends in pairs: {len(pts)} waypoints")
    return [(pts[i], pts[i + 1]) for i in range(0, len(pts), 2)]


def is_lawnmower(pts: Sequence[complex]) -> bool:
    """Whether the waypoints, in pairs, are antiparallel lines side by side (a lawnmower
    pattern), so that `auto` reads them as a survey."""
    if len(pts) < 4 or len(pts) % 2:
        return False
    lines = survey_lines(pts)
    for (a0, b0), (a1, b1) in zip(lines, lines[1:]):
        turn = cmath.phase((b1 - a1) / (b0 - a0))
        if abs(abs(turn) - math.pi) > ANTIPARALLEL_RAD:
            return False
        d = (b0 - a0) / abs(b0 - a0)
        if abs(((a1 - b0) * d.conjugate()).imag) < MIN_SPACING_M:  # no lateral step
            return False
    return True


def shape_of(pts: Sequence[complex], shape: str) -> str:
    """The mission's shape: `shape`, or for `auto` a survey when the waypoints are a
    lawnmower's corners, a go-to for one waypoint, else a route."""
    if shape not in SHAPES:
        raise ValueError(f"mission_shape {shape!r} is not one of {', '.join(SHAPES)}")
    if shape != "auto":
        return shape
    if len(pts) == 1:
        return "goto"
    return "survey" if is_lawnmower(pts) else "route"


def inside_polygon(points, polygon: Sequence[complex]) -> list[bool]:
    """Whether each point lies inside the polygon (ray casting; vertices in order)."""
    import numpy as np

    z = np.atleast_1d(np.asarray(points, dtype=complex))
    poly = np.asarray(polygon, dtype=complex)
    x, y = z.real[:, None], z.imag[:, None]
    xa, ya = poly.real[None, :], poly.imag[None, :]
    xb, yb = np.roll(poly.real, -1)[None, :], np.roll(poly.imag, -1)[None, :]
    crosses = ((ya > y) != (yb > y)) & (x < (xb - xa) * (y - ya) / np.where(
        yb == ya, 1.0, yb - ya) + xa)
    return list(np.sum(crosses, axis=1) % 2 == 1)
