"""The typed sample a vessel controller's step starts from (a named tuple: built at every
control step). The reference it is evaluated with is (ζ*, ζ̇*, ζ̈*), complex."""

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
