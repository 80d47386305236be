"""Arbitrary and hostile input sequences never give a non-finite or out-of-limit command."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from heol_usv_ros.control.autopilot import AutopilotParams, HeadingAutopilot
from heol_usv_ros.control.controller import make_guidance
from heol_usv_ros.control.laws import LAW_NAMES as LAWS

hostile = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e300, -1e300, 1e-300, 5e6, math.nan, math.inf, -math.inf]),
    st.floats(-100.0, 100.0),
)
sample = st.tuples(
    st.one_of(st.just(0.01), st.just(-0.5), st.just(0.0), st.just(3.0), hostile),  # dt
    hostile, hostile, hostile, hostile, hostile, hostile,  # x, y, psi, u, v, r
    hostile, hostile, hostile, hostile, hostile, hostile,  # reference p, v, a
)
F_MAX, F_MIN, TAU_R_MAX = 200.0, -100.0, 50.0


def _run(law, seq):
    g = make_guidance(law, surge_force_max=F_MAX, surge_force_min=F_MIN, m_u=2.0)
    a = HeadingAutopilot(AutopilotParams(gamma=1.0, yaw_moment_max=TAU_R_MAX, type="pd"))
    t = 0.0
    for dt, x, y, psi, u, v, r, px, py, vx, vy, ax, ay in seq:
        t = t + dt if math.isfinite(dt) else dt
        cmd = g.step(t, x, y, psi, u, v, complex(px, py), complex(vx, vy), complex(ax, ay))
        assert math.isfinite(cmd.tau_u) and F_MIN <= cmd.tau_u <= F_MAX, cmd
        assert math.isfinite(cmd.psi_ref), cmd
        tau_r = a.step(t, psi, r, cmd.psi_ref)
        assert math.isfinite(tau_r) and abs(tau_r) <= TAU_R_MAX, tau_r
        if not math.isfinite(t):
            t = 0.0


@settings(max_examples=250, deadline=None)
@given(st.sampled_from(LAWS), st.lists(sample, min_size=1, max_size=40))
def test_commands_stay_finite_and_inside_limits(law, seq):
    _run(law, seq)


def test_10000_hostile_samples_mixed_into_a_normal_run():
    # A vessel on a circle, with every 7th sample replaced by something hostile and stamps
    # that jump back now and then: no crash, no bad command, and it keeps controlling.
    import random

    rng = random.Random(3)
    bad = [math.nan, math.inf, -math.inf, 1e300, -1e300]
    seq = []
    for k in range(10000):
        a = 0.001 * k
        row = [0.01, 20 * math.cos(a), 20 * math.sin(a), a + math.pi / 2, 2.0, 0.0, 0.1,
               20.0 * math.cos(a), 20.0 * math.sin(a), -2 * math.sin(a), 2 * math.cos(a),
               0.0, 0.0]
        if k % 7 == 3:
            row[rng.randrange(1, 13)] = rng.choice(bad)
        if k % 501 == 0:
            row[0] = -1.0  # time goes back
        seq.append(tuple(row))
    for law in LAWS:
        _run(law, seq)


def test_refused_samples_restart_the_window_and_hold_the_heading():
    g = make_guidance()
    for k in range(20):
        cmd = g.step(0.01 * k, 0.0, 0.0, 0.3, 1.0, 0.0, 0j, 1 + 0j, 0j)
    assert g.law.estimator.full
    held = cmd.psi_ref
    bad = g.step(0.2, math.nan, 0.0, 0.3, 1.0, 0.0, 0j, 1 + 0j, 0j)
    assert bad.tau_u == 0.0 and bad.psi_ref == held and "position" in bad.refused
    assert not g.law.estimator.full and g.refused == 1
