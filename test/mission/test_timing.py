"""The mission layer's timing: the speed profile in closed form against its own derivatives,
and the drift blend."""

import numpy as np
import pytest

from heol_usv_ros.mission.timing import SMOOTHSTEP_PEAK, DriftBlend, SpeedProfile


def _numeric(f, t, h=1e-4):
    return (f(t + h) - f(t - h)) / (2 * h)


@pytest.mark.parametrize("v0, cruise, length", [(0.0, 1.5, 100.0), (0.8, 1.5, 100.0),
                                                (2.5, 1.5, 100.0), (0.0, 1.5, 3.0),
                                                (1.0, 1.5, 1.0)])
def test_speed_profile_is_c2_bounded_and_covers_the_path(v0, cruise, length):
    a = 0.2
    prof = SpeedProfile(v0, cruise, length, a)
    ts = np.linspace(-1.0, prof.duration_s + 1.0, 4001)
    s, v, acc = map(np.array, zip(*(prof(t) for t in ts)))
    assert prof(0.0)[:2] == (0.0, v0) and prof(prof.duration_s) == (length, 0.0, 0.0)
    assert np.all(np.diff(s) >= -1e-12) and s.max() == pytest.approx(length, abs=1e-9)
    inside = (ts > 0.01) & (ts < prof.duration_s - 0.01)
    # ṡ and s̈ are the derivatives of s and ṡ (an independent check of the closed forms).
    for t in ts[inside][::97]:
        assert _numeric(lambda x: prof(x)[0], t) == pytest.approx(prof(t)[1], abs=1e-6)
        assert _numeric(lambda x: prof(x)[1], t) == pytest.approx(prof(t)[2], abs=1e-5)
    # Continuous at the phase boundaries (C²), and the acceleration within accel_max unless
    # the boat is too fast to stop within the path.
    for ph in prof.phases[1:]:
        before, after = prof(ph.t0 - 1e-9), prof(ph.t0 + 1e-9)
        assert np.allclose(before, after, atol=1e-6)
    if 0.5 * SMOOTHSTEP_PEAK / a * v0 * v0 < length:
        assert np.abs(acc).max() <= a * (1 + 1e-9)
        assert v.max() <= max(cruise, v0) + 1e-12


def test_smoothstep_peak_acceleration_is_1_875_dv_over_t():
    prof = SpeedProfile(0.0, 1.0, 1000.0, 0.5)
    T = prof.phases[0].T
    assert T == pytest.approx(SMOOTHSTEP_PEAK * 1.0 / 0.5)
    assert prof(T / 2)[2] == pytest.approx(0.5, rel=1e-12)  # the peak, at mid-change


def test_drift_blend_starts_at_the_drift_and_ends_at_rest_within_the_acceleration():
    dv, a = 0.3 - 0.1j, 0.1
    d = DriftBlend(dv, a)
    assert d(0.0) == (0j, dv, pytest.approx(-6 * dv / d.T))
    assert abs(d(0.0)[2]) == pytest.approx(a)  # the largest |δ̈|, at the start
    ts = np.linspace(0.0, d.T, 2001)
    assert max(abs(d(t)[2]) for t in ts) <= a * (1 + 1e-12)
    assert d(d.T) == (0j, 0j, 0j) and all(abs(x) < 1e-8 for x in d(d.T * (1 - 1e-9)))
    for t in ts[1:-1:157]:
        assert _numeric(lambda x: d(x)[0], t) == pytest.approx(d(t)[1], abs=1e-7)
        assert _numeric(lambda x: d(x)[1], t) == pytest.approx(d(t)[2], abs=1e-7)


def test_without_slow_zones_the_profile_is_the_cruise_profile():
    # The general construction gives the closed-form three phases exactly.
    prof = SpeedProfile(0.5, 1.0, 60.0, 0.1)
    k = SMOOTHSTEP_PEAK / 0.1
    assert [(p.v_a, p.v_b) for p in prof.phases] == [(0.5, 1.0), (1.0, 1.0), (1.0, 0.0)]
    assert prof.phases[0].T == pytest.approx(k * 0.5)
    d1, d3 = 0.5 * k * (1.0 - 0.25), 0.5 * k * 1.0
    assert prof.phases[1].T == pytest.approx(60.0 - d1 - d3)

