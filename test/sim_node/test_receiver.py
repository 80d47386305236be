"""The slow receiver of `disturbances.noise.fix_period_s`, carried as gnss_odometry does."""

from __future__ import annotations

import cmath
import math

import pytest

from sim_node.receiver import CarriedFix


def test_a_uniform_turn_is_carried_within_the_chords_second_order_error():
    # Uniform circular motion (speed V, yaw rate r, no noise): the velocity turned by the
    # integrated yaw rate is the true one to rounding; the position along the chord at the
    # fix's velocity is short of the true chord by V dt θ²/24 (θ = r dt).
    V, r, T_fix, h = 1.5, 0.3, 0.1, 0.02
    R = V / r
    carried = CarriedFix(T_fix)
    for k in range(30):
        t = k * h
        theta = r * t
        true_p = R * cmath.exp(1j * (theta - math.pi / 2))
        true_v = V * cmath.exp(1j * theta)
        p, v = carried.sample(t, true_p, true_v, r)
        assert v == pytest.approx(true_v, abs=1e-12)
        dt = t - round(math.floor(t / T_fix + 1e-9) * T_fix, 12)
        assert abs(p - true_p) <= V * dt * (r * dt) ** 2 / 24 * 1.01 + 1e-12


def test_a_new_fix_replaces_what_was_carried_and_noise_is_held_between_fixes():
    carried = CarriedFix(0.1)
    p0, v0 = carried.sample(0.0, 1 + 2j, 0.5j, 0.0)
    assert (p0, v0) == (1 + 2j, 0.5j)
    # Between fixes the receiver's own (noisy) values are ignored: what a sample says is
    # carried from the last fix.
    p1, v1 = carried.sample(0.05, 99 + 99j, 9j, 0.0)
    assert v1 == 0.5j and p1 == pytest.approx(1 + 2j + 0.5j * 0.05)
    p2, v2 = carried.sample(0.1, 3 + 4j, 1.0, 0.0)  # the next fix
    assert (p2, v2) == (3 + 4j, 1.0)


def test_the_simulators_odometry_carries_a_slow_receivers_fix():
    from heol_usv_ros.model.vessel import VesselParams
    from sim_node.dynamics import VesselSimulator
    from sim_node.environment import Environment, Noise

    params = VesselParams(a=1.0, b=1.0, c=1.0, beta_u=1.0, beta_v=1.0, gamma=1.0)
    env = Environment(noise=Noise(position_std=0.02, velocity_std=0.03, fix_period_s=0.1,
                                  seed=4))
    sim = VesselSimulator(params, (0.0, 0.0, 0.0, 1.0, 0.0, 0.0), env)
    samples = [sim.measure()]
    for k in range(1, 10):
        sim.advance(k * 0.02, (1.0, 0.0), 0.01, False)
        samples.append(sim.measure())
    # Sample 0 and 5 are fixes; 1-4 carry fix 0: the same velocity (no turn: r = 0 exactly
    # has yaw-rate noise 0 here), the position moving on at it.
    u0, u_carried = samples[0][3], [s[3] for s in samples[1:5]]
    assert all(u == pytest.approx(u0, abs=1e-12) for u in u_carried)
    assert samples[5][3] != pytest.approx(u0, abs=1e-6)
