"""Heading autopilots: the PD law, wrap-around, saturation, closed-loop convergence."""

import math

import pytest

from heol_usv_ros.control.autopilot import AutopilotParams, HeadingAutopilot
from heol_usv_ros.validation import ConfigError


def test_pd_law_and_damping_compensation():
    ap = HeadingAutopilot(AutopilotParams(k_psi=100, k_r=20, gamma=5.0, I_r=2.0))
    tau = ap.step(0.0, psi=0.3, r=0.1, psi_ref=0.5, psi_ref_rate=0.05, psi_ref_acc=0.01)
    Gamma = 0.01 + 5.0 * 0.1 - 100 * (0.3 - 0.5) - 20 * (0.1 - 0.05)
    assert tau == pytest.approx(2.0 * Gamma, rel=1e-14)


def test_turns_the_short_way_across_pi():
    ap = HeadingAutopilot(AutopilotParams())
    # ψ = 179°, ψ* = −179° (= 181°): turn left (positive moment) by 2°, not right by 358°.
    tau = ap.step(0.0, math.radians(179), 0.0, math.radians(-179))
    assert tau == pytest.approx(100 * math.radians(2), rel=1e-9)


def test_saturation():
    ap = HeadingAutopilot(AutopilotParams(yaw_moment_max=3.0))
    assert ap.step(0.0, 0.0, 0.0, 1.0) == 3.0 and ap.saturated
    assert ap.step(0.0, 0.0, 0.0, -1.0) == -3.0


@pytest.mark.parametrize("kind", ["pd", "pid", "smc"])
def test_each_law_converges_on_yaw_dynamics(kind):
    # ṙ = Γ_r − γ r + d with a constant disturbance d (PID removes its offset).
    gamma, d, h = 1.0, 0.0 if kind != "pid" else 0.5, 0.001
    ap = HeadingAutopilot(AutopilotParams(type=kind, gamma=gamma, k_i=50.0 if kind == "pid" else 0,
                                          integral_limit=10.0))
    psi, r = 0.0, 0.0
    for k in range(20000):
        G = ap.step(k * h, psi, r, 1.0)
        r += h * (G - gamma * r + d)
        psi += h * r
    assert abs(psi - 1.0) < 1e-3


def test_invalid_gains_are_refused():
    with pytest.raises(ConfigError, match="k_psi"):
        AutopilotParams(k_psi=0.0).validated()
    with pytest.raises(ConfigError, match="k_i"):
        AutopilotParams(type="pid", k_i=1e6).validated()
    with pytest.raises(ConfigError, match="type"):
        AutopilotParams(type="magic").validated()


def test_heading_error_bound_leaves_small_errors_alone_and_clips_large_ones():
    kw = dict(k_psi=5.0625, k_r=4.5, gamma=0.7, I_r=2.0)
    free = HeadingAutopilot(AutopilotParams(**kw))
    bounded = HeadingAutopilot(AutopilotParams(**kw, heading_error_max=0.44))
    # Inside the bound: the same moment to the last bit, not clipped.
    assert bounded.step(0.0, 0.1, 0.2, 0.4) == free.step(0.0, 0.1, 0.2, 0.4)
    assert not bounded.clipped
    # Beyond it, on either side and across ±π: the law acts on ±0.44 rad.
    for psi, psi_ref, sign in ((0.0, 2.0, 1.0), (0.0, -2.0, -1.0),
                               (math.radians(170), math.radians(-100), 1.0)):
        tau = bounded.step(0.0, psi, 0.2, psi_ref)
        assert bounded.clipped
        assert tau == pytest.approx(2.0 * (0.7 * 0.2 + 5.0625 * 0.44 * sign - 4.5 * 0.2),
                                    rel=1e-14)


def test_heading_error_bound_turns_at_the_rate_it_promises():
    # Far from ψ*, ṙ = −k_ψ·bound − k_r r (damping compensated): r → k_ψ·bound / k_r.
    # Integrated with the exact yaw model ṙ = Γ − γ r, not with the law's algebra.
    k_psi, k_r, gamma, bound, h = 5.0625, 4.5, 0.7, 0.44, 1e-3
    ap = HeadingAutopilot(AutopilotParams(k_psi=k_psi, k_r=k_r, gamma=gamma,
                                          heading_error_max=bound))
    psi, r, k = 0.0, 0.0, 0
    while psi < 2.0:  # ψ* = 3 rad: still 1 rad beyond the bound
        G = ap.step(k * h, psi, r, 3.0)
        decay = math.exp(-gamma * h)
        psi += r * (1 - decay) / gamma + (G / gamma) * (h - (1 - decay) / gamma)
        r = r * decay + G / gamma * (1 - decay)
        k += 1
    assert r == pytest.approx(k_psi * bound / k_r, rel=1e-6)
    assert ap.clipped
    # Then it settles on ψ* as the unbounded law does.
    for _ in range(20000):
        G = ap.step(k * h, psi, r, 3.0)
        r += h * (G - gamma * r)
        psi += h * r
        k += 1
    assert psi == pytest.approx(3.0, abs=1e-6) and not ap.clipped


def test_heading_error_bound_must_be_positive():
    with pytest.raises(ConfigError, match="heading_error_max"):
        AutopilotParams(heading_error_max=0.0).validated()
    with pytest.raises(ConfigError, match="heading_error_max"):
        AutopilotParams(heading_error_max=float("nan")).validated()


def test_integral_held_at_its_limit_is_reported_and_bounds_the_moment():
    # A constant heading error e integrates to e·t; with integral_limit L the integral stops
    # at L after L / e seconds, and from then on the moment is the PD part less k_i·L.
    p = AutopilotParams(type="pid", k_psi=4.0, k_r=1.0, k_i=2.0, I_r=1.0, integral_limit=0.05,
                        heading_error_max=1.0)
    ap = HeadingAutopilot(p)
    e, h = 0.1, 0.01  # ψ − ψ* [rad], period [s]
    held_from = None
    for k in range(101):
        tau = ap.step(k * h, e, 0.0, 0.0)
        if ap.integral_held and held_from is None:
            held_from = k * h
        if k * h < 0.5 - 1e-9:  # ∫ = e·t < L: not held, and the moment says so
            assert not ap.integral_held
            assert tau == pytest.approx(-4.0 * e - 2.0 * e * k * h, rel=1e-12)
    assert held_from == pytest.approx(0.5, abs=h + 1e-9)
    assert ap.integral_held and tau == pytest.approx(-4.0 * e - 2.0 * 0.05, rel=1e-12)
    # Back inside the bound (the error turns round): no longer held.
    ap.step(1.01, -e, 0.0, 0.0)
    assert not ap.integral_held
