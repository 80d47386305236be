"""Manual override through the allocator (issue 38): an operator's wrench or joystick (its
dead-man button held) takes the propellers at once, over the guidance; the guidance's
commands are ignored until the operator asks for automatic again; an operator gone quiet
for manual_timeout_s gets zero thrust, never the guidance back; the e-stop wins. The core
rule (control/manual.py) on its own, then the node, in process on the wall clock."""

from __future__ import annotations

import time

import pytest
from published import decoded
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.control.manual import AUTOMATIC, MANUAL, JoyMapping, ManualOverride, joy_wrench
from heol_usv_ros.model.thrusters import allocate
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN


def test_the_rule_manual_until_released_and_zero_once_the_operator_is_quiet():
    m = ManualOverride(0.5)
    assert m.state == AUTOMATIC and m.command(0.0) is None
    m.take(10.0, 120.0, -8.0)
    assert m.state == MANUAL and m.command(10.4) == (120.0, -8.0)
    assert m.command(10.6) == (0.0, 0.0) and m.dead(10.6)  # dead-man: zero, still manual
    m.take(11.0, 50.0, 0.0)
    assert m.command(11.1) == (50.0, 0.0)
    m.release()
    assert m.state == AUTOMATIC and m.command(11.2) is None
    m.hold()
    assert m.state == MANUAL and m.command(11.2) == (0.0, 0.0)  # asked, no command yet
    with pytest.raises(ValueError, match="manual_timeout_s"):
        ManualOverride(0.0)


def test_the_joystick_drives_only_with_its_dead_man_held():
    mapping = JoyMapping(surge_axis=1, yaw_axis=3, deadman_button=4)
    axes, held, free = [0.0, 0.5, 0.0, -0.25], [0, 0, 0, 0, 1], [0, 0, 0, 0, 0]
    assert joy_wrench(axes, free, mapping, 240.0, -130.0, 60.0) is None
    assert joy_wrench(axes, held, mapping, 240.0, -130.0, 60.0) == (120.0, -15.0)
    astern = [0.0, -1.0, 0.0, 1.0]
    assert joy_wrench(astern, held, mapping, 240.0, -130.0, 60.0) == (-130.0, 60.0)
    assert joy_wrench([0.0, 2.0, 0.0, 0.0], held, mapping, 240.0, -130.0, 60.0) == (240.0,
                                                                                     0.0)
    assert joy_wrench([0.0, 1.0], held, mapping, 240.0, -130.0, 60.0) is None  # no axis 3
    assert joy_wrench([0.0, float("nan"), 0.0, 0.0], held, mapping, 1.0, -1.0, 1.0) is None


def _wrench(ns: int, force: float, torque: float):
    from geometry_msgs.msg import WrenchStamped

    msg = WrenchStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    msg.wrench.force.x, msg.wrench.torque.z = force, torque
    return msg


def test_the_allocator_gives_the_boat_to_the_operator_and_back_only_on_request(
        rclpy_args):  # noqa: F811
    from sensor_msgs.msg import Joy
    from std_srvs.srv import SetBool

    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args("manual_timeout_s:=0.3")
    node = AllocatorNode()
    try:
        out = []
        node.pub_left.publish = decoded(node.pub_left, lambda m: out.append(("L", m.data)))
        node.pub_right.publish = decoded(node.pub_right, lambda m: out.append(("R", m.data)))
        node.pub_command.publish = decoded(node.pub_command, lambda m: None)
        node.authority.allowed = lambda topic: True  # one publisher: no graph here
        node.authority.single_writer = lambda topic: True
        th = node.thrusters

        def last() -> tuple[float, float]:
            left = next(v for k, v in reversed(out) if k == "L")
            right = next(v for k, v in reversed(out) if k == "R")
            return left, right

        def guidance(k: int, surge: float = 100.0, yaw: float = 5.0) -> None:
            ns = node.get_clock().now().nanoseconds + k
            node._on_command("surge", _wrench(ns, surge, 0.0), surge)
            node._on_command("yaw", _wrench(ns, 0.0, yaw), yaw)

        guidance(0)
        assert last() == allocate(100.0, 5.0, th)  # automatic
        node._on_manual(-40.0, 12.0)  # the operator's wrench: at once, the same callback
        assert last() == allocate(-40.0, 12.0, th)
        guidance(1)
        assert last() == allocate(-40.0, 12.0, th)  # the guidance is ignored
        level, message, values = node._status()
        assert level == WARN and message.startswith("manual: the operator drives"), message
        assert values["mode"] == "manual"
        # The dead-man: quiet for over 0.3 s -> zero thrust (the 50 ms watch), ERROR.
        time.sleep(0.35)
        node._watch()
        assert last() == (0.0, 0.0)
        guidance(2)
        assert last() == (0.0, 0.0)  # still not the guidance's
        level, message, _ = node._status()
        assert level == ERROR and "dead-man" in message, message
        # The joystick: nothing while its dead-man button is free, the boat once held.
        joy = Joy()
        joy.axes, joy.buttons = [0.0, 0.5, 0.0, -0.5], [0, 0, 0, 0, 0]
        node._on_joy(joy)
        assert last() == (0.0, 0.0)
        joy.buttons = [0, 0, 0, 0, 1]
        node._on_joy(joy)
        assert last() == allocate(0.5 * th.surge_force_max, -0.5 * th.yaw_moment_max, th)
        # Back to automatic, on request only.
        response = node._on_manual_service(SetBool.Request(data=False), SetBool.Response())
        assert response.success
        guidance(3, 80.0, -3.0)
        assert last() == allocate(80.0, -3.0, th)
        assert node._status()[0] == OK
        # The e-stop wins: no manual command is taken while it holds.
        node.estop.set(True, "test")
        n = len(out)
        node._on_manual(100.0, 0.0)
        assert all(v == 0.0 for _k, v in out[n:])
        refused = node._on_manual_service(SetBool.Request(data=True), SetBool.Response())
        assert not refused.success and "refused" in refused.message
    finally:
        node.destroy_node()
