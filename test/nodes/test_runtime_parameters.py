"""Parameters a node reads as it goes take effect when set at runtime (`ros2 param set`),
and values outside their descriptor's range are refused."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from published import decoded


@pytest.fixture
def rclpy_ctx(ros_env):
    import rclpy

    rclpy.init(args=[])
    yield rclpy
    rclpy.try_shutdown()


def _set(node, **values):
    from rclpy.parameter import Parameter

    return node.set_parameters([Parameter(k, value=v) for k, v in values.items()])


def test_normalised_wrench_scales_and_times_out_with_the_values_set_at_runtime(rclpy_ctx):
    from geometry_msgs.msg import WrenchStamped

    from heol_usv_ros.nodes.normalised_wrench import NormalisedWrenchNode

    node = NormalisedWrenchNode()
    try:
        out = []
        node.pub.publish = decoded(node.pub, out.append)
        assert all(r.successful for r in _set(node, surge_force_max=100.0,
                                              yaw_moment_max=25.0, cmd_timeout_s=2.0))
        assert node.pair.timeout_s == 2.0
        msg = WrenchStamped()
        msg.header.stamp = node.get_clock().now().to_msg()
        node._on_command("surge", msg, 50.0)
        node._on_command("yaw", msg, -5.0)
        assert (out[-1].wrench.force.x, out[-1].wrench.torque.z) == (0.5, -0.2)
        refused = _set(node, surge_force_max=-1.0)[0]
        assert not refused.successful and node.values["surge_force_max"] == 100.0
    finally:
        node.destroy_node()


def test_viewer_reads_its_periods_and_arrow_scale_as_set_at_runtime(rclpy_ctx):
    from heol_usv_ros.nodes.viewer import ViewerNode

    node = ViewerNode()
    try:
        assert all(r.successful for r in _set(node, track_period_s=1.5, markers_period_s=0.5,
                                              fhat_scale=4.0))
        assert (node.values["track_period_s"], node.values["markers_period_s"],
                node.values["fhat_scale"]) == (1.5, 0.5, 4.0)
        assert not _set(node, track_length=10)[0].successful  # read-only
    finally:
        node.destroy_node()


def test_autopilot_diagnostics_warn_while_the_heading_loop_works_at_its_limits(ros_env):
    # Never OK while the heading error is clipped or the yaw moment saturated in more than
    # 5 % of the steps since the last report.
    import rclpy
    from geometry_msgs.msg import QuaternionStamped
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.autopilot import AutopilotNode

    # Simulated time without a /clock: the stamps 0..29 s are not judged against a clock.
    rclpy.init(args=["--ros-args", "-p", "armed:=true", "-p", "heading_error_max:=0.2",
                     "-p", "yaw_moment_max:=0.5", "-p", "use_sim_time:=true"])
    node = AutopilotNode()
    try:
        node.pub.publish = decoded(node.pub, lambda msg: None)

        def sample(k: float, psi_ref: float) -> None:
            odom, heading = Odometry(), QuaternionStamped()
            ns = round(k * 1e9)
            odom.header.stamp.sec = heading.header.stamp.sec = ns // 10**9
            odom.header.stamp.nanosec = heading.header.stamp.nanosec = ns % 10**9
            odom.header.frame_id = "odom"
            odom.pose.pose.orientation.w = 1.0  # ψ = 0
            heading.quaternion.z = math.sin(psi_ref / 2)
            heading.quaternion.w = math.cos(psi_ref / 2)
            node._on_odom(odom)
            node._on_heading(heading)

        def problems() -> list[str]:  # no vessel driver subscribes here: that WARN aside
            return [p for p in node._problems() if not p.startswith("nobody subscribes")]

        for k in range(10):
            sample(k, 0.01)  # within the heading bound; k_psi 100 × 0.01 = 1 N·m > 0.5
        assert problems() == ["yaw moment at its limit (yaw_moment_max 0.5 N.m) in 100 % of "
                              "the steps"]
        for k in range(10, 20):
            sample(k, 1.0)
        bound = node.core.params.heading_error_max
        assert (f"heading error beyond heading_error_max ({bound:.3g} rad) in 100 % of the "
                "steps") in problems()
        node.core.set_params(replace(node.core.params, yaw_moment_max=1e3,
                                     heading_error_max=2.0))
        for k in range(20, 30):
            sample(k, 0.5)
        assert problems() == []
        # A PID whose integral stops at its bound (0.5 rad off for 5 s, bound 0.1 rad.s).
        node.core.set_params(replace(node.core.params, type="pid", k_i=2.0,
                                     integral_limit=0.1))
        for j in range(10):
            sample(30 + 0.5 * j, 0.5)
        assert problems() == ["heading integral held at integral_limit (0.1 rad.s) in 90 % "
                              "of the steps"]
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def test_safety_critical_parameters_are_not_changed_while_commanding(ros_env):
    # Reproduction: set_parameters from any node took the simulator's cmd_timeout_s to
    # 3600 s; the same for the controllers' limits and timeouts while armed.
    import rclpy

    from heol_usv_ros.nodes.allocator import AllocatorNode
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy.init(args=["--ros-args", "-p", "armed:=true"])
    try:
        guidance = GuidanceNode(HEOL)
        r = _set(guidance, odom_timeout_s=30.0)[0]
        assert not r.successful and "safety-critical" in r.reason
        assert not _set(guidance, surge_force_max=1e6)[0].successful
        assert _set(guidance, Kp=1.5)[0].successful  # a gain is not a limit
        assert _set(guidance, armed=False)[0].successful
        assert _set(guidance, odom_timeout_s=1.0)[0].successful  # disarmed: allowed
        guidance.destroy_node()
        rclpy.try_shutdown()
        rclpy.init(args=[])
        allocator = AllocatorNode()
        r = _set(allocator, cmd_timeout_s=30.0)[0]
        assert not r.successful and "cmd_timeout_s" in r.reason
        allocator.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_the_simulators_command_timeout_is_not_set_from_outside(ros_env):
    # Reproduction: `set_parameters` from any node set the simulator's cmd_timeout_s to
    # 3600 s; then a dead allocator's last thrust was applied for 6 s. The simulated
    # vessel, like a driver, keeps the timeout it started with.
    import rclpy

    from sim_node.node import SimNode

    rclpy.init(args=["--ros-args", "-p", "scenario:=s2_otter_circle"])
    try:
        node = SimNode()
        r = _set(node, cmd_timeout_s=3600.0)[0]
        assert not r.successful and "cmd_timeout_s" in r.reason, r.reason
        assert node.values["cmd_timeout_s"] == 0.5
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
