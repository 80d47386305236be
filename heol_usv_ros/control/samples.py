"""Typed samples that cross the stages of a vessel controller: the odometry a step starts
from and the reference evaluated for it. Named tuples: built at every control step."""

from __future__ import annotations

from typing import NamedTuple


class OdometrySample(NamedTuple):
    """The measured state of one odometry message, stamped t [s].

    x, y [m] position in the world frame `odom` (ENU), psi [rad] heading (yaw from x),
    u, v [m/s] body velocities in `base_link` (FLU), r [rad/s] yaw rate.
    """

    t: float
    x: float
    y: float
    psi: float
    u: float
    v: float
    r: float


class ReferenceSample(NamedTuple):
    """The reference ζ*, ζ̇*, ζ̈* at one time: complex x + iy [m, m/s, m/s²], world frame."""

    position: complex
    velocity: complex
    acceleration: complex
