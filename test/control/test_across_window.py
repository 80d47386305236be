"""F̂ along and across the heading from windows of their own (`fhat_std_across`): exact for a
constant F whatever the heading does, each component's noise what its window gives, one
window (SPEC's law) bit for bit when it is not set, and the hull lead's two lags."""

import cmath
import math

import numpy as np
import pytest

from heol_usv_ros.control.hull_fixed import hull_lead
from heol_usv_ros.control.laws import IpdParams, make_law
from heol_usv_ros.control.velocity_estimator import VelocityEstimator, velocity_noise_of_window
from heol_usv_ros.validation import ConfigError

H = 0.01
SPLIT = IpdParams(estimator="velocity", window_s=0.0, fhat_std=0.07, fhat_std_across=0.037)


def _law(params, velocity_std=0.03):
    law = make_law("heol", params, H, 0.0)
    law.set_sensors(0.0, velocity_std)
    return law


def test_the_two_windows_follow_their_own_noise_targets():
    law = _law(SPLIT)
    assert law.window_s == pytest.approx(0.30)  # T³ = 12 T_s σ_v² / fhat_std², even periods
    assert law.window_across_s == pytest.approx(0.44)
    assert velocity_noise_of_window(law.window_across_s, H, 0.03) <= 0.037
    same = _law(IpdParams(estimator="velocity", window_s=0.0, fhat_std=0.07))
    assert same.window_across_s == same.window_s and same._across is None


def _drive(law, F, heading_of, n):
    """A double integrator pushed by w (a varied input) and a constant F; the law fed its
    exact velocity while the heading turns; returns (times, F̂ per step, live per step)."""
    v, out = 0.2 + 0.1j, []
    for k in range(n):
        t = k * H
        law.command(t, 0j, v, 0j, 0j, 0j, heading_of(t))
        out.append((law.F_hat, law.live))
        w = complex(0.3 * math.sin(0.7 * t), 0.2 * math.cos(1.3 * t))
        law.applied(t, w)
        v += (w + F) * H
    return out


def test_a_constant_F_is_exact_along_and_across_a_turning_heading():
    F = 0.35 - 0.2j
    out = _drive(_law(SPLIT), F, lambda t: cmath.exp(1j * (0.4 + 0.25 * t)), 400)
    # Live only once the longer window is full: never an estimate from half a window.
    first = next(k for k, (_, live) in enumerate(out) if live)
    assert first * H == pytest.approx(0.44, abs=1.5 * H)
    assert all(F_hat == 0j for F_hat, _ in out[:first])
    assert max(abs(F_hat - F) for F_hat, _ in out[first:]) < 1e-9


def test_without_fhat_std_across_the_law_is_the_one_window_law_bit_for_bit():
    params = IpdParams(estimator="velocity", window_s=0.0, fhat_std=0.07)
    law = _law(params)
    est = VelocityEstimator(law.window_s, H)  # the single window, by hand
    rng = np.random.default_rng(3)
    v, e, e_dot = 0j, 0.1j, 0.05 + 0j
    for k in range(500):
        t = k * H
        w, _ = law.command(t, 0j, v, e, e_dot, 0j, cmath.exp(1j * rng.uniform(-3, 3)))
        est.update(t, v)
        assert law.F_hat == est.F_hat  # the heading does not enter
        assert w == params.Kp * e + params.Kd * e_dot - est.F_hat
        law.applied(t, w)
        est.apply(t, w)
        v += (w + 0.1 + rng.normal(0, 0.03)) * H


def test_each_component_has_the_noise_of_its_own_window():
    rng = np.random.default_rng(0)
    law, sigma = _law(SPLIT), 0.03
    heading = cmath.exp(0.6j)
    along, across = [], []
    for k in range(40000):
        t = k * H
        law.command(t, 0j, complex(*rng.normal(0.0, sigma, 2)), 0j, 0j, 0j, heading)
        law.applied(t, 0j)
        if law.live and k % 53 == 0:  # samples far enough apart to be nearly independent
            body = law.F_hat * heading.conjugate()
            along.append(body.real)
            across.append(body.imag)
    assert np.std(along) == pytest.approx(velocity_noise_of_window(0.30, H, sigma), rel=0.1)
    assert np.std(across) == pytest.approx(velocity_noise_of_window(0.44, H, sigma), rel=0.1)


@pytest.mark.parametrize("bad, reason", [
    (dict(fhat_std_across=-0.01), r"fhat_std_across: -0.01 is outside its declared range"),
    (dict(fhat_std_across=float("nan")), "fhat_std_across"),
    (dict(fhat_std_across=0.04, window_s=0.3), "fhat_std_across: needs the automatic window"),
    (dict(fhat_std_across=0.04, estimator="position", window_s=0.1), "fhat_std_across"),
])
def test_a_bad_across_target_is_refused_by_name(bad, reason):
    params = {"estimator": "velocity", "window_s": 0.0, **bad}
    with pytest.raises(ConfigError, match=reason):
        IpdParams(**params).validated(H)


def test_the_hull_lead_carries_each_component_over_its_own_lag():
    F_b, heading, rate = -0.8 + 0.3j, cmath.exp(0.9j), 0.12
    one = hull_lead(F_b, heading, rate, 0.2)
    assert hull_lead(F_b, heading, rate, 0.2, 0.2) == one == 1j * rate * 0.2 * heading * F_b
    two = hull_lead(F_b, heading, rate, 0.15, 0.22) * heading.conjugate()  # hull frame
    # d/dt (e^{iψ} F_b) = i ψ̇ e^{iψ} F_b: along the heading −ψ̇ Im F_b, across ψ̇ Re F_b
    assert two.real == pytest.approx(-rate * F_b.imag * 0.15, abs=1e-15)
    assert two.imag == pytest.approx(rate * F_b.real * 0.22, abs=1e-15)


def test_a_gap_between_the_two_windows_restarts_only_the_short_one():
    law, F = _law(SPLIT), 0.3 + 0.2j
    times = [k * H for k in range(100)] + [1.35 + k * H for k in range(100)]  # a 0.36 s gap
    restarts = []
    for t in times:
        heading = cmath.exp(1j * (0.2 + 0.3 * t))
        v = (0.1 + F) * t  # the exact velocity: w = 0.1 acts from t = 0 on
        _, event = law.command(t, 0j, v, 0j, 0j, 0j, heading)
        restarts.append(event)
        law.applied(t, 0.1 + 0j)
    assert sum(e is not None for e in restarts) == 1  # the along window, once
    assert law.restarts == 1 and law._across.restarts == 0  # the across one bridged it
    assert law.live and abs(law.F_hat - F) < 1e-9
