"""A command stamped far ahead of a receiver's clock (issue 36, item 1): one WrenchStamped
of 1000 N stamped now + 3600 s, sent while odometry had stopped, was allocated (239.4 N)
and then held back every later good command until the wall clock reached its stamp. Every
command receiver (allocator, normalised_wrench, the simulator, the autopilot for ψ*)
refuses it where it enters, says so on /diagnostics, and takes the next good command.
In-process: the callbacks fed as rclpy hands them the messages, publishers captured."""

from __future__ import annotations

import time

from published import decoded
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import ERROR, OK

HOUR_NS = 3600 * 10**9


def _wrench(ns: int, force: float = 0.0, torque: float = 0.0):
    from geometry_msgs.msg import WrenchStamped

    m = WrenchStamped()
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.wrench.force.x, m.wrench.torque.z = force, torque
    return m


def _feed_pair(node, ns: int, surge: float, yaw: float, seq: list[int]) -> None:
    seq[0] += 1
    info = {"publication_sequence_number": seq[0]}
    node._on_command("surge", _wrench(ns, surge), surge, info)
    node._on_command("yaw", _wrench(ns, torque=yaw), yaw, info)


def _now(node) -> int:
    return node.get_clock().now().nanoseconds


def test_allocator_refuses_a_future_stamped_command_and_allocates_every_later_one(
        rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args("use_sim_time:=false")
    node = AllocatorNode()
    left: list[float] = []
    node.pub_left.publish = decoded(node.pub_left, lambda m: left.append(m.data))
    node.pub_right.publish = decoded(node.pub_right, lambda m: None)
    node.pub_command.publish = decoded(node.pub_command, lambda m: None)
    node.authority.allowed = lambda topic: True  # the graph check aside
    seq = [0]
    try:
        for _ in range(20):  # the guidance and autopilot: 77.6 N, stamped now
            _feed_pair(node, _now(node), 77.6, 0.0, seq)
        assert len(left) == 20
        good = left[-1]
        # Odometry stops: no command; 1.4 s in, one 1000 N stamped an hour ahead.
        node._on_command("surge", _wrench(_now(node) + HOUR_NS, 1000.0), 1000.0,
                         {"publication_sequence_number": 1})
        node._watch()
        assert len(left) == 20  # nothing of it reached a propeller
        level, message, values = node._status()
        assert level == ERROR and "ahead of the clock (max_cmd_lead_s 0.5)" in message, message
        assert values["refused_command_stamps"] == "1"
        # Odometry is back: every good command is allocated.
        for _ in range(290):
            _feed_pair(node, _now(node), 77.6, 0.0, seq)
        assert len(left) == 310 and set(left[20:]) == {good}
        # Too old on the receiver's clock (cmd_timeout_s): refused as well.
        _feed_pair(node, _now(node) - 10**9, 200.0, 0.0, seq)
        assert len(left) == 310
        node.stamps.REPORT_S = 0.0
        assert node._status()[0] == OK
    finally:
        node.destroy_node()


def test_normalised_wrench_refuses_a_future_stamped_command(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.normalised_wrench import NormalisedWrenchNode

    rclpy_args("use_sim_time:=false")
    node = NormalisedWrenchNode()
    out: list[float] = []
    node.pub.publish = decoded(node.pub, lambda m: out.append(m.wrench.force.x))
    seq = [0]
    try:
        _feed_pair(node, _now(node), 50.0, 0.0, seq)
        _feed_pair(node, _now(node) + HOUR_NS, 1000.0, 0.0, seq)
        assert out == [0.25]
        assert node._status()[0] == ERROR
        for _ in range(10):
            _feed_pair(node, _now(node), 50.0, 0.0, seq)
        assert out == [0.25] * 11
    finally:
        node.destroy_node()


def test_the_simulator_refuses_a_command_ahead_of_its_own_clock(rclpy_args):  # noqa: F811
    from sim_node.node import SimNode

    rclpy_args("scenario:=s2_otter_circle", "mode:=realtime")
    node = SimNode()
    try:
        vessel = node.vessels[0]
        node._clock_ns = 5 * 10**9  # the simulator's own time, 5 s in
        vessel._on_command("surge", _wrench(node._clock_ns, 40.0), 40.0)
        vessel._on_command("surge", _wrench(node._clock_ns + HOUR_NS, 1000.0), 1000.0)
        assert vessel.surge == (node._clock_ns, 40.0)  # what was applied stands
        assert vessel.rejected == 1
        assert node._status()[0] == ERROR
        node._clock_ns += 10_000_000
        vessel._on_command("surge", _wrench(node._clock_ns, 41.0), 41.0)
        assert vessel.surge == (node._clock_ns, 41.0)  # the next good one is taken
    finally:
        node.destroy_node()


def test_autopilot_refuses_a_heading_setpoint_stamped_ahead(rclpy_args):  # noqa: F811
    from geometry_msgs.msg import QuaternionStamped
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.autopilot import AutopilotNode

    rclpy_args("use_sim_time:=false", "armed:=true")
    node = AutopilotNode()
    out: list[int] = []
    node.pub.publish = decoded(node.pub, lambda m: out.append(
        m.header.stamp.sec * 10**9 + m.header.stamp.nanosec))
    try:

        def step(ns: int, heading_ns: int) -> None:
            odom = Odometry()
            odom.header.stamp.sec, odom.header.stamp.nanosec = ns // 10**9, ns % 10**9
            odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
            odom.pose.pose.orientation.w = 1.0
            node._on_odom(odom)
            h = QuaternionStamped()
            h.header.stamp.sec, h.header.stamp.nanosec = (heading_ns // 10**9,
                                                          heading_ns % 10**9)
            h.quaternion.w = 1.0
            node._on_heading(h)

        for _ in range(5):
            ns = _now(node)
            step(ns, ns)
        assert len(out) == 5
        ns = _now(node)
        step(ns, ns + HOUR_NS)
        assert node._psi_ref_ns != ns + HOUR_NS and node.stamps.refused == 1
        assert len(out) == 5  # no yaw moment from it
        time.sleep(0.01)
        for _ in range(5):
            ns = _now(node)
            step(ns, ns)
        assert len(out) == 10 and out[-1] == ns
    finally:
        node.destroy_node()
