"""The parameter lock (issue 36, item 4): one SetParameters call [armed: false,
odom_timeout_s: 60, max_odom_age_s: 3600, armed: true] was accepted whole (rclpy applies
a call's parameters one at a time): the node armed again with a 60 s odometry timeout.
Now a call that touches armed and a safety-critical parameter is refused whole, through
the real service; normalised_wrench's scale and timeout are locked while it commands."""

from __future__ import annotations

import time

from published import decoded
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture


def _call(node, client_node, service: str, params):
    from rcl_interfaces.srv import SetParameters
    from rclpy.executors import SingleThreadedExecutor

    client = client_node.create_client(SetParameters, service)
    executor = SingleThreadedExecutor()
    for n in (node, client_node):
        executor.add_node(n)
    try:
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(SetParameters.Request(
            parameters=[p.to_parameter_msg() for p in params]))
        executor.spin_until_future_complete(future, timeout_sec=10.0)
        return future.result().results
    finally:
        for n in (node, client_node):
            executor.remove_node(n)


def test_one_call_that_disarms_loosens_and_re_arms_is_refused_whole(rclpy_args):  # noqa: F811
    import rclpy
    from rclpy.parameter import Parameter

    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("armed:=true")
    node = GuidanceNode(HEOL)
    operator = rclpy.create_node("operator")
    try:
        assert node.health.armed
        results = _call(node, operator, "/guidance/set_parameters", [
            Parameter("armed", value=False), Parameter("odom_timeout_s", value=60.0),
            Parameter("max_odom_age_s", value=3600.0), Parameter("armed", value=True)])
        assert len(results) == 4 and not any(r.successful for r in results)
        assert "same call as armed" in results[0].reason
        assert node.health.armed and node.get_parameter("odom_timeout_s").value == 0.5
        assert node.get_parameter("max_odom_age_s").value == 1.0
        # The three calls one by one, as the reason says: accepted.
        for params in ([Parameter("armed", value=False)],
                       [Parameter("odom_timeout_s", value=2.0)],
                       [Parameter("armed", value=True)]):
            assert all(r.successful for r in _call(node, operator,
                                                   "/guidance/set_parameters", params))
        assert node.health.armed and node.get_parameter("odom_timeout_s").value == 2.0
    finally:
        operator.destroy_node()
        node.destroy_node()


def test_normalised_wrench_locks_its_scale_and_timeout_while_commanding(rclpy_args):  # noqa: F811
    from rclpy.parameter import Parameter
    from test_command_stamps import _feed_pair, _now

    from heol_usv_ros.nodes.normalised_wrench import NormalisedWrenchNode

    rclpy_args("use_sim_time:=false")
    node = NormalisedWrenchNode()
    out: list[float] = []
    node.pub.publish = decoded(node.pub, lambda m: out.append(m.wrench.force.x))
    try:
        _feed_pair(node, _now(node), 77.6, 0.0, [0])
        assert out and node.commanding()
        for name, value in (("surge_force_max", 1e-6), ("cmd_timeout_s", 60.0),
                            ("yaw_moment_max", 1e-6)):
            refused = node.set_parameters([Parameter(name, value=value)])[0]
            assert not refused.successful and "not changed while commanding" in refused.reason
        _feed_pair(node, _now(node), 77.6, 0.0, [1])
        assert out[-1] == out[0] < 1.0  # 77.6 N still on the 200 N scale
        node._published_at = time.monotonic() - 10.0  # idle: a new scale is taken
        assert node.set_parameters([Parameter("surge_force_max", value=100.0)])[0].successful
    finally:
        node.destroy_node()
