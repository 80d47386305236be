"""Every subscribed field checked where it enters (issue 22, item 3): a zero or scaled
quaternion, a foreign frame, a stamp far from the node's clock are refused with a one-line
reason and a /diagnostics state that is not OK, and never reach a command. In-process."""

from __future__ import annotations

import math
import time

import pytest
from published import decoded
from test_frozen_stamps import _odom, _reference, rclpy_args  # noqa: F401 - fixture

from heol_usv_ros.nodes.diagnostics import ERROR


def _now_ns(node) -> int:
    return node.get_clock().now().nanoseconds


def _guidance():
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    node = GuidanceNode(HEOL)
    out = []
    node.pub_surge.publish = decoded(node.pub_surge, lambda m: out.append(m.wrench.force.x))
    node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
    node._on_reference(_reference())
    return node, out


BAD = {
    "zero quaternion": (lambda m: setattr(m.pose.pose.orientation, "w", 0.0),
                        "quaternion of norm 0"),
    "scaled quaternion": (lambda m: setattr(m.pose.pose.orientation, "w", 2.0),
                          "quaternion of norm 2"),
    "frame map_ned": (lambda m: setattr(m.header, "frame_id", "map_ned"),
                      "frame 'map_ned', not the configured 'odom'"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_fields_never_reach_a_command(rclpy_args, case):  # noqa: F811
    rclpy_args("use_sim_time:=false")
    node, out = _guidance()
    try:
        spoil, reason = BAD[case]
        t0 = _now_ns(node)
        for k in range(50):
            m = _odom(t0 + k * 10_000_000, 0.0, 3.0)
            spoil(m)
            node._on_odom(m)
        assert out == []  # not one command computed from them
        level, message, values = node.health._status()
        assert level == ERROR and reason in message, message
        assert int(values["rejected_inputs"]) == 50
    finally:
        node.destroy_node()


@pytest.mark.parametrize("offset_s, reason", [(1000.0, "ahead of the clock"),
                                              (-100.0, "s old")])
def test_stamps_far_from_the_clock_are_refused(rclpy_args, offset_s, reason):  # noqa: F811
    rclpy_args("use_sim_time:=false")
    node, out = _guidance()
    try:
        t0 = _now_ns(node) + round(offset_s * 1e9)
        for k in range(20):
            node._on_odom(_odom(t0 + k * 10_000_000, 0.0, 3.0))
        assert out == []
        assert reason in node.health._status()[1]
        # A stamp of now is taken.
        node._on_odom(_odom(_now_ns(node), 0.0, 3.0))
        assert len(out) == 1 and math.isfinite(out[0])
    finally:
        node.destroy_node()


def test_autopilot_refuses_the_same(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.autopilot import AutopilotNode

    rclpy_args("use_sim_time:=false")
    node = AutopilotNode()
    try:
        out = []
        node.pub.publish = decoded(node.pub, lambda m: out.append(m))
        m = _odom(_now_ns(node), 0.0, 0.0)
        m.pose.pose.orientation.w = 0.0
        node._on_odom(m)
        assert out == [] and "quaternion of norm 0" in node.health._status()[1]
    finally:
        node.destroy_node()


def test_ned_odometry_forwards_neither_nan_nor_zero_quaternions(rclpy_args):  # noqa: F811
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.ned_odometry import NedOdometryNode

    rclpy_args()
    node = NedOdometryNode()
    try:
        out = []
        node.pub.publish = decoded(node.pub, out.append)
        for spoil in (lambda m: setattr(m.pose.pose.position, "x", math.nan),
                      lambda m: setattr(m.pose.pose.orientation, "w", 0.0)):
            m = Odometry()
            m.pose.pose.orientation.w = 1.0
            spoil(m)
            node._on_odom(m)
            assert out == []
            assert node._status()[0] == ERROR
        m = Odometry()
        m.pose.pose.orientation.w = 1.0
        node._on_odom(m)
        assert len(out) == 1
    finally:
        node.destroy_node()


def test_an_imu_without_orientation_is_refused_with_the_reason(ros_env):
    import rclpy
    from sensor_msgs.msg import Imu

    rclpy.init(args=[])
    from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

    node = GnssOdometryNode()
    try:
        m = Imu()
        m.orientation_covariance[0] = -1.0  # REP-145: no orientation
        node._on_imu(m)
        assert not node._imu and "gives no orientation" in node.problem[1]
        m = Imu()  # the (0, 0, 0, 0) quaternion of a driver that forgot it
        m.orientation.w = 0.0
        node._on_imu(m)
        assert not node._imu and "norm 0" in node.problem[1]
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    time.sleep(0)


def _shifted_reference(frame: str = "odom", dx: float = 0.0, start_ns: int = 0):
    ref = _reference()
    ref.header.frame_id = frame
    ref.header.stamp.sec, ref.header.stamp.nanosec = start_ns // 10**9, start_ns % 10**9
    for pt in ref.points:
        pt.transforms[0].translation.x += dx
    return ref


@pytest.mark.parametrize("case, reason", [
    ("frame", "reference in frame 'map_ned', not the configured 'odom'"),
    ("far", "m from the origin of 'odom' (max_reference_distance_m 50000)"),
    ("ahead", "s ahead of the clock (max_reference_lead_s 600)"),
])
def test_a_reference_far_away_ahead_or_in_another_frame_is_refused(rclpy_args, case,  # noqa: F811
                                                                  reason):
    # Reproduction: a reference 1e7 m away or starting 1e5 s ahead was taken.
    rclpy_args("use_sim_time:=false")
    node, out = _guidance()
    try:
        held = node.reference
        now = _now_ns(node)
        bad = {"frame": _shifted_reference("map_ned", start_ns=now),
               "far": _shifted_reference(dx=1e7, start_ns=now),
               "ahead": _shifted_reference(start_ns=now + 10**5 * 10**9)}[case]
        node._on_reference(bad)
        assert node.reference is held  # the reference held is kept
        level, message, values = node.health._status()
        assert level == ERROR and reason in message, message
        node._on_reference(_shifted_reference(start_ns=now))  # a good one is taken
        assert node.reference is not held
    finally:
        node.destroy_node()


def test_a_foreign_reference_is_refused_from_its_first_message(rclpy_args):  # noqa: F811
    # Reproduction: a second node publishing reference/trajectory was followed silently.
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    rclpy_args("use_sim_time:=false")
    node, out = _guidance()
    mine = rclpy.create_node("trajectory")
    intruder = rclpy.create_node("intruder")
    try:
        for n in (mine, intruder):
            n.create_publisher(MultiDOFJointTrajectory, "/reference/trajectory", QOS_LATCHED)
        executor = SingleThreadedExecutor()
        for n in (node, mine, intruder):
            executor.add_node(n)
        deadline = time.monotonic() + 10.0
        while len(node.get_publishers_info_by_topic("/reference/trajectory")) < 2:
            assert time.monotonic() < deadline, "the publishers were never discovered"
            executor.spin_once(timeout_sec=0.05)
        held = node.reference
        node._on_reference(_shifted_reference(dx=50.0, start_ns=_now_ns(node)))
        assert node.reference is held
        message = node.health._status()[1]
        assert "from 2 publishing nodes (/intruder, /trajectory)" in message, message
    finally:
        for n in (mine, intruder):
            n.destroy_node()
        node.destroy_node()
