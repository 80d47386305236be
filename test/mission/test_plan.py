"""Mission plans: survey legs exactly on the planned lines, turns beyond their ends within
the declared allowance, curvature and its rate within the limits, a timed reference whose
acceleration and heading rate are continuous, joins from any boat state, the hold; and
waypoints refused in one line."""

import math

import numpy as np
import pytest

from heol_usv_ros.mission.inputs import (
    checked_points,
    inside_polygon,
    is_lawnmower,
    shape_of,
    survey_lines,
)
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.plan import Boat, plan_goto, plan_hold, plan_route, plan_survey

LIMITS = MissionLimits()
#: The issue's lawnmower: 60 m x 40 m, 10 m lanes, corners in order
CORNERS = [0j, 60 + 0j, 60 + 10j, 10j, 20j, 60 + 20j, 60 + 30j, 30j, 40j, 60 + 40j]
LINES = survey_lines(CORNERS)


def _timed(plan, dt=0.01):
    t = np.arange(plan.t0, plan.t0 + plan.duration_s + 5.0, dt)
    p, v, a = plan.samples(t)
    return t, p, v, a


@pytest.fixture(scope="module")
def survey():
    return plan_survey(LINES, Boat(-5 - 5j, 0j, 0.0), LIMITS, 100.0)


def test_every_leg_lies_exactly_on_its_line(survey):
    for span in survey.spans:
        s = np.linspace(span.s_lead, span.s_end, 500)
        p, t, k = survey.path.frames(s)
        d = (span.b - span.a) / abs(span.b - span.a)
        cross = ((p - span.a) * d.conjugate()).imag
        assert np.max(np.abs(cross)) < 1e-9
        assert np.max(np.abs(t - d)) < 1e-12 and np.max(np.abs(k)) < 1e-12
        # The lead-in is the declared length (5 s at the cruise speed) before the line.
        assert span.s_start - span.s_lead >= LIMITS.lead_in_m - 1e-9


def test_turns_are_beyond_the_lines_ends_and_within_the_allowance(survey):
    s = np.linspace(0.0, survey.path.length, 40001)
    p, _, _ = survey.path.frames(s)
    on_lines = np.zeros(s.shape, bool)
    for span in survey.spans:
        on_lines |= (s >= span.s_start) & (s <= span.s_end)
    joined = s < survey.spans[0].s_lead
    turning = ~on_lines & ~joined
    inside_box = (p.real > 1e-9) & (p.real < 60 - 1e-9)
    assert not np.any(turning & inside_box & (s > survey.spans[0].s_start))
    lanes = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    off = np.min(np.abs(p.imag[:, None] - lanes[None, :]), axis=1)
    assert 5.0 - 1e-3 <= np.max(off[~joined]) <= LIMITS.mission_turn_allowance_m


def test_curvature_is_continuous(survey):
    s = np.linspace(0.0, survey.path.length, 200001)
    _, _, k = survey.path.frames(s)
    ds = s[1] - s[0]
    slowest = 0.1 * LIMITS.mission_speed_mps  # the slowest a turn is ever flown
    assert np.max(np.abs(np.diff(k))) <= LIMITS.sharpness(slowest) * ds * (1 + 1e-6)
    assert np.max(np.abs(np.diff(k))) < 1e-3


def test_the_timed_reference_is_smooth_and_within_the_declared_limits(survey):
    t, p, v, a = _timed(survey)
    speed = np.abs(v)
    assert speed.max() <= LIMITS.mission_speed_mps * (1 + 1e-9)
    # ζ̈ continuous: no jump between 10 ms samples beyond what 10 ms of the yaw
    # acceleration and the surge jerk give.
    assert np.max(np.abs(np.diff(a))) < 0.01
    moving = speed > 0.05
    r = (v.conjugate() * a).imag[moving] / speed[moving] ** 2
    assert np.max(np.abs(r)) <= LIMITS.mission_yaw_rate_max_rps * (1 + 1e-6)
    r_dot = np.diff(r) / 0.01
    assert np.max(np.abs(r_dot)) <= LIMITS.mission_yaw_accel_max_rps2 * 1.01
    lateral = np.abs((v.conjugate() * a).imag / np.maximum(speed, 1e-9))[moving]
    assert np.max(lateral) <= LIMITS.mission_turn_accel_mps2 * (1 + 1e-6)
    along = ((v.conjugate() * a).real / np.maximum(speed, 1e-9))[moving]
    assert np.max(np.abs(along)) <= LIMITS.mission_accel_mps2 * (1 + 1e-6)
    # The end: at rest on the last waypoint, held.
    assert p[-1] == CORNERS[-1] and v[-1] == 0 and a[-1] == 0


@pytest.mark.parametrize("boat", [
    Boat(0.4j, 0j, 0.0),  # 0.4 m beside the first waypoint, at rest (the case)
    Boat(0.4j, 0j, math.pi),  # the same, bow the other way
    Boat(30 - 8j, 0j, 1.0),
    Boat(-20 + 15j, 1.0 + 0.2j, 0.2),  # moving
    Boat(70 + 25j, -0.8j, -1.57),  # moving, beyond the far end
])
def test_the_join_starts_on_the_boat_and_is_on_the_line_by_its_start(boat):
    plan = plan_survey(LINES, boat, LIMITS, 0.0)
    p, v, a = plan.sample(0.0)
    assert p == pytest.approx(boat.position) and v == pytest.approx(boat.velocity)
    span = plan.spans[0]
    t, p, v, a = _timed(plan, 0.02)
    s = plan.profile.many(t - plan.t0)[0]
    on_line = s >= span.s_start
    cross = np.abs(((p - span.a) * ((span.b - span.a) / 60).conjugate()).imag)
    assert np.max(cross[on_line & (s <= span.s_end)]) < 1e-6
    speed = np.abs(v)
    moving = speed > 0.05
    lateral = np.abs((v.conjugate() * a).imag / np.maximum(speed, 1e-9))[moving]
    assert np.max(lateral) <= LIMITS.mission_turn_accel_mps2 * 1.05 + 0.05


def test_a_survey_too_narrow_for_the_allowance_is_refused():
    # Lanes 2 m apart: mid-turn the reference is 1 m from both, whatever its speed.
    tight = MissionLimits(mission_turn_allowance_m=0.5)
    with pytest.raises(ValueError, match="mission_turn_allowance_m 0.5"):
        plan_survey([(0j, 60 + 0j), (60 + 2j, 2j)], Boat(-10 + 0j), tight, 0.0)


def test_a_turn_too_wide_at_the_cruise_speed_is_flown_slower():
    # 0.05 m/s^2 of lateral acceleration at 1 m/s: a 20 m radius, the turn would leave
    # 10 m lanes by 15 m; slower, it stays within the allowance.
    gentle = MissionLimits(mission_turn_accel_mps2=0.05)
    plan = plan_survey(LINES[:2], Boat(-10 + 0j), gentle, 0.0)
    s = np.linspace(plan.spans[0].s_end, plan.spans[1].s_start, 4000)
    p, _, _ = plan.path.frames(s)
    off = np.minimum(np.abs(p.imag), np.abs(p.imag - 10))
    assert off.max() <= gentle.mission_turn_allowance_m
    t, p, v, a = _timed(plan, 0.02)
    speed = np.abs(v)
    moving = speed > 0.05
    lateral = np.abs((v.conjugate() * a).imag / np.maximum(speed, 1e-9))[moving]
    assert lateral.max() <= 0.05 * (1 + 1e-6)


def test_staggered_line_ends_turn_level_beyond_the_longer_line():
    lines = [(0j, 50 + 0j), (60 + 10j, 5 + 10j)]
    plan = plan_survey(lines, Boat(-10 + 0j), LIMITS, 0.0)
    s = np.linspace(plan.spans[0].s_end, plan.spans[1].s_start, 2000)
    p, _, _ = plan.path.frames(s)
    assert np.min(p.real) >= 50.0 - 1e-9 and np.max(np.abs(np.diff(p))) < 0.1


def test_a_route_keeps_its_legs_and_turns_inside_its_corners():
    pts = [0j, 40 + 0j, 40 + 30j, 0 + 30j]
    plan = plan_route(pts, Boat(-10 + 0j), LIMITS, 0.0)
    s = np.linspace(0, plan.path.length, 20001)
    p, _, k = plan.path.frames(s)
    assert np.max(np.abs(k)) <= LIMITS.turn_curvature() * (1 + 1e-9)
    r = 1.0 / LIMITS.turn_curvature()  # cut by about R (1/cos 45° - 1), clothoids aside
    assert np.min(np.abs(p - (40 + 0j))) < 1.2 * r * (math.sqrt(2) - 1)
    assert np.all(p.real <= 40 + 1e-9) and np.all(p.imag <= 30 + 1e-9)
    assert plan.sample(1e6)[0] == pts[-1]


def test_the_vectorised_samples_are_the_samples(survey):
    t = np.linspace(90.0, 100.0 + survey.duration_s + 10.0, 777)
    many = survey.samples(t)
    for i in range(0, 777, 37):
        one = survey.sample(t[i])
        assert all(abs(m[i] - o) < 1e-12 for m, o in zip(many, one))


def test_go_to_and_hold():
    plan = plan_goto(20 + 5j, Boat(0j), LIMITS, 0.0)
    t, p, v, a = _timed(plan)
    assert p[-1] == 20 + 5j and np.max(np.abs(((p - 0) * np.conj(20 + 5j)).imag)) < 1e-6 * 21
    # A moving boat brakes straight ahead: v T / 2 metres in T = 1.875 v / a seconds.
    hold = plan_hold(Boat(3 + 1j, 0.2 + 0j), LIMITS, 0.0)
    T = 1.875 * 0.2 / LIMITS.mission_accel_mps2
    assert hold.sample(0.0)[1] == pytest.approx(0.2) and hold.duration_s == pytest.approx(T)
    assert hold.sample(1e3) == (pytest.approx(3 + 1j + 0.1 * T), 0j, 0j)
    assert plan_hold(Boat(3 + 1j), LIMITS, 0.0).sample(5.0) == (3 + 1j, 0j, 0j)


@pytest.mark.parametrize("points, why", [
    ([], "at least one waypoint"),
    ([0j, complex(math.nan, 0)], "waypoint 1 is not finite"),
    ([0j, complex(math.inf, 1)], "waypoint 1 is not finite"),
    ([0j, 10 + 0j, 10 + 0.1j], "waypoints 1 and 2 are 0.1 m apart"),
    ([0j, 0j], "waypoints 0 and 1 are 0 m apart"),
    ([0j, 1e6 + 0j], "waypoint 1 is 1000000 m from the origin"),
    ([complex(i, 0) for i in range(2000)], "2000 waypoints (more than"),
])
def test_bad_waypoints_are_refused_in_one_line(points, why):
    with pytest.raises(ValueError, match=None) as info:
        checked_points(points, 1000, 5e4)
    assert why in str(info.value) and "\n" not in str(info.value)


def test_auto_reads_a_lawnmower_as_a_survey_and_anything_else_as_a_route():
    assert is_lawnmower(CORNERS) and shape_of(CORNERS, "auto") == "survey"
    assert shape_of([0j, 10 + 0j, 10 + 10j], "auto") == "route"
    assert shape_of([5 + 5j], "auto") == "goto"
    with pytest.raises(ValueError, match="mission_shape 'zigzag'"):
        shape_of(CORNERS, "zigzag")


def test_inside_polygon():
    square = [0j, 10 + 0j, 10 + 10j, 10j]
    assert inside_polygon([5 + 5j, 15 + 5j, -1 + 0j, 9.9 + 9.9j], square) == [
        True, False, False, True]
