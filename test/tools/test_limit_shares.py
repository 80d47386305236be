"""The time at a limit a run reports is the time the nodes' diagnostics report one: a
propeller, the surge force or the yaw moment at its limit, or the heading error beyond
heading_error_max (the yaw authority holding a turn)."""

import numpy as np
import pytest

from heol_usv_ros.tools.metrics import RunLog, effort_metrics
from heol_usv_ros.tools.sweep import _cell


def _log(n: int = 100, thrust: bool = True) -> RunLog:
    t = np.arange(n) * 0.1
    zeros = np.zeros(n)
    return RunLog(t=t, position=zeros + 0j, reference=zeros + 0j, psi=zeros.copy(),
                  psi_ref=zeros.copy(), tau_u=np.full(n, 10.0), tau_r=zeros.copy(),
                  F_hat=zeros + 0j, disturbance=zeros + 0j,
                  thrust=np.full((n, 2), 5.0) if thrust else None)


LIMITS = dict(thrust_limits=(-60.0, 100.0), yaw_moment_max=70.0,
              surge_limits=(-120.0, 200.0), heading_error_max=0.3)


def test_each_reported_limit_counts_once_and_by_kind():
    log = _log()
    log.thrust[0:10, 0] = 100.0          # a propeller at its forward limit: 10 samples
    log.tau_r[5:25] = -70.0              # yaw moment at its limit: 20 (5 shared with thrust)
    log.psi_ref[40:50] = 0.31            # heading error beyond its bound: 10
    log.psi_ref[50:60] = 0.29            # within it: not a limit
    log.psi[60:70] = 2 * np.pi + 0.1     # a whole turn away is no error
    log.tau_u[80:85] = 200.0             # surge force at its limit, thrusts not: 5
    m = effort_metrics(log, 0.0, **LIMITS)
    assert m["limit_share"] == pytest.approx((10 + 15 + 10 + 5) / 100)
    assert m["time_at_limit_s"] == pytest.approx(40 * 0.1)
    assert m["actuator_limit_share"] == pytest.approx(10 / 100)
    assert m["yaw_limit_share"] == pytest.approx((20 + 10) / 100)


def test_a_wrench_vessel_counts_its_wrench_as_the_actuators():
    log = _log(thrust=False)
    log.tau_r[0:30] = 70.0
    log.psi_ref[90:100] = -1.0
    m = effort_metrics(log, 0.0, **LIMITS)
    assert m["actuator_limit_share"] == pytest.approx(0.3)
    assert m["yaw_limit_share"] == pytest.approx(0.4)
    assert m["limit_share"] == pytest.approx(0.4)


def test_only_the_window_after_settling_counts():
    log = _log()
    log.psi_ref[:50] = 1.0
    assert effort_metrics(log, 5.0, **LIMITS)["limit_share"] == 0.0
    assert effort_metrics(log, 0.0, **LIMITS)["limit_share"] == pytest.approx(0.5)


def test_the_summary_says_which_limit_held_most():
    yaw = {"limit_share": 0.19, "actuator_limit_share": 0.02, "yaw_limit_share": 0.18}
    assert _cell(0.011, 0.126, yaw) == "0.011 / 0.126 (at a limit 19 %: yaw authority)"
    thrust = {"limit_share": 0.34, "actuator_limit_share": 0.33, "yaw_limit_share": 0.05}
    assert _cell(0.3, 0.37, thrust) == "0.3 / 0.37 (at a limit 34 %: actuators)"
    # Rows of an older campaign carry the share alone; under the mark nothing is said.
    assert _cell(0.3, 0.37, {"limit_share": 0.34}) == "0.3 / 0.37 (at a limit 34 %)"
    assert _cell(0.01, 0.02, yaw | {"limit_share": 0.1}) == "0.01 / 0.02"
