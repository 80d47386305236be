"""Diagnostics that are quiet when all is well (issue 38): an armed guidance waiting for its
first mission is OK and says so, and keeps answering every odometry sample with a zero
surge force (so the allocator downstream never reads it as gone); a disarmed node names its
lifecycle state; times in messages are readable. In-process: callbacks fed directly."""

from __future__ import annotations

from datetime import UTC, datetime

from published import captured_guidance, decoded
from test_frozen_stamps import _odom, _reference, rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import OK, WARN
from heol_usv_ros.nodes.log import clock_text


def test_an_armed_guidance_without_a_mission_is_ok_and_answers_with_zero(rclpy_args):  # noqa: F811
    rclpy_args("use_sim_time:=false")
    surge = []
    with captured_guidance(surge.append) as node:
        assert node.health.armed
        t0 = node.get_clock().now().nanoseconds
        for k in range(30):
            node._on_odom(_odom(t0 + k * 10_000_000, 0.0, 0.0))
        assert len(surge) == 30 and {m.wrench.force.x for m in surge} == {0.0}
        level, message, _ = node.health._status()
        assert level == OK, message
        assert message.startswith("armed, idle: no mission yet"), message
        node._on_reference(_reference())
        for k in range(30, 60):
            node._on_odom(_odom(t0 + k * 10_000_000, 0.02 * k, 0.0))
        level, message, _ = node.health._status()
        assert "idle" not in message, message
        assert any(m.wrench.force.x != 0.0 for m in surge[30:])  # commanding now


def test_a_disarmed_node_names_its_lifecycle_state(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("use_sim_time:=false", "armed:=false")
    node = GuidanceNode(HEOL)
    try:
        node.pub_surge.publish = decoded(node.pub_surge, lambda m: None)
        node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
        node._on_odom(_odom(node.get_clock().now().nanoseconds, 0.0, 0.0))
        level, message, _ = node.health._status()
        assert level == WARN and message == f"disarmed ({node.lifecycle_state}): zero commands"
        assert node.lifecycle_state in ("inactive", "unconfigured")
    finally:
        node.destroy_node()


def test_clock_text_reads_as_a_time_of_day_or_a_simulation_time():
    t = 1798133836.62  # 2026-12-24, epoch seconds: the example
    day = datetime.fromtimestamp(t, UTC).strftime("%H:%M:%S")
    assert clock_text(t) == f"{day}.6 UTC" == "17:37:16.6 UTC"
    assert clock_text(12.34) == "t = 12.3 s"
    assert clock_text(0.0) == "t = 0.0 s"
