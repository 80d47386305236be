"""The bounds that protect HEOL follow from the declared limits, the same rule for every
scenario (no number read off a run): the heading bound yaw_moment_max / (I_r k_ψ), the
estimator's heading reach the smaller of it and one fixed angle, F̂ within
surge_force_max / m_u, the heading integral within a quarter of the yaw moment, ψ* led by
the PD loop's lag k_r / k_ψ."""

from __future__ import annotations

import math

import pytest

from heol_usv_ros.control.defaults import (
    HEADING_REACH_RAD,
    HOLD_BEYOND_RAD,
    HULL_FIT_S,
    INTEGRAL_SHARE,
    heading_bound,
    heading_lead,
)
from heol_usv_ros.declare import NO_LIMIT
from heol_usv_ros.tools.scenario import load_scenario, scenario_from_dict


@pytest.mark.parametrize("name", ["s3_otter_figure8", "s4_otter_survey"])
def test_otter_scenarios_ship_the_rule(name):
    s = load_scenario(name)
    ap, g = s.autopilot, s.controller.guidance
    assert ap.heading_error_max == pytest.approx(ap.yaw_moment_max / (ap.I_r * ap.k_psi))
    assert 0.3 < ap.heading_error_max < 0.4  # the Otter: 73.6 N m over 42.65 kg m^2 x 5.06
    assert g.heading_reach_rad == HEADING_REACH_RAD < ap.heading_error_max
    # F̂ held where the surge force cannot point along q: geometry, the same for any boat.
    assert g.hold_beyond_rad == HOLD_BEYOND_RAD == pytest.approx(math.pi / 2)
    assert ap.type == "pid"
    # k_i ∫ψ̃ at its bound asks a quarter of the yaw moment, whatever k_i and I_r.
    assert ap.k_i * ap.integral_limit * ap.I_r == pytest.approx(
        INTEGRAL_SHARE * ap.yaw_moment_max)
    assert g.heading_lead_s == pytest.approx(ap.k_r / ap.k_psi) == heading_lead(ap)
    assert g.hull_fit_s == HULL_FIT_S  # F̂'s hull-fixed part carried over its lag
    guidance = s.controller.make()
    assert guidance.law.authority == pytest.approx(g.surge_force_max / g.m_u)  # 2.8 m/s^2
    assert s.controller.params_of().fhat_max == math.inf  # nothing tuned on top


@pytest.mark.parametrize("name", ["s1_hovercraft_line", "s2_otter_circle"])
def test_without_declared_limits_there_is_no_bound(name):
    s = load_scenario(name)
    assert s.autopilot.heading_error_max == math.inf
    assert s.controller.guidance.heading_reach_rad == math.inf
    assert s.controller.guidance.heading_lead_s == 0.0  # SPEC's law as written
    assert s.controller.guidance.hull_fit_s == 0.0
    assert s.controller.guidance.hold_beyond_rad == math.inf
    # Told "none declared" (NO_LIMIT), finite but never binding: F̂'s authority with it.
    g = s.controller.guidance
    assert (g.surge_force_max, g.surge_force_min, s.autopilot.yaw_moment_max) == (
        NO_LIMIT, -NO_LIMIT, NO_LIMIT)
    assert s.controller.make().law.authority == NO_LIMIT / g.m_u


def test_the_rule_follows_what_the_user_tells_and_an_explicit_value_wins():
    base = {"duration_s": 10.0, "vessel": {"model": "otter_fossen"},
            "reference": {"type": "line", "start": [0, 0], "velocity": [1, 0]},
            "controller": {"law": "heol"}, "autopilot": {"k_psi": 4.0, "k_r": 4.0}}
    s = scenario_from_dict(base)
    assert s.autopilot.heading_error_max == pytest.approx(heading_bound(s.autopilot))
    assert heading_bound(s.autopilot) == pytest.approx(73.628 / (s.autopilot.I_r * 4.0))
    given = dict(base, autopilot={"k_psi": 4.0, "k_r": 4.0, "heading_error_max": 0.5},
                 controller={"law": "heol", "heading_reach_rad": 0.2})
    s = scenario_from_dict(given)
    assert s.autopilot.heading_error_max == 0.5
    assert s.controller.guidance.heading_reach_rad == 0.2


def test_told_a_smaller_inertia_the_reach_stays_one_angle_and_the_integral_follows():
    # Issue 19: the yaw bound doubles when I_r is told x0.5; a reach tied to it let F̂ chase
    # the slowed heading loop (8.6 cm). The reach stays HEADING_REACH_RAD; the integral's
    # bound is still a quarter of the yaw moment at the inertia told.
    base = {"duration_s": 10.0, "vessel": {"model": "otter_fossen"},
            "reference": {"type": "line", "start": [0, 0], "velocity": [1, 0]},
            "controller": {"law": "heol"}, "autopilot": {"type": "pid", "k_i": 2.0}}
    base["autopilot"].update(k_psi=5.0625, k_r=4.5)  # S3's: the yaw bound 0.34 rad
    right = scenario_from_dict(base)
    told = scenario_from_dict(dict(base, autopilot={**base["autopilot"],
                                                    "I_r": 0.5 * right.autopilot.I_r}))
    assert told.autopilot.heading_error_max == pytest.approx(
        2 * right.autopilot.heading_error_max)
    assert told.controller.guidance.heading_reach_rad == HEADING_REACH_RAD
    assert told.autopilot.integral_limit == pytest.approx(2 * right.autopilot.integral_limit)
    given = dict(base, autopilot={**base["autopilot"], "integral_limit": 0.3},
                 controller={"law": "heol", "heading_lead_s": 0.0})
    s = scenario_from_dict(given)
    assert s.autopilot.integral_limit == 0.3 and s.controller.guidance.heading_lead_s == 0.0


def test_the_hold_comes_with_the_yaw_first_allocation_not_with_a_plain_driver():
    # F̂ is held past pi/2 where the yaw-first allocation takes the surge the law asked; a
    # plain driver delivers it (Fossen's full Otter through its own allocation).
    base = {"duration_s": 10.0, "vessel": {"model": "otter_fossen"},
            "reference": {"type": "line", "start": [0, 0], "velocity": [1, 0]},
            "controller": {"law": "heol"}}
    assert scenario_from_dict(base).plant.vessel.through_allocator
    assert scenario_from_dict(base).controller.guidance.hold_beyond_rad == HOLD_BEYOND_RAD
    plain = dict(base, vessel={"model": "otter_fossen_6dof", "payload_kg": 25.0,
                               "driver": "plain"})
    s = scenario_from_dict(plain)
    assert not s.plant.vessel.through_allocator
    assert s.controller.guidance.hold_beyond_rad == math.inf
    given = dict(plain, controller={"law": "heol", "hold_beyond_rad": 1.0})
    assert scenario_from_dict(given).controller.guidance.hold_beyond_rad == 1.0


def test_a_boat_that_cannot_go_astern_is_told_so_not_unbounded_reverse():
    # A reverse limit of 0 (a boat without reverse thrust) was told -NO_LIMIT: the guidance
    # then commanded reverse the vessel never gives, and F̂ read the shortfall as water.
    from heol_usv_ros.control.defaults import NO_REVERSE_N

    data = {"duration_s": 10.0, "vessel": {"model": "otter_fossen"},
            "limits": {"surge_force_max": 200.0, "surge_force_min": 0.0},
            "reference": {"type": "line", "start": [0, 0], "velocity": [1, 0]},
            "controller": {"law": "heol"}}
    g = scenario_from_dict(data).controller.guidance
    assert g.surge_force_min == NO_REVERSE_N == -1e-3
    guidance = scenario_from_dict(data).controller.make()
    # 5 m ahead of the reference, moving on at 1 m/s: braking is all it asks, held at zero.
    cmd = guidance.step(0.0, 5.0, 0.0, 0.0, 1.0, 0.0, 0j, 1 + 0j, 0j)
    assert NO_REVERSE_N <= cmd.tau_u <= 0.0 and cmd.saturated
    # Undeclared, the Otter's propellers give their own reverse (2 x -66.7 N).
    undeclared = dict(data, limits={"surge_force_max": 200.0})
    assert scenario_from_dict(undeclared).controller.guidance.surge_force_min == -133.4
