"""Vessel parameters and the RK4 simulator against closed-form solutions."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from heol_usv_ros.model.vessel import VesselParams, from_physical, hovercraft, vessel_from_dict
from heol_usv_ros.validation import ConfigError
from sim_node.dynamics import ActuatorLimits, VesselSimulator
from sim_node.environment import Environment, Noise, Wind


def test_physical_parameters_follow_spec_definitions():
    m, Iz = 80.0, 68.0
    p = from_physical(m, Iz, X_udot=-8.0, Y_vdot=-120.0, N_rdot=-115.6, d_u=70.0, d_v=200.0,
                      d_r=180.0)
    m_u, m_v, I_r = 88.0, 200.0, 183.6
    assert (p.m_u, p.m_v, p.I_r) == (m_u, m_v, I_r)
    assert p.a == pytest.approx(m_v / m_u)
    assert p.a * p.b == pytest.approx(-1.0)
    # Slender hull (m_v > m_u): the Munk moment coefficient is negative (SPEC §2).
    assert p.c == pytest.approx((m_u - m_v) / I_r) and p.c < 0
    assert (p.beta_u, p.beta_v, p.gamma) == pytest.approx((70 / m_u, 200 / m_v, 180 / I_r))


def test_hovercraft_limit_case():
    p = from_physical(10.0, 2.0, -1.0, -1.0, 0.0, 5.5, 5.5, 1.0)
    assert (p.a, p.b, p.c) == (1.0, -1.0, 0.0) and p.is_hovercraft
    assert hovercraft(10, 5).is_hovercraft


@pytest.mark.parametrize("data,key", [
    ({"model": "reduced", "a": 0.0, "beta_u": 1, "beta_v": 1, "gamma": 1}, "vessel.a"),
    ({"model": "reduced", "a": 1, "beta_u": -1, "beta_v": 1, "gamma": 1}, "vessel.beta_u"),
    ({"model": "reduced", "a": 1, "beta_v": 1, "gamma": 1}, "vessel.beta_u"),
    ({"model": "reduced", "a": 1, "beta_u": 1, "beta_v": 1, "gamma": "x"}, "vessel.gamma"),
    ({"model": "reduced", "a": 1, "beta_u": 1, "beta_v": 1, "gamma": 1, "mass": 3}, "vessel.mass"),
    ({"model": "physical", "m": -5, "I_z": 1, "d_u": 1, "d_v": 1, "d_r": 1}, "vessel.m"),
    ({"model": "physical", "m": 5, "I_z": 1, "X_udot": 10, "d_u": 1, "d_v": 1, "d_r": 1},
     "vessel.model"),
    ({"model": "boat"}, "vessel.model"),
])
def test_invalid_vessels_name_the_key(data, key):
    with pytest.raises(ConfigError, match=f"^{key}"):
        vessel_from_dict(data)


def test_pure_surge_matches_closed_form():
    # ψ = 0, no sway, no yaw: u̇ = F − β u  =>  u = F/β (1 − e^{−βt}), x = F/β (t − (1 − e^{−βt})/β)
    beta, F = 2.0, 3.0
    sim = VesselSimulator(hovercraft(beta, 1.0), (0, 0, 0, 0, 0, 0))
    h = 0.01
    for _ in range(300):
        sim.step(F, 0.0, h)
    t = sim.t
    x, y, psi, u, v, r = sim.state
    assert u == pytest.approx(F / beta * (1 - math.exp(-beta * t)), rel=1e-9)
    assert x == pytest.approx(F / beta * (t - (1 - math.exp(-beta * t)) / beta), rel=1e-9)
    assert y == v == psi == r == 0.0


def test_rk4_is_fourth_order_against_a_tight_reference():
    p = VesselParams(a=0.58, b=-1.72, c=1.8, beta_u=1.0, beta_v=1.5, gamma=1.0)
    env = Environment(wind=Wind(mean=0.5 - 0.3j))
    s0 = (1.0, -2.0, 0.3, 1.0, 0.2, 0.5)
    tau_u, tau_r = 2.0, 0.4

    def run(h, t_end=2.0):
        sim = VesselSimulator(p, s0, env)
        for _ in range(int(round(t_end / h))):
            sim.step(tau_u, tau_r, h)
        return np.array(sim.state)

    sim = VesselSimulator(p, s0, env)
    ref = solve_ivp(lambda t, s: sim.derivatives(t, tuple(s), tau_u, tau_r), (0, 2.0), s0,
                    rtol=1e-12, atol=1e-12, method="DOP853").y[:, -1]
    e1 = np.abs(run(0.02) - ref).max()
    e2 = np.abs(run(0.01) - ref).max()
    assert e2 < 1e-8
    assert 12 < e1 / e2 < 20  # 2⁴ = 16


def test_vessel_drifts_with_the_current():
    # No commands, no wind: damping acts on the relative velocity, so the ground velocity
    # converges to the current.
    env = Environment(current=0.3 * complex(math.cos(math.pi / 6), math.sin(math.pi / 6)))
    sim = VesselSimulator(hovercraft(2.0, 1.0), (0, 0, 0.7, 0, 0, 0), env)
    for _ in range(2000):
        sim.step(0.0, 0.0, 0.01)
    x, y, psi, u, v, r = sim.state
    ground = complex(u, v) * complex(math.cos(psi), math.sin(psi))
    assert abs(ground - env.current) < 1e-6


def test_limits_clip_the_applied_commands():
    lim = ActuatorLimits(surge_force_max=10, surge_force_min=-5, yaw_moment_max=2)
    assert lim.clip(50, -9) == (10, -2)
    assert lim.clip(-50, 1) == (-5, 1)


def test_gusting_wind_is_seeded_with_the_requested_spread():
    w1 = Wind(mean=20 + 0j, gust_std=4.0, seed=3)
    w2 = Wind(mean=20 + 0j, gust_std=4.0, seed=3)
    t = np.arange(0, 2000, 0.1)
    f1 = np.array([w1.force(x) for x in t])
    assert np.array_equal(f1, [w2.force(x) for x in t])
    assert abs(f1.mean() - 20) < 1.0
    total_std = math.sqrt(f1.real.var() + f1.imag.var())
    assert 0.5 * 4.0 * math.sqrt(2) < total_std < 1.5 * 4.0 * math.sqrt(2)


def test_noise_is_seeded_and_has_the_given_std():
    env = Environment(noise=Noise(position_std=0.1, heading_std=0.01, seed=7))
    a = VesselSimulator(hovercraft(1, 1), (0,) * 6, env)
    b = VesselSimulator(hovercraft(1, 1), (0,) * 6, env)
    ma = np.array([a.measure() for _ in range(4000)])
    mb = np.array([b.measure() for _ in range(4000)])
    assert np.array_equal(ma, mb)
    assert ma[:, 0].std() == pytest.approx(0.1, rel=0.1)
    assert ma[:, 2].std() == pytest.approx(0.01, rel=0.1)
    assert np.all(ma[:, 3:] == 0)


def test_otter_propellers_lag_and_top_speed_closed_form():
    from heol_usv_ros.model.thrusters import propeller_speed
    from heol_usv_ros.model.vessel import otter_fossen

    v = otter_fossen()
    th = v.thrusters
    sim = VesselSimulator(v, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    sim.step_thrusters(th.thrust_max_n, th.thrust_max_n, 0.05)
    n_max = propeller_speed(th.thrust_max_n, th)
    # First-order lag of the propeller speed, exact: n(t) = n_cmd (1 − e^(−t/T)).
    assert sim.propeller_speeds[0] == pytest.approx(n_max * (1 - math.exp(-0.05 / 0.1)),
                                                    rel=1e-12)
    for _ in range(6000):
        sim.step_thrusters(th.thrust_max_n, th.thrust_max_n, 0.01)
    # Full thrust on both propellers: 6 knots, the top speed the damping was set from.
    assert sim.state[3] == pytest.approx(6 * 0.5144, rel=1e-6)
    assert sim.state[4] == 0.0 and sim.state[5] == 0.0


def test_otter_steady_yaw_rate_with_nonlinear_damping():
    from heol_usv_ros.model.vessel import otter_fossen

    v = otter_fossen()
    tau_r = 30.0
    sim = VesselSimulator(v, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    for _ in range(3000):
        sim.step_thrusters(-tau_r / (2 * 0.395), tau_r / (2 * 0.395), 0.01)  # pure yaw
    # u = v = 0, so ṙ = τ_r/I_r − γ r − γ_rr r²: r = root of the quadratic.
    g, grr, q = v.gamma, v.gamma_rr, tau_r / v.I_r
    r_ss = (-g + np.sqrt(g * g + 4 * grr * q)) / (2 * grr)
    assert sim.state[5] == pytest.approx(r_ss, rel=1e-9)
    assert abs(sim.state[3]) < 1e-12


def test_applied_wrench_is_what_the_step_used():
    from heol_usv_ros.model.thrusters import allocate, wrench
    from heol_usv_ros.model.vessel import otter_fossen

    v = hovercraft(10.0, 5.0)
    sim = VesselSimulator(v, (0.0,) * 6, limits=ActuatorLimits(50.0, -20.0, 3.0))
    sim.step(80.0, -7.0, 0.01)
    assert sim.applied_wrench == (50.0, -3.0)  # clipped to the limits
    otter = otter_fossen()
    sim = VesselSimulator(otter, (0.0,) * 6)
    sim.step(300.0, 60.0, 0.01)  # infeasible: yaw kept, surge reduced
    left, right = allocate(300.0, 60.0, otter.thrusters)
    assert sim.applied_wrench == pytest.approx(wrench(left, right, otter.thrusters))
    assert sim.applied_wrench[1] == pytest.approx(60.0)
