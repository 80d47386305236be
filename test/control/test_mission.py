"""Missions: the speed profile in closed form, the reference against its own derivatives,
the start where the boat is and the hold at the goal."""

import math

import numpy as np
import pytest

from heol_usv_ros.control.mission import SMOOTHSTEP_PEAK, DriftBlend, Mission, SpeedProfile


def _numeric(f, t, h=1e-4):
    return (f(t + h) - f(t - h)) / (2 * h)


@pytest.mark.parametrize("v0, cruise, length", [(0.0, 1.5, 100.0), (0.8, 1.5, 100.0),
                                                (2.5, 1.5, 100.0), (0.0, 1.5, 3.0),
                                                (1.0, 1.5, 1.0)])
def test_speed_profile_is_c2_bounded_and_covers_the_path(v0, cruise, length):
    a = 0.2
    prof = SpeedProfile(v0, cruise, length, a)
    ts = np.linspace(-1.0, prof.duration_s + 1.0, 4001)
    s, v, acc = map(np.array, zip(*(prof(t) for t in ts)))
    assert prof(0.0)[:2] == (0.0, v0) and prof(prof.duration_s) == (length, 0.0, 0.0)
    assert np.all(np.diff(s) >= -1e-12) and s.max() == pytest.approx(length, abs=1e-9)
    inside = (ts > 0.01) & (ts < prof.duration_s - 0.01)
    # ṡ and s̈ are the derivatives of s and ṡ (an independent check of the closed forms).
    for t in ts[inside][::97]:
        assert _numeric(lambda x: prof(x)[0], t) == pytest.approx(prof(t)[1], abs=1e-6)
        assert _numeric(lambda x: prof(x)[1], t) == pytest.approx(prof(t)[2], abs=1e-5)
    # Continuous at the phase boundaries (C²), and the acceleration within accel_max unless
    # the boat is too fast to stop within the path.
    for ph in prof.phases[1:]:
        before, after = prof(ph.t0 - 1e-9), prof(ph.t0 + 1e-9)
        assert np.allclose(before, after, atol=1e-6)
    if 0.5 * SMOOTHSTEP_PEAK / a * v0 * v0 < length:
        assert np.abs(acc).max() <= a * (1 + 1e-9)
        assert v.max() <= max(cruise, v0) + 1e-12


def test_smoothstep_peak_acceleration_is_1_875_dv_over_t():
    prof = SpeedProfile(0.0, 1.0, 1000.0, 0.5)
    T = prof.phases[0].T
    assert T == pytest.approx(SMOOTHSTEP_PEAK * 1.0 / 0.5)
    assert prof(T / 2)[2] == pytest.approx(0.5, rel=1e-12)  # the peak, at mid-change


def test_mission_starts_where_the_boat_is_and_holds_the_goal():
    boat, vel = 3.0 - 4.0j, 0.5 + 0.0j
    m = Mission([10 + 0j, 20 + 10j], t0=100.0, position=boat, velocity=vel,
                cruise=1.5, accel_max=0.2)
    p, v, a = m.sample(100.0)
    assert p == pytest.approx(boat, abs=1e-9)
    assert v == pytest.approx(vel, abs=1e-9)  # the boat's velocity: no jump to chase
    end = m.t0 + m.duration_s
    assert m.sample(end + 5.0) == (20 + 10j, 0j, 0j)  # station keeping at the goal
    p_end, v_end, a_end = m.sample(end - 1e-6)
    assert abs(p_end - (20 + 10j)) < 1e-6 and abs(v_end) < 1e-6 and abs(a_end) < 1e-3
    # ζ̇*, ζ̈* are the derivatives of ζ* (the arc-length kinematics, independently).
    for t in np.linspace(100.5, end - 0.5, 23):
        assert _numeric(lambda x: m.sample(x)[0], t) == pytest.approx(m.sample(t)[1], abs=1e-6)
        assert _numeric(lambda x: m.sample(x)[1], t) == pytest.approx(m.sample(t)[2], abs=1e-5)
    speeds = [abs(m.sample(t)[1]) for t in np.linspace(100.0, end, 500)]
    assert max(speeds) == pytest.approx(1.5, rel=1e-6)  # long enough to cruise


def test_a_mission_to_where_the_boat_already_is_holds_it():
    m = Mission([1.0 + 0.01j], t0=0.0, position=1.0 + 0j, velocity=0j, cruise=1.5,
                accel_max=0.2)
    assert m.sample(0.0) == (1.0 + 0j, 0j, 0j)  # within MIN_SPACING_M: the boat is there
    assert m.duration_s == 0.0 and math.isfinite(abs(m.sample(1e9)[0]))


def test_drift_blend_starts_at_the_drift_and_ends_at_rest_within_the_acceleration():
    dv, a = 0.3 - 0.1j, 0.1
    d = DriftBlend(dv, a)
    assert d(0.0) == (0j, dv, pytest.approx(-6 * dv / d.T))
    assert abs(d(0.0)[2]) == pytest.approx(a)  # the largest |δ̈|, at the start
    ts = np.linspace(0.0, d.T, 2001)
    assert max(abs(d(t)[2]) for t in ts) <= a * (1 + 1e-12)
    assert d(d.T) == (0j, 0j, 0j) and all(abs(x) < 1e-8 for x in d(d.T * (1 - 1e-9)))
    for t in ts[1:-1:157]:
        assert _numeric(lambda x: d(x)[0], t) == pytest.approx(d(t)[1], abs=1e-7)
        assert _numeric(lambda x: d(x)[1], t) == pytest.approx(d(t)[2], abs=1e-7)


def test_a_drifting_boat_is_carried_then_brought_onto_the_path():
    # Drifting across the path at 0.3 m/s when the mission comes: the reference starts
    # with that velocity (no chase), and is on the path once the drift is taken out.
    m = Mission([50 + 0j], t0=0.0, position=0j, velocity=0.3j, cruise=1.0, accel_max=0.1)
    p, v, _ = m.sample(0.0)
    assert p == 0j and v == pytest.approx(0.3j, abs=1e-12)
    later = m.drift.T + 0.1
    assert abs(m.sample(later)[0].imag) < 1e-9  # back on the straight path y = 0
    hold = Mission([], t0=0.0, position=2 + 1j, velocity=0.2 + 0j, cruise=1.0, accel_max=0.1)
    assert hold.sample(0.0) == (2 + 1j, 0.2 + 0j, pytest.approx(-6 * 0.2 / hold.drift.T))
    assert hold.sample(hold.duration_s + 1.0) == (2 + 1j, 0j, 0j)


LAWNMOWER = [5 + 0j, 45 + 0j, 45 + 12j, 5 + 12j, 5 + 24j, 45 + 24j]


def _distance_to_polyline(p: complex, pts) -> float:
    best = math.inf
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        t = min(1.0, max(0.0, ((p - a) * ab.conjugate()).real / abs(ab) ** 2))
        best = min(best, abs(p - (a + t * ab)))
    return best


def test_a_lawnmower_keeps_its_legs_and_cuts_its_corners():
    # Reproduction: one cubic spline through a lawnmower's waypoints swung 21.9 m off its
    # 12 m-apart legs (y from -5.4 to 45.8 for legs at 0, 12 and 24 m).
    start, c = 1.5 + 0j, 4.0
    pts = [start, *LAWNMOWER]
    old = Mission(LAWNMOWER, 0.0, start, 0j, cruise=1.0, accel_max=0.1)
    new = Mission(LAWNMOWER, 0.0, start, 0j, cruise=1.0, accel_max=0.1, corner_m=c)
    s = np.linspace(0.0, 1.0, 3001)
    off_old = max(_distance_to_polyline(old.path.kinematics(x * old.path.length, 1, 0)[0],
                                        pts) for x in s)
    assert off_old > 20.0
    on_new = [new.path.kinematics(x * new.path.length, 1.0, 0.0) for x in s]
    off = np.array([_distance_to_polyline(p, pts) for p, _, _ in on_new])
    # A 90° corner turned between knots c before and after it: the path passes about
    # 0.35 c inside the waypoint.
    assert off.max() < 0.4 * c
    corners = LAWNMOWER[:-1]
    far = np.array([min(abs(p - w) for w in corners) > 1.5 * c for p, _, _ in on_new])
    assert off[far].max() < 0.02  # the legs are straight, not only near
    # C² and at unit speed along its arc length, the turn's radius about 0.9 c.
    accel = np.array([abs(a) for _, _, a in on_new])
    assert 1.0 / accel.max() > 0.8 * c
    assert all(abs(abs(v) - 1.0) < 1e-6 for _, v, _ in on_new)
    # The mission still starts where the boat is and ends on the last waypoint.
    assert new.sample(0.0)[0] == pytest.approx(start, abs=1e-9)
    assert new.sample(new.duration_s + 1.0) == (45 + 24j, 0j, 0j)


def test_corner_knots_limits_each_cut_to_its_legs_and_zero_keeps_the_waypoints():
    from heol_usv_ros.control.mission import CORNER_SHARE, corner_knots

    pts = [0j, 2 + 0j, 2 + 40j]  # a 2 m first leg: its corner is cut 0.8 m, not 3
    knots = corner_knots(pts, 3.0)
    assert knots[0] == 0j and knots[-1] == 2 + 40j
    assert 2 + 0j not in knots
    assert min(abs(k - (2 + 0j)) for k in knots) == pytest.approx(CORNER_SHARE * 2.0)
    assert max(abs(b - a) for a, b in zip(knots[:-1], knots[1:])) <= 0.5 * 3.0 + 1e-12
    assert corner_knots(pts, 0.0) == pts


def test_turns_are_travelled_at_the_speed_their_curvature_allows():
    from heol_usv_ros.control.mission import turn_zones

    a_turn, cruise, accel = 0.05, 1.0, 0.1
    m = Mission(LAWNMOWER, 0.0, 1.5 + 0j, 0j, cruise=cruise, accel_max=accel, corner_m=4.0,
                turn_accel=a_turn)
    zones = turn_zones(m.path, cruise, a_turn, accel)
    assert len(zones) == 2  # the two U-turns (each of two corners, merged)
    prof = m.profile
    ts = np.linspace(0.0, prof.duration_s, 40001)
    s, v, acc = map(np.array, zip(*(prof(t) for t in ts)))
    assert np.all(np.diff(s) >= -1e-12) and s[-1] == pytest.approx(m.path.length)
    # Within every zone the speed is the zone's, and the lateral acceleration within
    # a_turn everywhere the curvature is sampled.
    for s_a, s_b, v_z in zones:
        inside = (s >= s_a) & (s <= s_b)
        assert inside.any() and np.all(v[inside] <= v_z + 1e-9)
    kappa = np.array([abs(m.path.kinematics(x, 1.0, 0.0)[2]) for x in s[::40]])
    assert np.all(v[::40] ** 2 * kappa <= a_turn * (1 + 1e-6) + 1e-9)
    # C²: speed and acceleration continuous at every phase boundary, the acceleration
    # within accel_max (there is room for every change on this path).
    for ph in prof.phases[1:]:
        assert np.allclose(prof(ph.t0 - 1e-9), prof(ph.t0 + 1e-9), atol=1e-6)
    assert np.abs(acc).max() <= accel * (1 + 1e-9)
    # ṡ and s̈ are the derivatives of s and ṡ.
    for t in ts[1:-1:2003]:
        assert _numeric(lambda x: prof(x)[0], t) == pytest.approx(prof(t)[1], abs=1e-6)
        assert _numeric(lambda x: prof(x)[1], t) == pytest.approx(prof(t)[2], abs=1e-5)


def test_without_slow_zones_the_profile_is_the_cruise_profile():
    # The general construction gives the closed-form three phases exactly.
    prof = SpeedProfile(0.5, 1.0, 60.0, 0.1)
    k = SMOOTHSTEP_PEAK / 0.1
    assert [(p.v_a, p.v_b) for p in prof.phases] == [(0.5, 1.0), (1.0, 1.0), (1.0, 0.0)]
    assert prof.phases[0].T == pytest.approx(k * 0.5)
    d1, d3 = 0.5 * k * (1.0 - 0.25), 0.5 * k * 1.0
    assert prof.phases[1].T == pytest.approx(60.0 - d1 - d3)
