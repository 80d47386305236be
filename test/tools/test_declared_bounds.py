"""The bounds that protect HEOL follow from the declared limits, the same rule for every
scenario (no number read off a run): the heading bound yaw_moment_max / (I_r k_ψ), the
estimator's heading reach equal to it, F̂ within surge_force_max / m_u."""

from __future__ import annotations

import math

import pytest

from heol_usv_ros.control.defaults import heading_bound
from heol_usv_ros.tools.scenario import load_scenario, scenario_from_dict


@pytest.mark.parametrize("name", ["s3_otter_figure8", "s4_otter_survey"])
def test_otter_scenarios_ship_the_rule(name):
    s = load_scenario(name)
    ap, g = s.autopilot, s.controller.guidance
    assert ap.heading_error_max == pytest.approx(ap.yaw_moment_max / (ap.I_r * ap.k_psi))
    assert 0.3 < ap.heading_error_max < 0.4  # the Otter: 73.6 N m over 42.65 kg m^2 x 5.06
    assert g.heading_reach_rad == ap.heading_error_max
    guidance = s.controller.make()
    assert guidance.law.authority == pytest.approx(g.surge_force_max / g.m_u)  # 2.8 m/s^2
    assert s.controller.params_of().fhat_max == math.inf  # nothing tuned on top


@pytest.mark.parametrize("name", ["s1_hovercraft_line", "s2_otter_circle"])
def test_without_declared_limits_there_is_no_bound(name):
    s = load_scenario(name)
    assert s.autopilot.heading_error_max == math.inf
    assert s.controller.guidance.heading_reach_rad == math.inf
    assert s.controller.make().law.authority == math.inf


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
