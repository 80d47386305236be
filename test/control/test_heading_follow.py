"""ψ* follows arg q through a first-order filter of τ = (T/2)(σ_q/|q|)² (flatness.heading_follow),
σ_q the noise of q the law knows from the declared velocity noise (Ipd.q_noise)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heol_usv_ros.control.flatness import HeadingSetpoint, heading_follow, wrap_angle
from heol_usv_ros.control.laws import Ipd, IpdParams, Pd, PdParams, Pid, PidParams
from heol_usv_ros.control.velocity_estimator import velocity_noise_of_window

DT = 0.01


def test_no_declared_noise_is_arg_q_itself():
    assert heading_follow(0.3, 0.0, 0.36, DT) == 1.0
    hs = HeadingSetpoint(1e-3)
    assert hs.update(1j, 0.0, heading_follow(1.0, 0.0, 0.36, DT)) == pytest.approx(math.pi / 2)


def test_the_time_constant_is_half_a_window_where_q_is_as_large_as_its_noise():
    T = 0.36
    assert heading_follow(0.05, 0.05, T, DT) == pytest.approx(DT / (DT + T / 2), rel=1e-15)
    # τ scales as 1/|q|²: ten times the noise, a hundredth of the time constant.
    tau = DT / heading_follow(0.5, 0.05, T, DT) - DT
    assert tau == pytest.approx(T / 200, rel=1e-12)


def test_a_constant_q_is_reached_as_a_first_order_lag():
    # From ψ* = 0 toward arg q = 1 rad with the same share each step: 1 − (1 − f)^n.
    f, hs = heading_follow(0.1, 0.08, 0.36, DT), HeadingSetpoint(1e-3)
    q = 0.1 * complex(math.cos(1.0), math.sin(1.0))
    hs.update(1 + 0j, 0.0)
    out = [hs.update(q, 0.0, f) for _ in range(200)]
    np.testing.assert_allclose(out, 1.0 - (1.0 - f) ** np.arange(1, 201), rtol=1e-12)


def test_the_filter_turns_the_short_way_and_keeps_psi_ref_unwrapped():
    hs = HeadingSetpoint(1e-3)
    hs.psi_ref = 4 * math.pi + 3.0  # two turns round, near +π
    psi = hs.update(complex(math.cos(-3.0), math.sin(-3.0)), 0.0, 0.5)
    # From 3.0 toward −3.0 the short way is through π: half of 2π − 6.
    assert psi == pytest.approx(4 * math.pi + 3.0 + 0.5 * (2 * math.pi - 6.0), abs=1e-12)


def test_small_noisy_q_no_longer_swings_psi_ref_and_a_cruise_q_is_barely_lagged():
    # q = 0.05 m/s² toward 0 plus noise of σ_q = 0.08 per axis, correlated over T (a moving
    # average of white samples, as the window's F̂): arg q itself swings by about a radian.
    rng = np.random.default_rng(3)
    T, sigma, n = 0.36, 0.08, 20000
    m = int(T / DT)
    white = rng.normal(size=(n + m, 2)) @ np.array([1.0, 1j])
    noise = sigma * np.sqrt(m) * np.convolve(white, np.ones(m) / m, mode="valid")[:n]
    for mean, bound in ((0.05, 0.5), (0.9, 1.2)):
        q = mean + noise
        raw = np.unwrap(np.angle(q))
        hs = HeadingSetpoint(1e-3)
        filt = np.array([hs.update(x, 0.0, heading_follow(abs(x), sigma, T, DT)) for x in q])
        if mean < sigma:
            # At rest: the filtered ψ* turns (all told, what the yaw moment must follow)
            # less than half as much as arg q.
            turned = np.sum(np.abs(np.diff(filt))), np.sum(np.abs(np.diff(raw)))
            assert turned[0] < bound * turned[1], turned
        else:
            # At cruise (|q| = 11 σ_q) ψ* is arg q within a few hundredths of its noise.
            diff = np.array([wrap_angle(a - b) for a, b in zip(filt, raw)])
            assert np.std(diff) < 0.05 * np.std(raw), (np.std(diff), np.std(raw))
            assert np.std(filt) < bound * np.std(raw)


def _ipd(**kw) -> Ipd:
    params = IpdParams(**{"Kp": 1.0, "Kd": 2.0, "estimator": "velocity", "window_s": 0.0,
                          "fhat_std": 0.05, **kw})
    return Ipd(params, DT, lag_s=0.1, velocity_std=0.03)


def test_q_noise_is_the_window_noise_and_the_d_terms_share():
    law = _ipd()
    sigma_F = velocity_noise_of_window(law.window_s, DT, 0.03)
    assert law.q_noise == pytest.approx(math.hypot(sigma_F, 2.0 * 0.03), rel=1e-15)
    # With two windows, F̂'s noise across the heading is the across window's.
    two = _ipd(fhat_std=0.07, fhat_std_across=0.035)
    sigma_across = velocity_noise_of_window(two.window_across_s, DT, 0.03)
    assert two.window_across_s > two.window_s
    assert two.q_noise == pytest.approx(math.hypot(sigma_across, 2.0 * 0.03), rel=1e-15)
    # New gains: the D term's share follows K_d.
    law.set_params(IpdParams(Kp=1.0, Kd=3.0, estimator="velocity", window_s=0.0,
                             fhat_std=0.05))
    assert law.q_noise == pytest.approx(math.hypot(sigma_F, 3.0 * 0.03), rel=1e-15)


def test_q_noise_is_zero_where_it_is_not_modelled():
    # No declared velocity noise; SPEC's position kernel; the baselines.
    assert Ipd(IpdParams(Kp=1.0, Kd=2.0, estimator="velocity", window_s=0.3), DT).q_noise == 0
    assert Ipd(IpdParams(Kp=1.0, Kd=2.0), DT, velocity_std=0.03).q_noise == 0.0
    assert Pd(PdParams(), DT).q_noise == 0.0
    assert Pid(PidParams(), DT).q_noise == 0.0
