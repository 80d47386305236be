"""The e-stop (issue 38, an operator's controls): `estop` (std_msgs/Bool) or `~/estop`
stops the allocator, the guidance and the autopilot at once, zero out within 50 ms of the
message, latched: every activation refused until cleared, and clearing does not arm."""

from __future__ import annotations

import time

import pytest
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture
from test_intruders import _allocator, _command

from heol_usv_ros.nodes.diagnostics import ERROR


def _spin(nodes, until, timeout: float = 2.0) -> bool:
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor()
    for n in nodes:
        executor.add_node(n)
    try:
        end = time.monotonic() + timeout
        while time.monotonic() < end and not until():
            executor.spin_once(timeout_sec=0.005)
        return until()
    finally:
        for n in nodes:
            executor.remove_node(n)


@pytest.mark.parametrize("reliable", [True, False])
def test_the_estop_topic_zeroes_the_propellers_at_once_and_latches(rclpy_args, reliable):  # noqa: F811
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Bool

    rclpy_args()
    node, left = _allocator()
    operator = rclpy.create_node("operator")
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE if reliable
                     else ReliabilityPolicy.BEST_EFFORT)
    pub = operator.create_publisher(Bool, "/estop", qos)
    try:
        for k in range(1, 6):
            _command(node, k, 80.0, seq=k)
        assert left[-1] > 0.0
        assert _spin([node, operator], lambda: pub.get_subscription_count() > 0)
        n = len(left)
        t0 = time.monotonic()
        pub.publish(Bool(data=True))
        assert _spin([node, operator], lambda: len(left) > n)
        took = time.monotonic() - t0
        assert left[-1] == 0.0 and took < 0.05, took  # zero thrust within 50 ms
        assert node.lifecycle_state == "inactive"
        for k in range(6, 11):  # the guidance goes on asking: zero all the same
            _command(node, k, 80.0, seq=k)
        assert set(left[n:]) == {0.0}
        level, message, _ = node._status()
        assert level == ERROR and "E-STOP by the estop topic" in message
        node.trigger_activate()  # a lifecycle manager: refused while latched
        assert node.lifecycle_state == "inactive"
        pub.publish(Bool(data=False))
        assert _spin([node, operator], lambda: not node.estop.latched)
        assert node.lifecycle_state == "inactive"  # cleared, not armed
        node.trigger_activate()
        assert node.lifecycle_state == "active"
        _command(node, 11, 80.0, seq=11)
        assert left[-1] > 0.0
    finally:
        operator.destroy_node()
        node.destroy_node()


def test_estop_service_disarms_the_guidance_and_arming_is_refused_until_cleared(rclpy_args):  # noqa: F811
    import rclpy
    from rclpy.parameter import Parameter
    from std_srvs.srv import SetBool

    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("armed:=true")
    node = GuidanceNode(HEOL)
    operator = rclpy.create_node("operator")
    zeros = []
    node._publish_zero = lambda: zeros.append(time.monotonic())  # what it sends at once
    node.estop._send_zero = node._publish_zero
    client = operator.create_client(SetBool, "/guidance/estop")
    try:
        assert node.health.armed
        assert _spin([node, operator], client.service_is_ready)
        future = client.call_async(SetBool.Request(data=True))
        assert _spin([node, operator], future.done)
        assert future.result().success and "latched" in future.result().message
        assert not node.health.armed and zeros
        refused = node.set_parameters([Parameter("armed", value=True)])[0]
        assert not refused.successful and "E-STOP by ~/estop" in refused.reason
        assert not node.health.armed
        level, message, _ = node.health._status()
        assert level == ERROR and message.startswith("E-STOP by ~/estop")
        future = client.call_async(SetBool.Request(data=False))
        assert _spin([node, operator], future.done)
        assert not node.health.armed  # cleared, not armed
        assert node.set_parameters([Parameter("armed", value=True)])[0].successful
        assert node.health.armed
    finally:
        operator.destroy_node()
        node.destroy_node()
