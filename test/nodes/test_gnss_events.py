"""gnss_odometry survives ordinary sensor events (issue 22, item 2): a fix before the first
IMU sample, NO_FIX then a NaN fix, an IMU gap, a latitude off the Earth. Each is refused
with its reason on /diagnostics, in any order, and the node goes on publishing once the
sensors are sane again. In-process: the callbacks are fed directly.

Also a check over the source: no log call site whose severity is chosen at run time
(rclpy raises "Logger severity cannot be changed between calls" on a throttled one)."""

from __future__ import annotations

import ast
import itertools
import math
from pathlib import Path

import pytest
from conftest import REPO

from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN

SEVERITIES = {"debug", "info", "warn", "warning", "error", "fatal"}
DATUM = (-33.7228, 150.6740)


@pytest.fixture
def node(ros_env):
    import rclpy

    rclpy.init(args=["--ros-args", "-p", "datum_from_first_fix:=false",
                     "-p", f"datum_latitude_deg:={DATUM[0]}",
                     "-p", f"datum_longitude_deg:={DATUM[1]}"])
    from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

    n = GnssOdometryNode()
    n.out = []
    n.pub.publish = n.out.append
    yield n
    n.destroy_node()
    rclpy.try_shutdown()


def _fix(t: float, lat: float = DATUM[0], lon: float = DATUM[1], status: int = 0):
    from sensor_msgs.msg import NavSatFix

    m = NavSatFix()
    ns = round(t * 1e9)
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.status.status = status
    m.latitude, m.longitude = lat, lon
    return m


def _imu(t: float):
    from sensor_msgs.msg import Imu

    m = Imu()
    ns = round(t * 1e9)
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.orientation.w = 1.0
    return m


EVENTS = {
    "fix before any IMU sample": (lambda n, t: n._on_fix(_fix(t)), ERROR, "no IMU sample"),
    "NO_FIX": (lambda n, t: n._on_fix(_fix(t, math.nan, math.nan, status=-1)), WARN,
               "no fix"),
    "NaN fix": (lambda n, t: n._on_fix(_fix(t, math.nan, math.nan)), ERROR, "non-finite"),
    "latitude 123": (lambda n, t: n._on_fix(_fix(t, 123.0)), ERROR,
                     "latitude 123 deg is outside [-90, 90]"),
    "longitude -200": (lambda n, t: n._on_fix(_fix(t, DATUM[0], -200.0)), ERROR,
                       "longitude -200 deg is outside"),
}


@pytest.mark.parametrize("order", list(itertools.permutations(EVENTS))[::7])
def test_no_sequence_of_sensor_events_kills_the_adapter(node, order):
    t = 10.0
    for name in order:
        action, level, reason = EVENTS[name]
        action(node, t)
        assert node.problem[0] == level and reason in node.problem[1], (name, node.problem)
        t += 0.1
    # Sane sensors again, after an IMU gap (a fix 5 s after the last IMU sample: refused).
    node._on_imu(_imu(t))
    node._on_fix(_fix(t + 5.0))
    assert node.problem[0] == ERROR and "no IMU sample" in node.problem[1]
    t += 6.0
    for k in range(4):  # three fixes for the velocity slope, then odometry
        node._on_imu(_imu(t + 0.1 * k))
        node._on_fix(_fix(t + 0.1 * k))
    assert node.out and node.problem is None and node._status()[0] == OK
    assert node.skipped >= len(order)
    # The refused fixes did not move the ENU frame: the datum's own fix is the origin.
    p = node.out[-1].pose.pose.position
    assert abs(p.x) < 1e-6 and abs(p.y) < 1e-6


def _variable_severity_calls(path: Path) -> list[str]:
    """Log calls whose callee is not `<...>.<severity>`: a severity picked at run time."""
    found = []
    tree = ast.parse(path.read_text())
    for call in ast.walk(tree):
        if not isinstance(call, ast.Call):
            continue
        if isinstance(call.func, ast.Name) and call.func.id == "throttled":  # nodes/log.py
            level = call.args[1] if len(call.args) > 1 else None
            if not (isinstance(level, ast.Constant) and level.value in SEVERITIES):
                found.append(f"{path.relative_to(REPO)}:{call.lineno}")
            continue
        if not any(k.arg == "throttle_duration_sec" or k.arg == "once" for k in call.keywords):
            continue
        f = call.func
        if not (isinstance(f, ast.Attribute) and f.attr in SEVERITIES):
            found.append(f"{path.relative_to(REPO)}:{call.lineno}")
    return found


def test_every_throttled_log_call_site_has_one_severity():
    files = [*(REPO / "heol_usv_ros").rglob("*.py"), *(REPO / "sim_node").rglob("*.py")]
    bad = [hit for f in files for hit in _variable_severity_calls(f)]
    assert bad == []
