"""A position fix gated against the last one carried forward by its velocity (ROS-free).

A receiver's multipath or a bad RTK fix can put one position hundreds of metres off. Fed
to the controller as it is, it reads as a boat that jumped (and, through the slope of
the fixes, one moving at hundreds of m/s): the surge force goes to its limit. So each fix
is compared with where the last accepted one, carried by its velocity, says the boat is:

    p_pred = p_last + v_last dt,   accepted if |p − p_pred| <= r(dt),
    r(dt) = max(jump_gate_min_m, jump_gate_sigma sqrt(σ_p² + σ_last² + σ_v² dt²))
            + max_accel_mps2 dt² / 2  (+ max_speed_mps dt while the velocity is unknown)

σ_p from the receiver's covariance (or the declared `fix_std_m` where it gives none or
less). A fix outside is not forwarded. A real re-acquisition (the boat is where the new
fixes say) shows as fixes consistent with one another and not with the old track: after
`reacquire_fixes` of them in a row the newest is taken as the new start (`REACQUIRED`:
the slope of the fixes starts over, and so must the controller's window).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from heol_usv_ros.declare import declared

ACCEPTED, JUMP, REACQUIRED = "accepted", "jump", "reacquired"


@dataclass(frozen=True)
class GateParams:
    """The gate's declarations (the adapters' parameters)."""

    jump_gate_sigma: float = declared(
        5.0, "a fix further from where the last one, carried by its velocity, puts the boat "
        "than this many standard deviations (receiver covariance, fix_std_m, the "
        "velocity's) is a jump: not forwarded", 1.0, 1e3)
    jump_gate_min_m: float = declared(
        1.0, "smallest jump gate [m] (receivers under-report their noise)", 0.01, 1e4)
    max_accel_mps2: float = declared(
        2.0, "largest acceleration of the boat [m/s^2]: widens the gate by a dt^2 / 2",
        0.0, 100.0)
    max_speed_mps: float = declared(
        10.0, "largest speed of the boat [m/s]: widens the gate by it times dt while no "
        "velocity is known yet", 0.0, 1e3)
    fix_std_m: float = declared(
        0.0, "horizontal noise of a fix [m] where the receiver's covariance gives less or "
        "none", 0.0, 1e3)
    reacquire_fixes: int = declared(
        5, "this many fixes in a row off the old track and consistent with one another "
        "are a re-acquisition: the newest is taken as a new start", 1, 1000)


@dataclass(frozen=True)
class _Track:
    t_s: float
    p: complex  # east + i north [m]
    v: complex | None  # [m/s], None: unknown
    var_m2: float  # horizontal position variance [m²]
    var_v: float  # velocity variance [m²/s²]


def gate_radius_m(dt_s: float, var_m2: float, last: _Track, g: GateParams) -> float:
    """r(dt) [m] above, for a fix of horizontal variance var_m2 [m²] dt_s after `last`."""
    dt = abs(dt_s)
    sigma = math.sqrt(var_m2 + last.var_m2 + last.var_v * dt * dt)
    r = max(g.jump_gate_min_m, g.jump_gate_sigma * sigma) + 0.5 * g.max_accel_mps2 * dt * dt
    return r + (g.max_speed_mps * dt if last.v is None else 0.0)


def horizontal_variance(covariance_2x2, fix_std_m: float) -> float:
    """The larger of the mean east/north variance [m²] a receiver gives and fix_std_m²."""
    var = 0.5 * (float(covariance_2x2[0][0]) + float(covariance_2x2[1][1]))
    if not math.isfinite(var) or var < 0.0:
        var = 0.0
    return max(var, fix_std_m * fix_std_m)


class PositionGate:
    """State of the gate for one receiver: the accepted track and a candidate new one."""

    def __init__(self, params: GateParams | None = None):
        self.params = params or GateParams()
        self._track: _Track | None = None
        self._candidate: _Track | None = None
        self._streak = 0
        self.jumps = 0  # fixes not forwarded
        self.reacquisitions = 0
        self.last_offset_m = 0.0  # |p − p_pred| of the last fix gated [m]

    def reset(self) -> None:
        """Forget the track (time went back, the datum changed): the next fix starts it."""
        self._track = self._candidate = None
        self._streak = 0

    def check(self, t_s: float, east: float, north: float, var_m2: float) -> str:
        """ACCEPTED, JUMP or REACQUIRED for a fix at t_s [s], (east, north) [m] of
        horizontal variance var_m2 [m²]. An accepted fix becomes the track (its velocity
        is set by `velocity`)."""
        p = complex(east, north)
        track = self._track
        if track is None:
            self._track = _Track(t_s, p, None, var_m2, 0.0)
            return ACCEPTED
        off = abs(p - self._carried(track, t_s))
        self.last_offset_m = off
        if off <= gate_radius_m(t_s - track.t_s, var_m2, track, self.params):
            self._track = _Track(t_s, p, track.v, var_m2, track.var_v)
            self._candidate, self._streak = None, 0
            return ACCEPTED
        self.jumps += 1
        cand = self._candidate
        if cand is not None and abs(p - self._carried(cand, t_s)) <= gate_radius_m(
                t_s - cand.t_s, var_m2, cand, self.params):
            self._streak += 1
        else:
            self._streak = 1
        # The candidate track moves with the old one's velocity (a boat's velocity does
        # not jump with its position fix).
        self._candidate = _Track(t_s, p, track.v, var_m2, track.var_v)
        if self._streak >= self.params.reacquire_fixes:
            self._track, self._candidate, self._streak = self._candidate, None, 0
            self.reacquisitions += 1
            return REACQUIRED
        return JUMP

    def velocity(self, v_east: float, v_north: float, var_v: float) -> None:
        """The velocity [m/s] (variance var_v [m²/s²]) of the last accepted fix."""
        if self._track is not None and math.isfinite(v_east) and math.isfinite(v_north):
            t = self._track
            self._track = _Track(t.t_s, t.p, complex(v_east, v_north), t.var_m2,
                                 max(var_v, 0.0) if math.isfinite(var_v) else 0.0)

    @staticmethod
    def _carried(track: _Track, t_s: float) -> complex:
        return track.p + (track.v or 0.0) * (t_s - track.t_s)

    @property
    def track(self) -> _Track | None:
        """The accepted track: time [s], position, velocity, their variances."""
        return self._track

    @property
    def streak(self) -> int:
        """Fixes in a row off the track, consistent with one another."""
        return self._streak
