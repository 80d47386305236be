"""Twin-thruster allocation (τ_u, τ_r) <-> (T_L, T_R), and Fossen's Otter parameters."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from heol_usv_ros.model.thrusters import (
    TwinThrusters,
    allocate,
    propeller_speed,
    thrust_of_speed,
    wrench,
)
from heol_usv_ros.model.vessel import otter_fossen

TH = TwinThrusters()
LO, HI = TH.thrust_min_n, TH.thrust_max_n
wrenches = st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4))


def _feasible(tau_u, tau_r):
    left, right = 0.5 * tau_u - tau_r / (2 * TH.arm_m), 0.5 * tau_u + tau_r / (2 * TH.arm_m)
    return LO <= left <= HI and LO <= right <= HI


@settings(max_examples=500, deadline=None)
@given(st.floats(LO, HI), st.floats(LO, HI))
def test_feasible_wrenches_are_allocated_exactly(left, right):
    tau_u, tau_r = wrench(left, right, TH)
    got = allocate(tau_u, tau_r, TH)
    np.testing.assert_allclose(got, (left, right), atol=1e-9)
    np.testing.assert_allclose(wrench(*got, TH), (tau_u, tau_r), atol=1e-9)


@settings(max_examples=500, deadline=None)
@given(wrenches)
def test_thrusts_always_inside_limits_and_yaw_kept_when_it_alone_is_feasible(tw):
    tau_u, tau_r = tw
    left, right = allocate(tau_u, tau_r, TH)
    assert LO <= left <= HI and LO <= right <= HI
    got_u, got_r = wrench(left, right, TH)
    if abs(tau_r) <= TH.yaw_moment_max:
        assert got_r == pytest.approx(tau_r, abs=1e-9)  # yaw first
        # ...then the surge force closest to the request among those keeping the yaw.
        lo_u = 2 * (LO + abs(tau_r) / (2 * TH.arm_m))
        hi_u = 2 * (HI - abs(tau_r) / (2 * TH.arm_m))
        assert got_u == pytest.approx(min(hi_u, max(lo_u, tau_u)), abs=1e-9)
    else:
        assert got_r == pytest.approx(math.copysign(TH.yaw_moment_max, tau_r), abs=1e-9)
    if _feasible(tau_u, tau_r):
        assert (got_u, got_r) == pytest.approx((tau_u, tau_r), abs=1e-9)


def test_limit_cases():
    assert allocate(0.0, 0.0, TH) == (0.0, 0.0)
    assert allocate(1e9, 0.0, TH) == (HI, HI)
    assert allocate(-1e9, 0.0, TH) == (LO, LO)
    assert allocate(math.nan, 1.0, TH) == (0.0, 0.0)
    # Full yaw: one propeller full ahead, the other full astern, whatever the surge asked.
    assert allocate(200.0, 1e9, TH) == (LO, HI)
    assert wrench(LO, HI, TH)[1] == pytest.approx(TH.yaw_moment_max)
    # A positive yaw moment (turn left, counter-clockwise) pushes harder on the right.
    left, right = allocate(50.0, 10.0, TH)
    assert right > left


@pytest.mark.parametrize("thrust", [HI, 58.1, 1e-3, 0.0, -1e-3, -30.0, LO])
def test_propeller_speed_round_trip(thrust):
    assert thrust_of_speed(propeller_speed(thrust, TH), TH) == pytest.approx(thrust, abs=1e-9)
    assert propeller_speed(1e6, TH) == propeller_speed(HI, TH)


def test_otter_matches_fossen_and_the_spec():
    v = otter_fossen()
    assert (v.m_u, v.m_v) == pytest.approx((80 + 5.5, 80 + 82.5))
    assert v.c < 0  # slender hull: m_v > m_u (SPEC §2)
    assert v.b == pytest.approx(-1.0 / v.a)
    # 2 x 119.7 N balance the surge damping at 6 knots.
    assert v.beta_u * v.m_u * 6 * 0.5144 == pytest.approx(2 * 119.7)
    assert (v.beta_v, v.gamma, v.gamma_rr) == pytest.approx((1.0, 1.0, 10.0))
    # SPEC §6: with the 45 kg maximum payload, a ≈ 1.73 and β_u ≈ 0.74.
    heavy = otter_fossen(45.0)
    assert heavy.a == pytest.approx(1.73, abs=0.005)
    assert heavy.beta_u == pytest.approx(0.74, abs=0.01)
    with pytest.raises(ValueError, match="payload"):
        otter_fossen(60.0)
