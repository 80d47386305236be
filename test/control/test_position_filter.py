"""Position blended with the integrated velocity: exact on consistent data, the Kalman
variance on noisy data, limit cases of the gain."""

import math

import numpy as np
import pytest

from heol_usv_ros.control.guidance import GuidanceParams
from heol_usv_ros.control.position_filter import PositionFilter, blend_gain
from heol_usv_ros.validation import ConfigError


def test_exact_on_a_quadratic_track_with_uneven_stamps():
    # ζ = ζ0 + v0 t + ½ a t²: ζ̇ is linear, so the trapezoid predicts it exactly and the
    # filtered position is the true one whatever the gain.
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(0.005, 0.02, 500))
    z0, v0, a = 3 - 2j, 1.5 + 0.5j, -0.2 + 0.1j
    f = PositionFilter(0.5, 0.03)
    worst = max(abs(f.update(float(tk), z0 + v0 * tk + 0.5 * a * tk * tk, v0 + a * tk)
                    - (z0 + v0 * tk + 0.5 * a * tk * tk)) for tk in t)
    assert worst < 1e-12


def test_variance_is_the_kalman_one():
    sp, sv, dt, n = 0.5, 0.03, 0.01, 200_000
    rng = np.random.default_rng(2)
    f = PositionFilter(sp, sv)
    # Still vessel: measured position and velocity are pure noise.
    zp = sp * rng.standard_normal(n)
    zv = sv * rng.standard_normal(n)
    est = np.array([f.update(k * dt, complex(zp[k]), complex(zv[k])).real for k in range(n)])
    K = blend_gain(sp, sv, dt)
    Q, R = (sv * dt) ** 2, sp * sp
    P_minus = 0.5 * (Q + math.sqrt(Q * Q + 4 * Q * R))
    # Steady-state posterior variance (1 − K) P⁻; the trapezoid's shared velocity samples
    # correlate successive steps, hence the loose bound.
    P = (1 - K) * P_minus
    measured = np.var(est[20_000:])
    assert 0.5 * P < measured < 1.5 * P
    assert math.sqrt(measured) < sp / 20  # 0.5 m of noise down to under 2.5 cm


def test_gain_limits():
    assert blend_gain(0.0, 0.03, 0.01) == 1.0  # no position noise: the measurement
    assert blend_gain(0.5, 0.0, 0.01) == 0.0  # exact velocity: never corrected
    assert blend_gain(0.02, 0.03, 100.0) > 0.999  # after a long gap: the measurement
    assert 0.0 < blend_gain(0.02, 0.03, 0.01) < blend_gain(0.02, 0.03, 0.02) < 1.0


def test_off_by_default_and_restart_on_time_going_back():
    f = PositionFilter(0.0, 0.03)
    assert f.update(0.0, 1 + 1j, 0j) == 1 + 1j
    g = PositionFilter(0.5, 0.03)
    g.update(0.0, 0j, 0j)
    g.update(0.01, 0.3 + 0j, 0j)
    assert g.update(0.005, 7 + 7j, 0j) == 7 + 7j


def test_position_noise_needs_velocity_noise():
    with pytest.raises(ConfigError, match="position_std"):
        GuidanceParams(position_std=0.5).validated()
    GuidanceParams(position_std=0.5, velocity_std=0.03).validated()
