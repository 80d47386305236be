"""A running mission: re-tasked, paused and resumed from where the reference is, re-planned
from a boat far behind it, the rest of a route; a scripted one read from its mapping and
the trajectory node's `type: script` publishing the same reference."""

import re

import numpy as np
import pytest

from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.plan import Boat
from heol_usv_ros.mission.session import (
    Event,
    MissionSession,
    ScriptedMission,
    Task,
    scripted_from_dict,
)
from heol_usv_ros.validation import ConfigError

A = [0j, 60 + 0j, 60 + 10j, 10j, 20j, 60 + 20j]
B = [5j, 60 + 5j, 60 + 15j, 15j]


def _continuous_at(mission, t, tol_p=1e-6, tol_v=1e-6):
    before, after = mission.sample(t - 1e-7), mission.sample(t)
    assert abs(before[0] - after[0]) < tol_p and abs(before[1] - after[1]) < tol_v


def test_a_re_task_and_a_pause_start_from_the_reference_where_it_is():
    m = ScriptedMission(A, [Event(100.0, points=tuple(B)), Event(200.0, pause_s=15.0)],
                        Boat(-3 - 4j, 0.3 + 0.1j, 0.7), MissionLimits())
    assert [p.kind for p in m.plans] == ["survey", "survey", "hold", "survey"]
    for t in (100.0, 200.0, 215.0):
        _continuous_at(m, t)
    hold = m.plans[2]
    # Braking straight ahead at the declared acceleration, slower all the way.
    speeds = [abs(hold.sample(t)[1]) for t in np.arange(200.0, 230.0, 0.5)]
    assert all(b <= a + 1e-12 for a, b in zip(speeds, speeds[1:]))
    brake_s = 1.875 * speeds[0] / MissionLimits().mission_accel_mps2
    assert hold.sample(200.0 + brake_s + 1e-6) == (hold.goal, 0j, 0j)
    # The resume goes on with the line the pause interrupted, from its lead-in.
    resumed = m.plans[3]
    interrupted = [sp for sp in m.plans[1].spans if sp.s_end > m.plans[1].arc_length(200.0)]
    assert resumed.spans[0].index == interrupted[0].index


def test_follow_re_plans_from_a_boat_far_from_its_reference_and_not_otherwise():
    s = MissionSession(MissionLimits(), replan_m=3.0)
    s.start(A, Boat(-5 + 0j), 0.0)
    ref = s.plan.sample(50.0)[0]
    assert s.follow(Boat(ref + 1.0), 50.0) is None
    why = s.follow(Boat(ref + 8j), 50.0)
    assert why and "re-planned" in why and s.replans == 1
    assert s.plan.sample(50.0)[0] == pytest.approx(ref + 8j)


def test_the_rest_of_a_route_after_a_pause():
    s = MissionSession(MissionLimits(), shape="route")
    pts = [0j, 40 + 0j, 40 + 40j, 80 + 40j]
    s.start(pts, Boat(-5 + 0j), 0.0)
    t = 70.0  # on the second leg
    s.pause(Boat(s.plan.sample(t)[0]), t)
    assert s.task.kind == "route" and s.task.points == tuple(pts[2:])


def test_a_scripted_mission_is_read_with_its_errors_named():
    spec = {"type": "mission", "points": [[0, 0], [60, 0], [60, 10], [0, 10]],
            "events": [{"at_s": 50.0, "pause_s": 10.0}], "mission_speed_mps": 0.8}
    m = scripted_from_dict(spec, Boat(-3 + 0j))
    assert m.plans[0].limits.mission_speed_mps == 0.8 and len(m.plans) == 3
    for bad, key in ((dict(spec, events=[{"at_s": 5.0, "wait": 1}]), "events[0].wait"),
                     (dict(spec, points=[[0, 0], [0, 0.1]]), "points"),
                     (dict(spec, mission_speed_mps=-1.0), "mission_speed_mps"),
                     (dict(spec, colour="red"), "colour")):
        with pytest.raises(ConfigError, match=re.escape(key)):
            scripted_from_dict(bad, Boat(-3 + 0j))


def test_the_s5_scenario_is_planned_from_its_initial_state_and_its_params_reproduce_it():
    import json

    from heol_usv_ros.mission.session import start_boat
    from heol_usv_ros.tools.params_files import scenario_params
    from heol_usv_ros.tools.scenario import load_scenario

    s = load_scenario("s5_otter_survey_mission")
    p0, v0, _ = s.reference.sample(0.0)
    x, y, psi, u, v = s.initial_state[:5]
    assert p0 == complex(x, y)
    assert v0 == pytest.approx(complex(u, v) * np.exp(1j * psi))
    traj = scenario_params(s, "s5_otter_survey_mission")["/**/trajectory"]["ros__parameters"]
    again = scripted_from_dict(json.loads(traj["script"]), start_boat(traj["script_start"]))
    t = np.linspace(0.0, s.duration_s, 997)
    assert all(again.sample(x) == s.reference.sample(x) for x in t)


def test_a_boat_held_back_on_its_path_gets_the_rest_of_the_path_timed_from_it():
    s = MissionSession(MissionLimits(), replan_m=3.0)
    s.start(A, Boat(-5 + 0j), 0.0)
    old = s.plan
    t = 60.0
    s_now = old.arc_length(t)
    behind = old.path.frames(np.array([s_now - 5.0]))[0][0]  # 5 m back along its path
    why = s.follow(Boat(behind, 0.5 + 0j, 0.0), t)
    assert why and "rest of the path" in why
    new = s.plan
    assert new.sample(t)[0] == pytest.approx(behind, abs=0.06)
    # The same points from there on: the path's end, its lines, its length less 5 m.
    assert new.goal == old.goal and len(new.spans) == len(old.spans)
    assert new.path.length == pytest.approx(old.path.length - (s_now - 5.0), abs=0.06)
    far = old.path.frames(np.array([old.path.length]))[0][0]
    assert abs(new.path.frames(np.array([new.path.length]))[0][0] - far) < 1e-9


def test_a_missions_own_shape_overrides_the_sessions():
    # The follow_mission goal's shape: the lawnmower's corners as one line or a goal, a
    # wider one as a route; the session's own (auto: a survey) when none is given.
    boat = Boat(-3 - 4j, 0j, 0.0)
    session = MissionSession(MissionLimits())
    assert session.start(A, boat, 0.0).kind == "survey"
    wide = [0j, 60 + 0j, 60 + 60j, 60j]
    assert session.start(wide, boat, 0.0, "route").kind == "route"
    line = session.start(A, boat, 0.0, "line")
    assert line.kind == "survey" and [(sp.a, sp.b) for sp in line.spans] == [(A[0], A[1])]
    goto = session.start(A, boat, 0.0, "goto")
    assert goto.kind == "goto" and goto.goal == A[-1]
    with pytest.raises(ValueError, match="spiral"):
        session.start(A, boat, 0.0, "spiral")
    assert session.count == 4 and session.plan is goto  # the refused one changed nothing


def test_a_line_paused_in_its_middle_is_resumed_from_there_less_the_overlap():
    # The wall-clock survey paused 3 m before a 40 m line's end was resumed from the line's
    # start: a 50 m loop back. Now the rest of the line, from replan_m before the pause.
    session = MissionSession(MissionLimits(), replan_m=3.0)
    boat = Boat(-8 + 0j, 1 + 0j, 0.0)
    plan = session.start(A, boat, 0.0)
    first = plan.spans[0]
    t = next(t for t in np.arange(0.0, plan.duration_s, 0.1)
             if plan.arc_length(t) >= first.s_start + 30.0)
    s_pause = plan.arc_length(t)
    p, v, _ = plan.sample(t)
    session.pause(Boat(p, v, 0.0), t)
    along = s_pause - first.s_start - 3.0
    assert session.task.lines[0] == pytest.approx(
        (first.a + along * (first.b - first.a) / abs(first.b - first.a), first.b))
    assert session.task.lines[1:] == tuple((sp.a, sp.b) for sp in plan.spans[1:])
    assert session.task.first_index == first.index
    resumed = session.resume(Boat(p + 2.0, 0j, 0.0), t + 15.0)
    # The resumed line lies on the planned one: its start 3 m behind the pause point.
    assert abs(resumed.spans[0].a.imag - first.a.imag) < 1e-12
    assert resumed.spans[0].b == first.b
    # Near its end with a small overlap (replan_m 0.5), the rest shorter than MIN_LINE_M
    # (1 m): the line is done, the next one next.
    near = MissionSession(MissionLimits(), replan_m=0.5)
    near.plan, near.task = plan, Task("survey", lines=tuple((sp.a, sp.b) for sp in plan.spans))
    t_end = next(t for t in np.arange(0.0, plan.duration_s, 0.01)
                 if plan.arc_length(t) >= first.s_end - 0.2)
    assert near.remaining(t_end).lines[0] == (plan.spans[1].a, plan.spans[1].b)
    assert near.remaining(t_end).first_index == plan.spans[1].index


def test_the_cross_track_off_the_planned_lines_is_the_distance_to_the_user_s_line():
    m = ScriptedMission(A, [Event(100.0, points=tuple(B))], Boat(-3 - 4j, 0j, 0.7),
                        MissionLimits())
    t = np.arange(0.0, 300.0, 0.1)
    ref = np.array([m.sample(float(ti))[0] for ti in t])
    on = np.array([m.line_at(float(ti)) is not None for ti in t])
    assert on.sum() > 500 and (~on).sum() > 100  # legs' middles, and joins and turns
    # The reference's legs lie on the lines the user gave: A's before the re-task, B's after.
    own = m.line_cross_track(t, ref)
    assert np.all(np.isnan(own[~on])) and np.nanmax(own) < 1e-9
    lanes_a = {round(p.imag) for p in A}
    lanes_b = {round(p.imag) for p in B}
    assert {round(z.imag) for z in ref[on & (t < 100.0)]} <= lanes_a
    assert {round(z.imag) for z in ref[on & (t > 100.0)]} <= lanes_b
    # A boat beside the reference by d across the line (the lines run along x) is d off
    # it; one ahead along the line is on it.
    d = 0.37
    assert np.allclose(m.line_cross_track(t, ref + 1j * d)[on], d)
    assert np.allclose(m.line_cross_track(t, ref + 2.0)[on], 0.0, atol=1e-9)
