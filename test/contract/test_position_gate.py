"""The GNSS position gate (contract/position_gate.py): a fix is taken when it lies within
r(dt) of the last accepted one carried by its velocity, a jump is not, consistent fixes
off the old track become a new start after `reacquire_fixes`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heol_usv_ros.contract.position_gate import (
    ACCEPTED,
    JUMP,
    REACQUIRED,
    GateParams,
    PositionGate,
    gate_radius_m,
    horizontal_variance,
)


def _track_at_speed(gate: PositionGate, n: int, v: complex, dt: float = 0.1,
                    noise_m: float = 0.0, seed: int = 0) -> float:
    """n fixes along p = v t (+ white noise), velocity told; returns the last time."""
    rng = np.random.default_rng(seed)
    t = 0.0
    for k in range(n):
        t = k * dt
        p = v * t + complex(*rng.normal(0.0, noise_m, 2)) if noise_m else v * t
        assert gate.check(t, p.real, p.imag, noise_m ** 2) == ACCEPTED
        gate.velocity(v.real, v.imag, 0.0)
    return t


def test_the_radius_is_the_closed_form():
    g = GateParams(jump_gate_sigma=5.0, jump_gate_min_m=0.1, max_accel_mps2=2.0)
    gate = PositionGate(g)
    gate.check(0.0, 0.0, 0.0, 0.04)
    gate.velocity(1.0, 0.0, 0.01)
    dt = 0.5
    expect = 5.0 * math.sqrt(0.04 + 0.04 + 0.01 * dt * dt) + 0.5 * 2.0 * dt * dt
    assert gate_radius_m(dt, 0.04, gate.track, g) == pytest.approx(expect, rel=1e-15)
    # The floor where the noise is small; the speed bound while no velocity is known.
    g0 = GateParams(jump_gate_min_m=1.0, max_accel_mps2=0.0, max_speed_mps=10.0)
    fresh = PositionGate(g0)
    fresh.check(0.0, 0.0, 0.0, 0.0)
    assert gate_radius_m(0.1, 0.0, fresh.track, g0) == pytest.approx(1.0 + 10.0 * 0.1)


def test_a_boat_at_speed_with_rtk_noise_is_never_gated():
    gate = PositionGate()
    _track_at_speed(gate, 3000, complex(1.5, -0.7), noise_m=0.02, seed=3)
    assert gate.jumps == 0


def test_a_turning_accelerating_boat_within_the_declared_acceleration_passes():
    # Circle R = 20 m at 2 m/s: 0.2 m/s^2 centripetal, under the 2 m/s^2 declared.
    gate = PositionGate(GateParams(jump_gate_min_m=0.01))
    for k in range(2000):
        t = 0.1 * k
        p = 20.0 * np.exp(1j * 0.1 * t)
        v = 2.0j * np.exp(1j * 0.1 * t)
        assert gate.check(t, p.real, p.imag, 0.0) == ACCEPTED
        gate.velocity(v.real, v.imag, 0.0)


def test_a_500_m_jump_is_refused_and_the_track_goes_on():
    gate = PositionGate()
    t = _track_at_speed(gate, 50, complex(1.0, 0.0))
    assert gate.check(t + 0.1, 500.0, 0.0, 0.0) == JUMP
    assert gate.last_offset_m == pytest.approx(500.0 - (t + 0.1), abs=1e-9)
    # The next fixes on the old track are taken: the jump was one fix.
    assert gate.check(t + 0.2, t + 0.2, 0.0, 0.0) == ACCEPTED
    assert gate.jumps == 1 and gate.streak == 0


def test_consistent_fixes_off_the_track_are_a_reacquisition_after_the_declared_count():
    gate = PositionGate(GateParams(reacquire_fixes=5))
    t = _track_at_speed(gate, 50, complex(1.0, 0.0))
    verdicts = [gate.check(t + 0.1 * k, 30.0 + (t + 0.1 * k), 12.0, 0.0)
                for k in range(1, 6)]
    assert verdicts == [JUMP] * 4 + [REACQUIRED]
    assert gate.reacquisitions == 1
    k = 6
    assert gate.check(t + 0.1 * k, 30.0 + (t + 0.1 * k), 12.0, 0.0) == ACCEPTED


def test_scattered_outliers_never_make_a_new_start():
    gate = PositionGate(GateParams(reacquire_fixes=3))
    t = _track_at_speed(gate, 20, 0j)
    rng = np.random.default_rng(1)
    for k in range(1, 40):
        e, n = rng.uniform(-500, 500, 2)
        assert gate.check(t + 0.1 * k, e, n, 0.0) == JUMP


def test_horizontal_variance_takes_the_declared_noise_where_the_receiver_says_less():
    assert horizontal_variance([[4.0, 0.0], [0.0, 2.0]], 0.0) == 3.0
    assert horizontal_variance([[0.0, 0.0], [0.0, 0.0]], 0.5) == 0.25
    assert horizontal_variance([[math.nan, 0.0], [0.0, 1.0]], 0.1) == pytest.approx(0.01)
