"""F̂'s hull-fixed part (control/hull_fixed.py): the fit against a known split, the lag it
carries forward measured on both estimators, and the guidance's use of it."""

import cmath
import math

import pytest

from heol_usv_ros.control.estimator import AlgebraicEstimator
from heol_usv_ros.control.hull_fixed import HullFixedPart, course_rate, hull_lead
from heol_usv_ros.control.velocity_estimator import VelocityEstimator


def test_course_rate_of_a_circle_is_speed_over_radius_and_its_sign_the_sense():
    R, V = 12.0, 1.5
    for sense in (1.0, -1.0):
        theta = 0.7
        velocity = sense * V * 1j * cmath.exp(1j * theta)
        acceleration = -(V**2 / R) * cmath.exp(1j * theta)  # centripetal, either sense
        assert course_rate(velocity, acceleration) == pytest.approx(sense * V / R, rel=1e-12)
    assert course_rate(1.0 + 0j, 0.3 + 0j) == 0.0  # along the course: no turn
    assert course_rate(0.05j, 1.0 + 0j) == 0.0  # holding a point: no course


def test_the_fit_recovers_a_world_part_and_a_hull_part_exactly():
    F_w, F_b = 0.18 - 0.07j, -0.9 + 0.05j
    fit = HullFixedPart(60.0)
    dt = 0.01
    for k in range(20000):  # 200 s turning at 0.15 rad/s: headings all round
        heading = cmath.exp(1j * (0.3 + 0.15 * k * dt))
        got = fit.update(dt, heading, F_w + heading * F_b)
    assert got == pytest.approx(F_b, abs=1e-9)
    report = fit.diagnostics()
    assert report["hull_fit"] == "fitted"
    assert float(report["hull_fixed_part_m_s2"]) == pytest.approx(abs(F_b), abs=5e-4)
    assert float(report["hull_fit_heading_spread"]) > HullFixedPart.SPREAD_MIN


def test_a_straight_run_cannot_tell_the_hull_from_the_world():
    fit = HullFixedPart(60.0)
    heading = cmath.exp(0.4j)
    for _ in range(10000):
        fit.update(0.01, heading, 0.3 + heading * (-0.5))
    assert fit.F_b == 0j  # no spread of headings: nothing fitted
    report = fit.diagnostics()  # and /diagnostics says so, not a hull part of 0
    assert report["hull_fit"].startswith("waiting for headings spread")
    assert float(report["hull_fit_heading_spread"]) < 1e-9


@pytest.mark.parametrize("kind", ["velocity", "position"])
def test_both_estimators_lag_a_ramp_by_half_their_window(kind):
    # What the lead carries forward: for F linear in time, F̂ is F at the window's middle.
    T, h, F0, F1 = 0.36, 0.01, 0.2 - 0.1j, 0.5 + 0.3j
    if kind == "velocity":
        est = VelocityEstimator(T, h)
    else:
        est = AlgebraicEstimator(T, h)
    n = 200
    for k in range(n + 1):
        t = k * h
        # ζ̈ = F0 + F1 t, w = 0: ζ̇ and ζ in closed form.
        zeta_dot = F0 * t + 0.5 * F1 * t * t
        zeta = 0.5 * F0 * t * t + F1 * t**3 / 6.0
        if kind == "velocity":
            est.update(t, zeta_dot)
            est.apply(t, 0j)
        else:
            est.update(t, zeta)
            est.push_input(0j)
    t = n * h
    assert est.F_hat == pytest.approx(F0 + F1 * (t - T / 2), abs=1e-9)


def test_the_lead_is_the_hull_part_turned_on_by_the_lag():
    # d/dt (e^{iψ} F_b) = i ψ̇ e^{iψ} F_b: the lead is that rate times the lag, to first order
    # the hull part's move over the lag.
    F_b, rate, lag, psi = -0.9 + 0.1j, 0.15, 0.18, 1.1
    lead = hull_lead(F_b, cmath.exp(1j * psi), rate, lag)
    moved = cmath.exp(1j * (psi + rate * lag)) * F_b - cmath.exp(1j * psi) * F_b
    assert lead == pytest.approx(moved, rel=(rate * lag))
    assert abs(lead) == pytest.approx(abs(F_b) * rate * lag, rel=1e-12)


def _circle(hull_fit_s: float) -> tuple[float, dict[str, str]]:
    """Largest tracking error [m] over the last 100 s of 300 on a circle (R 10 m, 1.5 m/s),
    for a hovercraft whose heading is ψ* at once, pushed by a force fixed in its hull; and
    the guidance's diagnostics at the end."""
    from heol_usv_ros.control.guidance import FlatnessGuidance, GuidanceParams
    from heol_usv_ros.control.laws import IpdParams, make_law

    R, V, h, beta, F_b = 10.0, 1.5, 0.01, 1.0, -0.8 + 0.2j
    rate = V / R
    g = FlatnessGuidance(GuidanceParams(beta=beta, period_s=h, hull_fit_s=hull_fit_s),
                         make_law("heol", IpdParams(estimator="velocity", window_s=0.36), h))
    zeta, zeta_dot, psi, worst = complex(R, 0.0), complex(0.0, V), math.pi / 2, 0.0
    for k in range(30000):
        t = k * h
        ref = R * cmath.exp(1j * rate * t)
        ref_v, ref_a = 1j * rate * ref, -(rate**2) * ref
        body = zeta_dot * cmath.exp(-1j * psi)
        cmd = g.step(t, zeta.real, zeta.imag, psi, body.real, body.imag, ref, ref_v, ref_a)
        if t > 200.0:
            worst = max(worst, abs(ref - zeta))
        psi = cmd.psi_ref
        acc = cmd.F_u * cmath.exp(1j * psi) - beta * zeta_dot + cmath.exp(1j * psi) * F_b
        zeta += h * zeta_dot + 0.5 * h * h * acc  # exact over the step
        zeta_dot += h * acc
    return worst, g.diagnostics()


def test_on_a_turn_the_lead_takes_out_the_error_the_lag_of_a_hull_fixed_force_makes():
    # |F_b| ψ̇ T / (2 K_p) = 0.82 × 0.15 × 0.18 = 2.2 cm without the fit (the law's own error
    # on a circle); with it, what is left is the fit's own error (0.07 mm).
    (plain, without), (led, report) = _circle(0.0), _circle(60.0)
    assert plain == pytest.approx(abs(-0.8 + 0.2j) * 0.15 * 0.18, rel=0.03)
    assert led < 0.05 * plain, (plain, led)
    # /diagnostics shows what the fit carries (the force in the hull), and nothing of a
    # fit that does not run.
    assert report["hull_fit"] == "fitted"
    assert float(report["hull_fixed_part_m_s2"]) == pytest.approx(abs(-0.8 + 0.2j), rel=0.02)
    assert not any(k.startswith("hull") for k in without)


@pytest.mark.parametrize("bad", [-1.0, float("inf"), float("nan")])
def test_a_fit_time_that_is_not_a_finite_duration_is_refused_by_name(bad):
    from heol_usv_ros.control.guidance import GuidanceParams
    from heol_usv_ros.validation import ConfigError

    with pytest.raises(ConfigError, match="hull_fit_s"):
        GuidanceParams(hull_fit_s=bad).validated()


def test_setting_the_fit_time_at_run_time_starts_or_stops_the_fit():
    from dataclasses import replace

    from heol_usv_ros.control.guidance import FlatnessGuidance, GuidanceParams
    from heol_usv_ros.control.laws import IpdParams, make_law

    params = GuidanceParams(period_s=0.01)
    g = FlatnessGuidance(params, make_law("heol", IpdParams(), 0.01))
    assert g._hull is None
    g.set_params(replace(params, hull_fit_s=30.0))
    assert g._hull is not None and g._hull.fit_s == 30.0
    g.set_params(params)
    assert g._hull is None
