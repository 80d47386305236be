"""A mission as it runs: started, followed, re-planned from the boat, paused, resumed,
cancelled (ROS-free; the trajectory node hosts one, the offline tools another).

The reference's progress follows the boat, not the clock: whenever the boat is further
than `replan_m` from where its reference is (a pause, the controllers disarmed or
inactive, a current stronger than the boat), the rest of the mission is planned again
from the boat's state (the line it was on from its lead-in), so nothing ever asks for a
chase. A new mission replaces the one running from where the boat is; a survey starts at
whichever of its two ends is nearer the boat.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from heol_usv_ros.mission.inputs import checked_points, inside_polygon, shape_of, survey_lines
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.plan import (
    Boat,
    Plan,
    plan_goto,
    plan_hold,
    plan_route,
    plan_survey,
)
from heol_usv_ros.validation import ConfigError, number, reject_unknown, vector2

#: [m] the rest of a line shorter than this is left out of a resumed or re-planned survey
MIN_LINE_M = 1.0


@dataclass(frozen=True)
class Task:
    """What remains to do: `kind` survey (lines, the first one's index), route (points)
    or goto (points[0])."""

    kind: str
    points: tuple[complex, ...] = ()
    lines: tuple[tuple[complex, complex], ...] = ()
    first_index: int = 0


def _reversed_survey(lines: Sequence[tuple[complex, complex]]
                     ) -> list[tuple[complex, complex]]:
    return [(b, a) for a, b in reversed(lines)]


class MissionSession:
    """The running mission of one boat: its task, its plan, its state."""

    def __init__(self, limits: MissionLimits, shape: str = "auto", replan_m: float = 3.0,
                 geofence: Sequence[complex] = ()):
        self.limits, self.shape, self.replan_m = limits, shape, replan_m
        self.geofence = list(geofence)
        self.task: Task | None = None
        self.plan: Plan | None = None
        self.paused = False
        self.count = 0  # missions started
        self.replans = 0

    # -- what the operator does -------------------------------------------------------
    def start(self, points: Sequence[complex], boat: Boat, now: float,
              shape: str | None = None) -> Plan:
        """Plan the mission of `points` (checked by `inputs.checked_points`) from the
        boat, read as `shape` (None: the session's); ValueError (one line) leaves the
        running one as it was."""
        shape = shape_of(points, shape or self.shape)
        if shape == "survey":
            lines = survey_lines(points)
            first, last = lines[0][0], lines[-1][1]
            if abs(boat.position - last) < abs(boat.position - first):
                lines = _reversed_survey(lines)  # start at the nearer end
            task = Task("survey", lines=tuple(lines))
        elif shape == "line":
            if len(points) < 2:
                raise ValueError("mission_shape line needs two waypoints")
            task = Task("survey", lines=((points[0], points[1]),))
        elif shape == "goto":
            task = Task("goto", points=(points[-1],))
        else:
            task = Task("route", points=tuple(points))
        plan = self._plan(task, boat, now)
        self.task, self.plan, self.paused = task, plan, False
        self.count += 1
        return plan

    def hold(self, boat: Boat, now: float) -> Plan:
        """Station keeping where the boat is; the task is kept (resume goes on with it)."""
        self.task = self.remaining(now) if self.plan is not None else self.task
        self.plan = plan_hold(boat, self.limits, now)
        return self.plan

    def pause(self, boat: Boat, now: float) -> Plan:
        plan = self.hold(boat, now)
        self.paused = True
        return plan

    def resume(self, boat: Boat, now: float) -> Plan:
        """The rest of the task, from the boat (ValueError when there is none)."""
        if self.task is None:
            raise ValueError("nothing to resume: no mission, or it was cancelled")
        self.plan, self.paused = self._plan(self.task, boat, now), False
        return self.plan

    def cancel(self, boat: Boat, now: float) -> Plan:
        self.task, self.paused = None, False
        self.plan = plan_hold(boat, self.limits, now)
        return self.plan

    # -- what the boat does -------------------------------------------------------------
    def follow(self, boat: Boat, now: float) -> str | None:
        """Re-plan from the boat when it is further than replan_m from its reference; the
        reason (one line) when it did, else None."""
        plan = self.plan
        if plan is None or self.paused:
            return None
        ref = plan.sample(now)[0]
        off = abs(boat.position - ref)
        if off <= self.replan_m:
            return None
        if plan.path is not None and plan.kind != "hold":
            # Held back but still on its path (a slow turn, a current): the rest of the
            # same path, timed from where the boat is on it.
            s_now = plan.arc_length(now)
            s_boat, d = plan.path.nearest(boat.position, s_now - 4.0 * self.replan_m, s_now)
            if d <= 0.5 * self.replan_m:
                self.plan = plan.from_here(boat, now, s_boat)
                self.replans += 1
                return (f"boat {off:.1f} m behind its reference, {d:.1f} m off its path: the "
                        "rest of the path timed from where it is")
        task = self.remaining(now)
        if plan.kind == "hold" or task is None:
            task = Task("goto", points=(plan.goal,))
        self.task, self.plan = task, self._plan(task, boat, now)
        self.replans += 1
        what = (f"line {task.first_index + 1} from its lead-in" if task.kind == "survey"
                else f"the {task.kind} to its end")
        return f"boat {off:.1f} m from its reference: re-planned from where it is ({what})"

    def remaining(self, now: float) -> Task | None:
        """What the plan has not done by now."""
        plan, task = self.plan, self.task
        if plan is None or task is None:
            return task
        if plan.kind == "survey":
            left = plan.unfinished(now)
            lines = [(sp.a, sp.b) for sp in left]
            if left:
                # The line the reference is on goes on from where it is (less an overlap
                # of replan_m, as far as the boat may be behind it), not from its start: a
                # pause near a line's end resumed from its start looped 50 m back.
                first = left[0]
                done = plan.arc_length(now) - first.s_start - self.replan_m
                if done > 0.0:
                    a = first.a + (first.b - first.a) / abs(first.b - first.a) * done
                    lines[0] = (a, first.b)
                    if abs(first.b - a) < MIN_LINE_M:
                        lines.pop(0)
                        left = left[1:]
            if not lines:
                return Task("goto", points=(plan.goal,))
            return Task("survey", lines=tuple(lines), first_index=left[0].index)
        if plan.kind == "route":
            s = plan.arc_length(now)
            pts = [p for p, m in zip(task.points, plan.marks) if m > s]
            return Task("route", points=tuple(pts)) if pts else Task("goto", (plan.goal,))
        return task if plan.kind != "hold" else task

    def progress(self, now: float) -> dict[str, str]:
        """Where the mission is, for /diagnostics."""
        plan = self.plan
        if plan is None:
            return {"mission": "none"}
        out = {"mission": str(self.count), "kind": plan.kind, "replans": str(self.replans),
               "state": "paused" if self.paused else (
                   "holding" if now >= plan.t0 + plan.duration_s else "running"),
               "time_to_go_s": f"{max(0.0, plan.t0 + plan.duration_s - now):.1f}"}
        if plan.spans:
            s = plan.arc_length(now)
            left = [sp for sp in plan.spans if sp.s_end > s]
            if left:
                sp = left[0]
                out["line"] = f"{sp.index + 1}"
                out["along_line_m"] = f"{max(0.0, s - sp.s_start):.1f}"
        return out

    # -- internals ----------------------------------------------------------------------
    def _plan(self, task: Task, boat: Boat, now: float) -> Plan:
        lim = self.limits
        if task.kind == "survey":
            plan = plan_survey(task.lines, boat, lim, now, task.first_index)
        elif task.kind == "route":
            plan = plan_route(task.points, boat, lim, now)
        else:
            plan = plan_goto(task.points[0], boat, lim, now)
        self._check_fence(plan)
        return plan

    def _check_fence(self, plan: Plan) -> None:
        if len(self.geofence) < 3 or plan.path is None:
            return
        s = np.linspace(0.0, plan.path.length, max(2, int(plan.path.length) + 1))
        p, _, _ = plan.path.frames(s)
        inside = inside_polygon(p, self.geofence)
        if not all(inside):
            q = p[inside.index(False)]
            raise ValueError(f"the mission leaves the geofence at ({q.real:.1f}, "
                             f"{q.imag:.1f}) m")

    def outside_fence(self, position: complex) -> bool:
        return len(self.geofence) >= 3 and not inside_polygon([position], self.geofence)[0]


@dataclass(frozen=True)
class Event:
    """A step of a scripted mission at `at_s` [s]: a new survey or route (`points`), or a
    pause of `pause_s` [s] then resume."""

    at_s: float
    points: tuple[complex, ...] = ()
    pause_s: float = 0.0


class ScriptedMission:
    """A mission and its events planned ahead, each from the reference's own state then
    (offline: the boat tracks it within centimetres; the trajectory node's `type: script`
    publishes the same): `sample(t)` is the plan in force at t."""

    def __init__(self, points: Sequence[complex], events: Sequence[Event], boat: Boat,
                 limits: MissionLimits, shape: str = "auto"):
        session = MissionSession(limits, shape)
        self.plans = [session.start(list(points), boat, 0.0)]
        #: (time [s], plan) of each join: the start, every new mission, every resume
        self.joins = [(0.0, self.plans[0])]
        heading = boat.heading
        for ev in sorted(events, key=lambda e: e.at_s):
            p, v, _ = self.sample(ev.at_s)
            here = Boat(p, v, float(np.angle(v)) if abs(v) > 1e-9 else heading)
            if ev.points:
                self.plans.append(session.start(list(ev.points), here, ev.at_s))
                self.joins.append((ev.at_s, self.plans[-1]))
            elif ev.pause_s > 0.0:
                self.plans.append(session.pause(here, ev.at_s))
                t = ev.at_s + ev.pause_s
                p, v, _ = self.sample(t)
                self.plans.append(session.resume(Boat(p, v, here.heading), t))
                self.joins.append((t, self.plans[-1]))
        last = self.plans[-1]
        #: [s] when the last plan comes to rest (the hold after it)
        self.end_s = last.t0 + last.duration_s

    def plan_at(self, t: float) -> Plan:
        return [p for p in self.plans if p.t0 <= t][-1] if t >= 0.0 else self.plans[0]

    def sample(self, t: float) -> tuple[complex, complex, complex]:
        return self.plan_at(t).sample(t)

    def line_at(self, t: float) -> tuple[complex, complex] | None:
        """(a, unit direction d) of the survey line whose middle (10 % of it cut at each
        end) the plan in force at t [s] is on, else None (a join, a turn, the hold)."""
        return line_middle(self.plan_at(t), t)

    def line_cross_track(self, t: np.ndarray, position: np.ndarray) -> np.ndarray:
        """|cross-track| [m] of the boat at `position` (complex, odom) off the planned line
        whose middle the mission is on at each t [s]; NaN where it is on none."""
        out = np.full(len(t), np.nan)
        for i, (ti, z) in enumerate(zip(t, position)):
            line = self.line_at(float(ti))
            if line is not None:
                out[i] = abs(((z - line[0]) * line[1].conjugate()).imag)
        return out


def line_middle(plan: Plan, t: float) -> tuple[complex, complex] | None:
    """(a, unit direction d) of the survey line whose middle (10 % of it cut at each end)
    `plan` is on at t [s], else None (a join, a turn, the hold)."""
    if not plan.spans or t >= plan.t0 + plan.duration_s:
        return None
    s = plan.arc_length(t)
    for sp in plan.spans:
        cut = 0.1 * (sp.s_end - sp.s_start)
        if sp.s_start + cut <= s <= sp.s_end - cut:
            return sp.a, (sp.b - sp.a) / abs(sp.b - sp.a)
    return None


#: The keys of a scripted mission's mapping (a scenario's `reference: {type: mission}`)
SCRIPT_KEYS = {"type", "points", "events", "shape", *MissionLimits.__dataclass_fields__}


def _points(value: object, name: str) -> tuple[complex, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{name}: expected a list of [x, y] waypoints")
    return tuple(vector2({f"{name}[{i}]": p}, f"{name}[{i}]") for i, p in enumerate(value))


def scripted_from_dict(data: Mapping[str, Any], boat: Boat, prefix: str = "reference."
                       ) -> ScriptedMission:
    """A ScriptedMission from `{type: mission, points: [[x, y], ...], events: [{at_s,
    points} | {at_s, pause_s}], shape, mission_*}` planned from the boat; ConfigError
    (one line, naming the key) for a bad one."""
    reject_unknown(data, SCRIPT_KEYS, prefix)
    points = _points(data.get("points"), prefix + "points")
    events = []
    raw = data.get("events", [])
    if not isinstance(raw, list):
        raise ConfigError(f"{prefix}events: expected a list")
    for i, ev in enumerate(raw):
        name = f"{prefix}events[{i}]."
        if not isinstance(ev, Mapping):
            raise ConfigError(f"{name[:-1]}: expected a mapping")
        reject_unknown(ev, {"at_s", "points", "pause_s"}, name)
        at = number(ev, "at_s", name, lo=0.0, hi=1e7)
        if "points" in ev:
            events.append(Event(at, points=_points(ev["points"], name + "points")))
        else:
            events.append(Event(at, pause_s=number(ev, "pause_s", name, lo=0.0, lo_open=True,
                                                   hi=1e6)))
    limits = MissionLimits(**{k: number(data, k, prefix) for k in MissionLimits.__dataclass_fields__
                              if k in data}).validated()
    shape = str(data.get("shape", "auto"))
    try:
        return ScriptedMission(checked_points(points, 100_000, 1e7), events, boat, limits,
                               shape)
    except ValueError as exc:
        raise ConfigError(f"{prefix}points: {exc}") from None


def start_boat(state: Sequence[float]) -> Boat:
    """The boat of a state (x, y, ψ, u, v, ...) [m, rad, m/s in base_link]: world velocity."""
    x, y, psi, u, v = (float(c) for c in state[:5])
    return Boat(complex(x, y), complex(u, v) * complex(math.cos(psi), math.sin(psi)), psi)
