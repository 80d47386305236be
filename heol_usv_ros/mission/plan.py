"""A mission's timed reference: the join from the boat, the lines or legs, the turns, the
stop and the hold (ROS-free).

The path (`curves.Path`) is curvature-continuous: a quintic join from the boat's pose, then
for each survey line a straight from the start of its lead-in to the end of its run-out
(so the leg lies exactly on the line), then the U-turn beyond the line's end onto the next
lead-in (`turns.u_turn`). It is timed by `timing.SpeedProfile`: from the boat's
speed along the path up to the cruise speed, slower where the join curves more than the
limits allow at cruise, to rest at the last point, every change of speed at the declared
acceleration. The part of the boat's velocity across the path is taken out within the
same acceleration (`timing.DriftBlend`). After the last point the reference holds
it: station keeping, with ψ* = arg q into the weather (F̂'s way, the guidance's rule).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from heol_usv_ros.mission.curves import Path, Segment, chain, straight
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.timing import SMOOTHSTEP_PEAK, DriftBlend, SpeedProfile
from heol_usv_ros.mission.turns import (
    corner_tangent_m,
    join_shape,
    smooth_turn_shape,
    u_turn,
)

#: [m/s] a boat slower than this may start its join in any direction (it turns in place)
AT_REST_MPS = 0.2
#: [m] lead-in extensions tried for a join the limits allow
EXTENSIONS_M = (0.0, 2.0, 8.0, 32.0)
#: shares of the lead-in a join may end along it (a boat already beside the line's start)
JOIN_SHORTER = (0.25, 0.5, 0.75)
#: shares of the cruise speed a join's turns are tried at (tighter when slower)
JOIN_SPEEDS = (1.0, 0.7)
#: [m] room before a slower turn beyond the speed change itself (`slow_zones` widens each
#: zone by two of its 5 cm samples)
ZONE_MARGIN_M = 0.25
#: [s/m] what a join's loop costs per metre it swings wider than needed
EXCURSION_S_PER_M = 5.0


@dataclass(frozen=True)
class Boat:
    """The boat when the mission is planned: position [m], world velocity [m/s], heading
    [rad] (ENU)."""

    position: complex
    velocity: complex = 0j
    heading: float = 0.0


@dataclass(frozen=True)
class LineSpan:
    """Survey line `index` (from a to b [m]) on the path: arc lengths [m] where its lead-in
    starts, the line starts and ends."""

    index: int
    a: complex
    b: complex
    s_lead: float
    s_start: float
    s_end: float


def _unit(z: complex) -> complex:
    return z / abs(z)


def join(boat: Boat, target: complex, direction: complex, limits: MissionLimits,
         extend: bool = True, lead_in_m: float = 0.0) -> tuple[list[Segment], float]:
    """The join from the boat to `target` [m] (the start of a lead-in) arriving along
    `direction` (unit): a turn–straight–turn path (`turns.join_shape`) leaving along the
    bow, its turns at the cruise speed or
    slower and tighter, the target moved back along the line's extension or (up to
    3/4 of `lead_in_m`) forward along the lead-in: the quickest of those. Returns the
    segments and how far [m] the lead-in grew (< 0: shortened). A boat already on the
    target's pose needs none ([])."""
    p0 = complex(boat.position)
    # The path leaves along the bow, not along the velocity over ground: a boat moves
    # through the water along its heading (a drifting one's velocity is the current's,
    # carried by the drift blend), and turning it in place first is slow (the Otter
    # needs 10 s for half a turn) while the reference would already be leaving.
    theta0 = boat.heading
    bow = cmath.exp(1j * theta0)
    speed0 = max(0.0, (complex(boat.velocity) * bow.conjugate()).real)
    theta1 = cmath.phase(direction)
    cruise, accel = limits.mission_speed_mps, limits.mission_accel_mps2
    ahead = [f * lead_in_m for f in JOIN_SHORTER] if lead_in_m > 0.0 else []
    offsets = [-e for e in (EXTENSIONS_M if extend else (0.0,))] + ahead
    best: tuple[float, list, float] | None = None
    start_off = float(_distance_to_line(np.array([p0]), target, direction)[0])
    for share in JOIN_SPEEDS:
        v = share * cruise
        kappa, sharp = limits.turn_curvature(v), limits.sharpness(v)
        # Straight ahead first while the speed changes to v (a moving boat slows down, one
        # at rest speeds up): the turns are then flown at v, their yaw acceleration v² dκ/ds
        # within the limit (a speed change in a turn adds v̇ κ).
        brake = 0.5 * SMOOTHSTEP_PEAK / accel * abs(speed0 * speed0 - v * v) + ZONE_MARGIN_M
        p1 = p0 + brake * cmath.exp(1j * theta0)
        for off in offsets:
            tgt = target + off * direction
            if abs(tgt - p0) < 1e-6 and abs(bow - direction) < 1e-6:
                return [], -off
            found = join_shape(p1, theta0, tgt, theta1, kappa, sharp)
            if found is None:
                continue
            shape = [(brake, 0.0, 0.0)] + found[1]
            turning = sum(length for length, k0, k1 in shape if k0 or k1)
            straight_m = sum(length for length, k0, k1 in shape if not (k0 or k1))
            # Time: the straight at cruise, the turns at v and the speed changes to it, a
            # shorter lead-in counted twice (the boat settles on the line less).
            cost = (straight_m / cruise + turning / v + SMOOTHSTEP_PEAK * (cruise - v) / accel
                    + 2.0 * max(off, 0.0) / cruise)
            if best is not None and cost - EXCURSION_S_PER_M * 1e3 > best[0]:
                continue  # slower than the best even with no excursion at all
            segs = chain(p0, theta0, shape)
            # A loop wider than the boat's own distance from the line (or the turn
            # allowance) costs EXCURSION_S_PER_M seconds a metre: keep joins compact.
            wide = _turn_offset(segs, (target, direction), (target, direction)) - max(
                start_off, limits.mission_turn_allowance_m)
            cost += EXCURSION_S_PER_M * max(wide, 0.0)
            if best is None or cost < best[0]:
                best = (cost, segs, -off)
    if best is None:
        raise ValueError(f"no join from ({p0.real:.1f}, {p0.imag:.1f}) m to "
                         f"({target.real:.1f}, {target.imag:.1f}) m within the turn limits")
    return best[1], best[2]


def _distance_to_line(z: np.ndarray, a: complex, d: complex) -> np.ndarray:
    """Distance [m] of points z from the infinite line through a along unit d."""
    return np.abs(((z - a) * d.conjugate()).imag)


class Plan:
    """The timed reference of a mission (`sample(t)`, t on the node's clock [s]) and where
    it is along its lines (`spans`)."""

    def __init__(self, path: Path | None, spans: Sequence[LineSpan], boat: Boat,
                 limits: MissionLimits, t0: float, goal: complex, kind: str):
        self.path, self.spans, self.t0, self.goal, self.kind = path, list(spans), t0, goal, kind
        self.limits = limits
        #: route: arc length [m] at which each waypoint is passed (nearest the path)
        self.marks: list[float] = []
        accel = limits.mission_accel_mps2
        if path is None:  # hold where the boat is, its drift taken out first
            self.drift = DriftBlend(complex(boat.velocity), accel)
            self.duration_s = self.drift.T
            self.profile = None
            return
        _, t_start, _ = path.frames(np.array([0.0]))
        tangent = complex(t_start[0])
        along = max(0.0, (complex(boat.velocity) * tangent.conjugate()).real)
        self.profile = SpeedProfile(along, limits.mission_speed_mps, path.length, accel,
                                    slow_zones(path, limits))
        self.drift = DriftBlend(complex(boat.velocity) - along * tangent, accel)
        self.duration_s = max(self.profile.duration_s, self.drift.T)

    def arc_length(self, t: float) -> float:
        """s [m] along the path at t [s] (0 before the start, the length after the end)."""
        if self.profile is None:
            return 0.0
        return self.profile(t - self.t0)[0]

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        """(ζ*, ζ̇*, ζ̈*) at t [s]: the start before t0, the goal once arrived."""
        tau = t - self.t0
        if tau >= self.duration_s:
            return self.goal, 0j, 0j
        d, d_dot, d_ddot = self.drift(max(tau, 0.0))
        if self.profile is None:
            return self.goal + d, d_dot, d_ddot
        s, s_dot, s_ddot = self.profile(max(tau, 0.0))
        p, v, a = self.path.kinematics(s, s_dot, s_ddot)
        return p + d, v + d_dot, a + d_ddot

    def samples(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`sample` for an array of times [s]: (ζ*, ζ̇*, ζ̈*) arrays."""
        t = np.asarray(t, dtype=float)
        tau = np.maximum(t - self.t0, 0.0)
        d, d_dot, d_ddot = self.drift.many(tau)
        if self.profile is None:
            p, v, a = self.goal + d, d_dot, d_ddot
        else:
            s, s_dot, s_ddot = self.profile.many(tau)
            pos, tangent, kappa = self.path.frames(s)
            p = pos + d
            v = s_dot * tangent + d_dot
            a = s_ddot * tangent + s_dot * s_dot * kappa * 1j * tangent + d_ddot
        done = t - self.t0 >= self.duration_s
        p, v, a = (np.where(done, x0, x) for x, x0 in ((p, self.goal), (v, 0j), (a, 0j)))
        return p, v, a

    def from_here(self, boat: Boat, t: float, s_from: float) -> Plan:
        """The same path from arc length s_from [m] on, timed afresh from the boat at t
        [s] (its speed along the path, its drift taken out): a boat held back waits for
        nothing and is asked for no chase, and no loop is flown again."""
        tail = self.path.tail(s_from)
        spans = [LineSpan(sp.index, sp.a, sp.b, sp.s_lead - s_from, sp.s_start - s_from,
                          sp.s_end - s_from) for sp in self.spans if sp.s_end > s_from]
        plan = Plan(tail, spans, boat, self.limits, t, self.goal, self.kind)
        plan.marks = [m - s_from for m in self.marks]
        return plan

    def unfinished(self, t: float) -> list[LineSpan]:
        """The lines not yet finished at t [s] (the one the reference is on included)."""
        s = self.arc_length(t)
        return [sp for sp in self.spans if sp.s_end > s]


def slow_zones(path: Path, limits: MissionLimits, ds: float = 0.05
               ) -> list[tuple[float, float, float]]:
    """(s_a, s_b, v) where the path curves more than the limits allow at the cruise speed:
    v keeps the yaw rate v κ, the lateral acceleration v² κ and the yaw acceleration
    v² dκ/ds within them (the speed profile is down to v over [s_a, s_b]); zones too close
    to speed up between are merged."""
    cruise = limits.mission_speed_mps
    s = np.linspace(0.0, path.length, max(2, math.ceil(path.length / ds) + 1))
    _, _, k = path.frames(s)
    k_rate = np.abs(np.gradient(k, s))  # dκ/ds: the yaw acceleration is v² dκ/ds
    k = np.abs(k)
    v = np.minimum(cruise, np.minimum(
        np.sqrt(limits.mission_turn_accel_mps2 / np.maximum(k, 1e-12)),
        limits.mission_yaw_rate_max_rps / np.maximum(k, 1e-12)))
    v = np.minimum(v, np.sqrt(limits.mission_yaw_accel_max_rps2 / np.maximum(k_rate, 1e-12)))
    slow = v < cruise * (1.0 - 1e-6)
    zones: list[list[float]] = []
    for i in np.flatnonzero(slow):
        if zones and s[i] - zones[-1][1] <= 1.5 * ds:
            zones[-1][1], zones[-1][2] = float(s[i]), min(zones[-1][2], float(v[i]))
        else:
            zones.append([float(s[i]), float(s[i]), float(v[i])])
    k_acc = 1.875 / limits.mission_accel_mps2
    merged: list[list[float]] = []
    for z in zones:
        if merged:
            last = merged[-1]
            lo, hi = sorted((last[2], z[2]))
            if z[0] - last[1] < 0.5 * k_acc * (hi * hi - lo * lo) + 0.5 * k_acc * (
                    cruise - hi) ** 2:
                last[1], last[2] = z[1], lo
                continue
        merged.append(z)
    # Widened by two samples and 1 % slower: the curvature peaks between samples.
    return [(max(a - 2 * ds, 0.0), min(b + 2 * ds, path.length), max(0.99 * v, 1e-3))
            for a, b, v in merged]


def plan_survey(lines: Sequence[tuple[complex, complex]], boat: Boat, limits: MissionLimits,
                t0: float, first_index: int = 0) -> Plan:
    """The survey of `lines` [(a, b), ...] in order, from the boat: ValueError when two
    consecutive lines cannot be joined within the limits and the turn allowance."""
    lines = [(complex(a), complex(b)) for a, b in lines]
    n = len(lines)
    dirs = [_unit(b - a) for a, b in lines]
    lead = [limits.lead_in_m] * n
    out = [limits.mission_run_out_m] * (n - 1) + [0.0]
    turns: list[list[Segment]] = []
    for i in range(n - 1):
        (a0, b0), (a1, _) = lines[i], lines[i + 1]
        d0, d1 = dirs[i], dirs[i + 1]
        antiparallel = abs(abs(cmath.phase(d1 / d0)) - math.pi) < 1e-6
        if antiparallel:
            rel = (a1 - lead[i + 1] * d1 - (b0 + out[i] * d0)) * d0.conjugate()
            if rel.real > 0.0:  # staggered ends: the turns start and end level
                out[i] += rel.real
            else:
                lead[i + 1] -= rel.real
            start = b0 + out[i] * d0
            lane = ((a1 - lead[i + 1] * d1 - start) * d0.conjugate()).imag
            speed = _turn_speed(start, cmath.phase(d0), lane, (a0, d0), (a1, d1), limits,
                                f"lines {first_index + i} and {first_index + i + 1}")
            # A slower turn: the run-out and the next lead-in grow by the distance the
            # speed takes to change, so the lines are flown at the cruise speed.
            grow = 0.5 * SMOOTHSTEP_PEAK / limits.mission_accel_mps2 * (
                limits.mission_speed_mps ** 2 - speed ** 2) + ZONE_MARGIN_M
            out[i] += grow
            lead[i + 1] += grow
            start = b0 + out[i] * d0
            turn = u_turn(start, cmath.phase(d0), lane, limits.turn_curvature(speed),
                          limits.sharpness(speed))
        else:
            start = b0 + out[i] * d0
            turn, ext = join(Boat(start, d0 * limits.mission_speed_mps, cmath.phase(d0)),
                             a1 - lead[i + 1] * d1, d1, limits)
            lead[i + 1] += ext
            off = _turn_offset(turn, (a0, d0), (a1, d1))
            if off > limits.mission_turn_allowance_m:
                raise ValueError(_allowance_problem(first_index + i, off, limits))
        turns.append(turn)
    a0 = lines[0][0]
    pieces, ext = join(boat, a0 - lead[0] * dirs[0], dirs[0], limits, lead_in_m=lead[0])
    lead[0] += ext
    spans = []
    s = sum(p.length for p in pieces)
    for i, ((a, b), d) in enumerate(zip(lines, dirs)):
        leg = abs(b - a)
        pieces.append(straight(a - lead[i] * d, cmath.phase(d), lead[i] + leg + out[i]))
        spans.append(LineSpan(first_index + i, a, b, s, s + lead[i], s + lead[i] + leg))
        s += lead[i] + leg + out[i]
        if i < n - 1:
            pieces += turns[i]
            s += sum(p.length for p in turns[i])
    return Plan(Path(pieces), spans, boat, limits, t0, lines[-1][1], "survey")


#: A turn that leaves the allowance at the cruise speed is tried this much slower, again
#: and again (tighter turns: the speed profile slows down for them), down to this share.
TURN_SLOWER, TURN_SLOWEST = 0.85, 0.1


def _turn_speed(start: complex, theta: float, lane: float, line0, line1,
                limits: MissionLimits, which: str) -> float:
    """The highest speed [m/s] (from the cruise speed down) at which the U-turn stays
    within the allowance; ValueError naming the lines when none does."""
    speed, off, why = limits.mission_speed_mps, math.inf, ""
    while speed >= TURN_SLOWEST * limits.mission_speed_mps:
        try:
            turn = u_turn(start, theta, lane, limits.turn_curvature(speed),
                          limits.sharpness(speed))
        except ValueError as exc:
            why = str(exc)
        else:
            off = _turn_offset(turn, line0, line1)
            if off <= limits.mission_turn_allowance_m:
                return speed
        speed *= TURN_SLOWER
    if math.isfinite(off):
        raise ValueError(f"{which}: the turn leaves the lines by {off:.2f} m even at "
                         f"{speed / TURN_SLOWER:.2g} m/s (mission_turn_allowance_m "
                         f"{limits.mission_turn_allowance_m:g}): lanes too close or too far "
                         "apart for the declared turn limits")
    raise ValueError(f"{which}: {why}")


def _turn_offset(turn, line0, line1) -> float:
    """The furthest [m] the turn gets from the nearer of the two lines (extended)."""
    pts = _turn_points(turn)
    if not pts.size:
        return 0.0
    off = np.minimum(_distance_to_line(pts, *line0), _distance_to_line(pts, *line1))
    return float(off.max())


def _allowance_problem(i: int, off: float, limits: MissionLimits) -> str:
    return (f"the turn from line {i} to {i + 1} leaves the lines by {off:.2f} m "
            f"(mission_turn_allowance_m {limits.mission_turn_allowance_m:g}): lanes too "
            "close or too far apart for the declared turn limits")


def _turn_points(turn: list[Segment]) -> np.ndarray:
    pts = [seg.frames(np.linspace(0.0, seg.length, 60))[0] for seg in turn if seg.length > 0]
    return np.concatenate(pts) if pts else np.zeros(0, complex)


def plan_route(pts: Sequence[complex], boat: Boat, limits: MissionLimits, t0: float) -> Plan:
    """Through the waypoints along straight legs, each corner a smooth turn of the declared
    radius (or the tightest the limits allow) inside it; to rest at the last one."""
    pts = [complex(p) for p in pts]
    if len(pts) == 1:
        return plan_goto(pts[0], boat, limits, t0)
    dirs = [_unit(b - a) for a, b in zip(pts, pts[1:])]
    legs = [abs(b - a) for a, b in zip(pts, pts[1:])]
    kappa = limits.turn_curvature()
    if limits.mission_turn_radius_m > 0.0:
        kappa = min(kappa, 1.0 / limits.mission_turn_radius_m)
    sharp = limits.sharpness()
    cut = [0.0] * len(pts)
    shapes: dict[int, list] = {}
    for i in range(1, len(pts) - 1):
        angle = cmath.phase(dirs[i] / dirs[i - 1])
        if abs(angle) < 1e-9:
            continue
        cut[i] = corner_tangent_m(angle, kappa, sharp)
        shapes[i] = smooth_turn_shape(angle, kappa, sharp)
    for i, leg in enumerate(legs):
        if cut[i] + cut[i + 1] > leg:
            raise ValueError(f"leg {i} ({leg:.2f} m) is shorter than its corner turns need "
                             f"({cut[i] + cut[i + 1]:.2f} m): lower mission_turn_radius_m "
                             "or space the waypoints")
    pieces, ext = join(boat, pts[0], dirs[0], limits)
    for i, d in enumerate(dirs):
        a = pts[i] + cut[i] * d - (ext * d if i == 0 else 0.0)
        length = legs[i] - cut[i] - cut[i + 1] + (ext if i == 0 else 0.0)
        pieces.append(straight(a, cmath.phase(d), length))
        if i + 1 in shapes:
            pieces += chain(pts[i + 1] - cut[i + 1] * d, cmath.phase(d), shapes[i + 1])
    path = Path(pieces)
    plan = Plan(path, [], boat, limits, t0, pts[-1], "route")
    s = np.linspace(0.0, path.length, max(2, int(path.length * 10) + 1))
    z, _, _ = path.frames(s)
    done = 0.0
    for w in pts:  # in order: each after the one before
        after = s >= done
        done = float(s[after][np.argmin(np.abs(z[after] - w))])
        plan.marks.append(done)
    plan.marks[-1] = path.length
    return plan


def plan_goto(goal: complex, boat: Boat, limits: MissionLimits, t0: float) -> Plan:
    """To the goal and hold it: straight from a boat at rest, a quintic curve from a
    moving one (arriving along the line from it to the goal)."""
    goal, p0 = complex(goal), complex(boat.position)
    if abs(goal - p0) < 1e-3:
        return plan_hold(boat, limits, t0)
    d = _unit(goal - p0)
    if abs(boat.velocity) <= AT_REST_MPS:
        path = Path([straight(p0, cmath.phase(d), abs(goal - p0))])
    else:
        path = Path(join(boat, goal, d, limits, extend=False)[0])
    return Plan(path, [], boat, limits, t0, goal, "goto")


def plan_hold(boat: Boat, limits: MissionLimits, t0: float) -> Plan:
    """Station keeping where the boat comes to rest: a moving boat brakes straight ahead
    at the declared acceleration (a quintic smoothstep: 1.875 v / a seconds, half that
    many times v metres), one at rest holds where it is."""
    v = abs(boat.velocity)
    if v <= 1e-3:
        return Plan(None, [], boat, limits, t0, complex(boat.position), "hold")
    heading = cmath.phase(boat.velocity)
    length = 0.5 * SMOOTHSTEP_PEAK / limits.mission_accel_mps2 * v * v
    path = Path([straight(boat.position, heading, length)])
    return Plan(path, [], boat, limits, t0, complex(path.frames(np.array([length]))[0][0]),
                "hold")
