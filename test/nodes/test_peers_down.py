"""A node that dies is seen by its peers (issue 35, item 3): the guidance goes ERROR when
the reference's publisher leaves the graph (the trajectory node down: missions are not
heard) or the autopilot goes quiet; the autopilot goes ERROR when the guidance's heading
setpoints stop. In-process: the publisher is a real node of this process, destroyed as a
crash in a callback destroys it on the way out (runtime.run_nodes' finally)."""

from __future__ import annotations

import time

from published import captured_guidance, decoded
from test_frozen_stamps import _odom, _reference, rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import ERROR


def _feed(node, n: int, k0: int = 0) -> None:
    """n odometry samples of S1's line at 100 Hz, stamped with the clock as they come."""
    t0 = node.get_clock().now().nanoseconds
    for i, k in enumerate(range(k0, k0 + n)):
        ns = t0 + i * 10_000_000
        time.sleep(max(0.0, (ns - node.get_clock().now().nanoseconds) * 1e-9))
        node._on_odom(_odom(ns, 0.02 * k, 0.0))


def _status_until(node, pred, timeout_s: float = 5.0):
    """The guidance's status once `pred(level, message)` holds (the graph takes a moment
    to show a publisher come or go)."""
    deadline = time.monotonic() + timeout_s
    while True:
        level, message, _ = node.health._status()
        if pred(level, message) or time.monotonic() > deadline:
            return level, message
        time.sleep(0.05)


def test_guidance_is_error_once_the_reference_publisher_is_gone(rclpy_args):  # noqa: F811
    import rclpy
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from heol_usv_ros.contract import topics
    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    rclpy_args("use_sim_time:=false")
    surge = []
    with captured_guidance(surge.append) as node:
        trajectory = rclpy.create_node("trajectory")
        trajectory.create_publisher(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                    QOS_LATCHED)
        node._on_reference(_reference())
        _feed(node, 30)  # the estimator's window filled, then a report period of its own
        node.health._status()
        _feed(node, 30, 30)
        _status_until(node, lambda lvl, _m: node._reference_writers > 0)
        assert node._reference_writers == 1
        # (The level itself may be a WARN on a loaded machine: samples fed late read as
        # odometry latency.)
        assert node._peers_down() == []
        trajectory.destroy_node()
        level, message = _status_until(node, lambda lvl, _m: lvl == ERROR)
        assert level == ERROR, message
        assert ("nobody publishes /reference/trajectory any more: the trajectory node is "
                "down (missions are not heard; following the last reference to its end, "
                "then holding its last point)") in message, message
        # Still commanding: the last reference is followed (a peer gone is reported, the
        # vessel is not dropped).
        surge.clear()
        _feed(node, 1, 60)
        assert len(surge) == 1 and surge[0].wrench.force.x != 0.0


def test_a_reference_fed_without_a_publisher_is_no_error(rclpy_args):  # noqa: F811
    """Never a publisher seen (a test, a composed graph talking in-process): no ERROR."""
    rclpy_args("use_sim_time:=false")
    with captured_guidance() as node:
        node._on_reference(_reference())
        _feed(node, 30)  # the estimator's window filled, then a report period of its own
        node.health._status()
        _feed(node, 30, 30)
        level, message, _ = node.health._status()
        assert level != ERROR and node._peers_down() == [], message


def test_autopilot_is_error_once_the_heading_setpoints_stop(rclpy_args):  # noqa: F811
    from geometry_msgs.msg import QuaternionStamped, WrenchStamped

    from heol_usv_ros.nodes.autopilot import AutopilotNode

    rclpy_args("use_sim_time:=false", "max_odom_age_s:=10.0")
    node = AutopilotNode()
    try:
        node.pub.publish = decoded(node.pub, lambda m: None)
        node.create_subscription(WrenchStamped, node.pub.topic_name, lambda m: None, 10)
        t0 = node.get_clock().now().nanoseconds - 3_000_000_000  # 3 s of samples, to now

        def heading(ns: int) -> QuaternionStamped:
            msg = QuaternionStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
            msg.quaternion.w = 1.0
            return msg

        for k in range(100):  # 1 s with its setpoints
            ns = t0 + k * 10_000_000
            node._on_odom(_odom(ns, 0.02 * k, 0.0))
            node._on_heading(heading(ns))
        level, message, _ = node.health._status()
        assert "guidance is down" not in message, message
        timeout_ns = round(node.health.timeout_s * 1e9)
        for k in range(100, 100 + timeout_ns // 10_000_000 + 10):  # odometry only
            node._on_odom(_odom(t0 + k * 10_000_000, 0.02 * k, 0.0))
        level, message, _ = node.health._status()
        assert level == ERROR, message
        assert (f"heading setpoint over {node.health.timeout_s} s older than the odometry: "
                "the guidance is down") in message, message
    finally:
        node.destroy_node()
