"""Flatness of the hovercraft: round trips, the exact identity, unwrapping and the hold."""

import cmath
import math

import numpy as np
import pytest

from heol_usv_ros.control.flatness import (
    HeadingSetpoint,
    flat_input_of,
    heading_of,
    q_vector,
    surge_of,
    wrap_angle,
)
from heol_usv_ros.model.vessel import hovercraft
from sim_node.dynamics import VesselSimulator


def test_round_trip_w_to_psi_Fu_to_w():
    rng = np.random.default_rng(0)
    beta = 10.0
    for _ in range(1000):
        w = complex(*rng.normal(scale=20, size=2))
        v = complex(*rng.normal(scale=3, size=2))
        q = q_vector(w, v, beta)
        psi = heading_of(q)
        F_u = surge_of(q, psi)
        assert F_u == pytest.approx(abs(q), rel=1e-14)
        back = flat_input_of(F_u, psi, v, beta)
        assert abs(back - w) <= 1e-12 * (abs(w) + beta * abs(v))


def test_round_trip_psi_Fu_to_w_to_psi_Fu():
    rng = np.random.default_rng(1)
    for _ in range(1000):
        F_u = rng.uniform(0.01, 100)
        psi = rng.uniform(-math.pi, math.pi)
        v = complex(*rng.normal(size=2))
        w = flat_input_of(F_u, psi, v, 10.0)
        q = q_vector(w, v, 10.0)
        assert wrap_angle(heading_of(q) - psi) == pytest.approx(0.0, abs=1e-12)
        assert surge_of(q, heading_of(q)) == pytest.approx(F_u, rel=1e-12)


def test_hovercraft_world_acceleration_is_the_flat_input():
    # Along the simulator's own model: ẍ + i ÿ = F_u e^{iψ} − β(ẋ + i ẏ), any state.
    beta = 7.0
    sim = VesselSimulator(hovercraft(beta, 3.0), (0, 0, 0, 0, 0, 0))
    rng = np.random.default_rng(2)
    for _ in range(200):
        s = tuple(rng.normal(size=6) * [10, 10, 3, 2, 2, 1])
        F_u, G = rng.normal(size=2) * 5
        x_dot, y_dot, psi_dot, u_dot, v_dot, _ = sim.derivatives(0.0, s, F_u, G)
        psi, u, v, r = s[2], s[3], s[4], s[5]
        # d/dt [R(ψ)(u, v)] = R(ψ)(u̇ − r v, v̇ + r u)
        acc = complex(u_dot - r * v, v_dot + r * u) * complex(math.cos(psi), math.sin(psi))
        expected = flat_input_of(F_u, psi, complex(x_dot, y_dot), beta)
        assert abs(acc - expected) < 1e-12 * (1 + abs(expected))


def test_wrap_angle_range():
    for a in np.linspace(-20, 20, 2001):
        w = wrap_angle(a)
        assert -math.pi < w <= math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12)
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(math.pi) == math.pi


def test_heading_setpoint_unwraps_and_holds():
    hs = HeadingSetpoint(q_min=1e-3)
    # q turning counter-clockwise through several full turns: ψ* increases continuously.
    angles = np.linspace(0, 6 * math.pi, 600)
    out = [hs.update(complex(math.cos(a), math.sin(a)), 0.0) for a in angles]
    np.testing.assert_allclose(out, angles, atol=1e-12)
    held = hs.update(1e-5 + 0j, 0.0)  # |q| below threshold: hold
    assert held == out[-1]
    fresh = HeadingSetpoint(1e-3)
    assert fresh.update(0j, 0.42) == 0.42  # nothing yet: hold the measured heading


def test_heading_rate_of_a_rotating_q_is_its_angular_rate():
    from heol_usv_ros.control.flatness import heading_rate_of

    for omega in (0.3, -1.7):
        for t in (0.0, 1.3, 5.0):
            q = 2.5 * cmath.exp(1j * omega * t)
            assert heading_rate_of(q, 1j * omega * q) == pytest.approx(omega, rel=1e-12)
    assert heading_rate_of(0j, 1 + 1j) == 0.0


def test_heading_rate_of_a_linear_q_is_the_derivative_of_atan2():
    # q = a + b t: d/dt atan2(q) = (a_x b_y − a_y b_x) / |q|², against a central difference.
    from heol_usv_ros.control.flatness import heading_rate_of

    a, b, t, h = 1.0 - 2.0j, 0.4 + 0.9j, 0.7, 1e-6
    q = a + b * t
    exact = (a.real * b.imag - a.imag * b.real) / abs(q) ** 2
    numeric = (cmath.phase(a + b * (t + h)) - cmath.phase(a + b * (t - h))) / (2 * h)
    assert heading_rate_of(q, b) == pytest.approx(exact, rel=1e-12)
    assert heading_rate_of(q, b) == pytest.approx(numeric, rel=1e-7)
