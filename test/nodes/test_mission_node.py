"""Missions on the trajectory node: the reference starts where the boat is when a mission
arrives, in odom metres or WGS-84 through the one datum; a mismatched datum is an ERROR."""

from __future__ import annotations

import math

import pytest
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.contract.geodesy import Datum, enu_of_fix
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN


def _odom(x: float, y: float, psi: float, u: float, t: float = 0.0):
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.frame_id, m.child_frame_id = "odom", "base_link"
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), int((t - int(t)) * 1e9)
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(psi / 2), math.cos(psi / 2)
    m.twist.twist.linear.x = u
    return m


def _path(frame: str, points):
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    msg = Path()
    msg.header.frame_id = frame
    for x, y in points:
        ps = PoseStamped()
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        msg.poses.append(ps)
    return msg


def _fix(lat: float, lon: float, alt: float = 0.0):
    from sensor_msgs.msg import NavSatFix

    f = NavSatFix()
    f.latitude, f.longitude, f.altitude = lat, lon, alt
    return f


@pytest.fixture
def node(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.trajectory import TrajectoryNode

    rclpy_args("type:=mission", "mission_speed_mps:=1.0", "mission_accel_mps2:=0.1")
    n = TrajectoryNode()
    n.sent = []
    n.pub_traj.publish = n.sent.append
    yield n
    n.destroy_node()


def _points(msg):
    return [complex(p.transforms[0].translation.x, p.transforms[0].translation.y)
            for p in msg.points]


def _speeds(msg):
    return [math.hypot(p.velocities[0].linear.x, p.velocities[0].linear.y) for p in msg.points]


def test_a_mission_starts_where_the_boat_is_and_replaces_the_last_one(node):
    assert node.sent == [] and node._status()[0] == OK  # waiting for a mission
    node._on_mission(_path("odom", [(10, 0)]))  # before any odometry: refused, with why
    assert node.sent == [] and "no odometry yet" in node._mission_problem
    node._on_odom(_odom(3.0, -4.0, 0.0, 0.0))
    node._on_mission(_path("odom", [(30, 0), (60, 30)]))
    first = node.sent[-1]
    pts = _points(first)
    assert abs(pts[0] - (3 - 4j)) < 1e-9 and abs(pts[-1] - (60 + 30j)) < 1e-6
    assert max(_speeds(first)) == pytest.approx(1.0, abs=1e-3)  # cruises at 1 m/s
    assert _speeds(first)[0] == 0.0  # from rest, no full-thrust chase
    # A second mission mid-run: it starts from where the boat is now, moving at 0.8 m/s.
    node._on_odom(_odom(12.0, 1.0, 0.5, 0.8, t=30.0))
    node._on_mission(_path("odom", [(0, 0)]))
    second = node.sent[-1]
    assert abs(_points(second)[0] - (12 + 1j)) < 1e-9 and node.missions == 2
    assert _speeds(second)[0] == pytest.approx(0.8)  # it starts with the boat's velocity
    # An empty mission holds the boat where it comes to rest: braking straight ahead at
    # mission_accel_mps2 (0.1 m/s^2: 1.875 x 0.8 / 0.1 = 15 s, 6 m).
    node._on_mission(_path("odom", []))
    hold = _points(node.sent[-1])
    ahead = 6.0 * complex(math.cos(0.5), math.sin(0.5))
    assert abs(hold[0] - (12 + 1j)) < 1e-9 and abs(hold[-1] - (12 + 1j + ahead)) < 1e-9
    assert _speeds(node.sent[-1])[-1] == 0.0


def test_a_mission_is_refused_when_the_boats_odometry_is_old(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.trajectory import TrajectoryNode

    rclpy_args("type:=mission", "use_sim_time:=false")
    n = TrajectoryNode()
    try:
        n.sent = []
        n.pub_traj.publish = n.sent.append
        now = n.get_clock().now().nanoseconds * 1e-9
        n._on_odom(_odom(0.0, 0.0, 0.0, 0.0, t=now - 5.0))
        n._on_mission(_path("odom", [(10, 0)]))
        assert n.sent == [] and "5." in n._mission_problem and "old" in n._mission_problem
        n._on_odom(_odom(1.0, 0.0, 0.0, 0.0, t=now))
        n._on_mission(_path("odom", [(10, 0)]))
        assert len(n.sent) == 1
    finally:
        n.destroy_node()


def test_waypoints_in_wgs84_go_through_the_adapters_datum(node):
    node._on_odom(_odom(0.0, 0.0, 0.0, 0.0))
    node._on_mission(_path("wgs84", [(-4.49, 48.38)]))  # no datum yet
    assert node.sent == [] and "no datum yet" in node._mission_problem
    datum = Datum(48.38, -4.49, 0.0)
    node._on_datum(_fix(*datum))
    node._on_mission(_path("wgs84", [(-4.4895, 48.3805)]))
    e, n, _ = enu_of_fix(48.3805, -4.4895, 0.0, datum)
    assert abs(_points(node.sent[-1])[-1] - complex(e, n)) < 1e-6
    assert 30 < e < 40 and 50 < n < 60  # about 37 m east, 56 m north
    node._on_mission(_path("map_ned", [(1, 1)]))
    assert "neither" in node._mission_problem and node._status()[0] == WARN
    node._on_mission(_path("wgs84", [(-4.49, 123.0)]))
    assert "latitude" in node._mission_problem


def test_a_declared_datum_that_differs_from_the_adapters_is_an_error_naming_both(node):
    from rclpy.parameter import Parameter

    node.set_parameters([Parameter("datum_from_adapter", value=False),
                         Parameter("datum_latitude_deg", value=48.38),
                         Parameter("datum_longitude_deg", value=-4.49)])
    node._on_odom(_odom(0.0, 0.0, 0.0, 0.0))
    node._on_datum(_fix(48.39, -4.49))
    level, message, _ = node._status()
    assert level == ERROR and "(48.38, -4.49, 0.0)" in message and "(48.39, -4.49, 0.0)" in message
    node._on_mission(_path("wgs84", [(-4.4895, 48.3805)]))
    assert node.sent == [] and "datum mismatch" in node._mission_problem
    node._on_datum(_fix(48.38, -4.49))  # the adapter agrees now
    assert node._status()[0] != ERROR
    node._on_mission(_path("wgs84", [(-4.4895, 48.3805)]))
    assert len(node.sent) == 1


def test_a_mission_of_too_many_waypoints_is_refused_before_any_spline(node):
    node._on_odom(_odom(0.0, 0.0, 0.0, 0.0))
    limit = node.values["mission_max_waypoints"]
    node._on_mission(_path("odom", [(k, 0) for k in range(limit + 1)]))
    assert node.sent == [] and "more than mission_max_waypoints" in node._mission_problem


LAWNMOWER = [(0, 0), (60, 0), (60, 10), (0, 10), (0, 20), (60, 20)]


@pytest.mark.parametrize("beside", [0.06, 0.4, 5.0])
def test_a_survey_from_a_boat_beside_its_first_leg_is_planned_whatever_the_limits(
        node, beside):
    # Reproduction: mission_turn_accel_mps2 0.05 (as the docs advised) and a boat at rest
    # 0.06-5 m beside its first leg killed the node (ZeroDivisionError).
    node.set_parameters([__import__("rclpy.parameter").parameter.Parameter(
        "mission_turn_accel_mps2", value=0.05)])
    node._on_odom(_odom(0.0, beside, 0.0, 0.0))
    node._on_mission(_path("odom", LAWNMOWER))
    assert node._mission_problem is None and len(node.sent) == 1
    assert node.session.plan.kind == "survey"


@pytest.mark.parametrize("points, why", [
    ([(0, 0), (math.nan, 1)], "not finite"),
    ([(0, 0), (10, 0), (10, 0)], "waypoints 1 and 2 are 0 m apart"),
    ([(0, 0), (6e4, 0)], "more than 50000 m"),
    ([(0, 0), (10, 0), (10, 1), (20, 1)], "shorter than its corner turns need"),
])
def test_bad_missions_are_refused_in_one_line_and_the_last_one_goes_on(node, points, why):
    node._on_odom(_odom(0.0, -3.0, 0.0, 0.0))
    node._on_mission(_path("odom", LAWNMOWER))
    assert len(node.sent) == 1
    node._on_mission(_path("odom", points))
    assert len(node.sent) == 1 and why in node._mission_problem, node._mission_problem
    assert "\n" not in node._mission_problem and node._status()[0] == WARN
    assert node.session.plan.kind == "survey"  # the survey before it goes on


def test_a_mission_too_long_to_sample_is_refused_not_built(node):
    from rclpy.parameter import Parameter

    node.set_parameters([Parameter("sample_period_s", value=0.001)])
    node._on_odom(_odom(0.0, -3.0, 0.0, 0.0))
    node._on_mission(_path("odom", LAWNMOWER))
    assert node.sent == [] and "max_reference_points" in node._mission_problem
    # The timed references too: 1e6 s every 1 ms is refused before any sample is built.
    refused = node.set_parameters_atomically([Parameter("type", value="line"),
                                              Parameter("duration_s", value=1e6)])
    assert not refused.successful and "max_reference_points" in refused.reason


def test_pause_holds_resume_goes_on_from_the_boat_and_cancel_forgets(node):
    from std_srvs.srv import Trigger

    node._on_odom(_odom(0.0, -3.0, 0.0, 0.0))
    node._on_mission(_path("odom", LAWNMOWER))
    resp = node._on_trigger("pause", Trigger.Response())
    assert resp.success and node.session.paused and node.session.plan.kind == "hold"
    node._on_odom(_odom(20.0, 1.0, 0.0, 0.0))  # drifted while paused
    resp = node._on_trigger("resume", Trigger.Response())
    assert resp.success and node.session.plan.kind == "survey"
    assert _points(node.sent[-1])[0] == pytest.approx(20 + 1j)  # from where the boat is
    node._on_trigger("cancel", Trigger.Response())
    resp = node._on_trigger("resume", Trigger.Response())
    assert not resp.success and "nothing to resume" in resp.message


def test_a_boat_far_behind_its_reference_gets_a_new_plan_from_where_it_is(node):
    node._on_odom(_odom(0.0, -3.0, 0.0, 0.0))
    node._on_mission(_path("odom", LAWNMOWER))
    node._follow()
    assert len(node.sent) == 1  # on its reference: nothing to do
    # 10 m from its reference (inactive for a while): re-planned from the boat, gently.
    t = node.get_clock().now().nanoseconds * 1e-9
    node._on_odom(_odom(-10.0, -12.0, 0.0, 0.0, t))
    node._follow()
    assert len(node.sent) == 2 and node.session.replans == 1
    assert _points(node.sent[-1])[0] == pytest.approx(-10 - 12j)
    assert _speeds(node.sent[-1])[0] == 0.0
