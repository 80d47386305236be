"""/diagnostics names the limit that holds the controller (issue 19, item 4): the surge
force at surge_force_max, a propeller at its thrust limit; psi* beyond the heading loop's
reach is a share in the values, not a WARN (issue 38). In-process: callbacks fed
directly, publishers captured."""

from __future__ import annotations

import math

from published import decoded
from test_frozen_stamps import _odom, _reference, rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import OK, WARN


def _guidance_bow_astern(rclpy_args, y: float, *params: str,  # noqa: F811
                         under_way: bool = False):
    """A guidance node fed 40 samples 0.01 s apart, y [m] off S1's line, the bow pointing
    the other way (ψ = π); its publishers captured. The reference has ended (held at its
    end) unless `under_way` (then it starts at the first sample)."""
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("use_sim_time:=false", *params)
    node = GuidanceNode(HEOL)
    node.pub_surge.publish = decoded(node.pub_surge, lambda m: None)
    node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
    t0 = node.get_clock().now().nanoseconds
    ref = _reference()
    if under_way:
        ref.header.stamp.sec, ref.header.stamp.nanosec = divmod(t0, 10**9)
    node._on_reference(ref)
    for k in range(40):
        msg = _odom(t0 + k * 10_000_000, 0.02 * k, y)
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = 1.0, 0.0  # ψ = π
        node._on_odom(msg)
    return node


def test_guidance_names_the_surge_limit_and_the_heading_reach(rclpy_args):  # noqa: F811
    # 3 m off the line, the bow pointing the other way: the turn needed is beyond a reach
    # of 0.1 rad, and the force it asks beyond 5 N.
    node = _guidance_bow_astern(rclpy_args, 3.0, "surge_force_max:=5.0",
                                "surge_force_min:=-2.0", "heading_reach_rad:=0.1")
    try:
        problems = node._blind()
        assert any("surge force at its limit (surge_force_max 5 N, surge_force_min -2 N)" in p
                   for p in problems), problems
        # psi* beyond heading_reach_rad is the estimator's boundary, not a limit held:
        # reported as a share, not a problem (issue 38: diagnostics that do not cry wolf).
        assert not any("reach" in p for p in problems), problems
        assert node._diagnostic_values()["beyond_reach_pct"] == "100"
        assert not any("limit" in p for p in node._blind())  # counts restart
        assert node._diagnostic_values()["beyond_reach_pct"] == "0"
    finally:
        node.destroy_node()


def test_guidance_names_the_astern_rule_not_surge_force_min(rclpy_args):  # noqa: F811
    # The bow pointing the other way on a reference under way: q is aft of the bow and the
    # astern rule holds the surge force at 0 N, not surge_force_min (-50 N).
    node = _guidance_bow_astern(rclpy_args, 0.0, "surge_force_min:=-50.0",
                                "astern_below_mps:=0.05", under_way=True)
    try:
        problems = node._blind()
        assert any("surge force held at 0 N instead of astern (astern_below_mps 0.05 m/s"
                   in p for p in problems), problems
        assert not any("surge_force_min" in p for p in problems), problems
    finally:
        node.destroy_node()


def test_guidance_names_a_heading_lead_held_at_its_bound(rclpy_args):  # noqa: F811
    # A circle turning at 0.5 rad/s with heading_lead_s 5 s: a lead of 2.5 rad, held at
    # LEAD_MAX_RAD every sample.
    from heol_usv_ros.control.reference import reference_from_dict, sample_reference
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode
    from heol_usv_ros.nodes.reference_msgs import trajectory_msg

    rclpy_args("use_sim_time:=false", "heading_lead_s:=5.0")
    node = GuidanceNode(HEOL)
    try:
        node.pub_surge.publish = decoded(node.pub_surge, lambda m: None)
        node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
        t0 = node.get_clock().now().nanoseconds
        circle = reference_from_dict({"type": "circle", "centre": [0.0, 0.0], "radius": 5.0,
                                      "omega": 0.5, "phase": 0.0})
        node._on_reference(trajectory_msg(sample_reference(circle, 40.0, 0.1, t0 * 1e-9)))
        for k in range(40):
            t = 0.01 * k
            msg = _odom(t0 + k * 10_000_000, 5.0 * math.cos(0.5 * t), 5.0 * math.sin(0.5 * t))
            node._on_odom(msg)
        problems = node._blind()
        assert any("heading lead held at its bound (0.785 rad) in" in p for p in problems), \
            problems
    finally:
        node.destroy_node()


def test_allocator_warns_while_a_propeller_sits_at_its_thrust_limit(rclpy_args):  # noqa: F811
    from geometry_msgs.msg import WrenchStamped

    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args()
    node = AllocatorNode()
    try:
        node.pub_left.publish = decoded(node.pub_left, lambda m: None)
        node.pub_right.publish = decoded(node.pub_right, lambda m: None)
        node.authority.allowed = lambda topic: True  # one publisher: no graph here
        th = node.thrusters

        t0 = node.get_clock().now().nanoseconds - 200_000_000  # around the clock's now

        def command(k: int, surge: float) -> None:
            msg = WrenchStamped()
            ns = t0 + k * 10_000_000
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
            node._on_command("surge", msg, surge)
            node._on_command("yaw", msg, 0.0)

        for k in range(20):
            command(k, 10.0 * th.thrust_max_n)  # twice what both propellers give
        level, message, _ = node._status()
        assert level == WARN and "a propeller at its thrust limit" in message, message
        assert f"thrust_max_n {th.thrust_max_n:g} N" in message
        for k in range(20, 40):
            command(k, 0.1 * th.thrust_max_n)
        assert node._status()[0] == OK
        assert math.isfinite(th.thrust_max_n)
    finally:
        node.destroy_node()


def test_guidance_names_f_hat_held_while_the_bow_is_far_from_psi_ref(rclpy_args):  # noqa: F811
    # The bow the other way (ψ = π) with ψ* about 0: further than hold_beyond_rad 1 rad,
    # so once the window is live F̂ is held, and /diagnostics says so (never OK then).
    node = _guidance_bow_astern(rclpy_args, 0.5, "hold_beyond_rad:=1.0")
    try:
        assert node._last_cmd.fhat_held
        level, message, _ = node.health._status()  # what /diagnostics publishes
        assert level == WARN, message
        assert "F_hat held (the heading more than hold_beyond_rad 1 rad from psi*) in" in message
    finally:
        node.destroy_node()
