"""Managed lifecycle of the controller nodes: transitions by label, inactive = zero
commands, and the arm service and parameter moving the same state machine."""

from __future__ import annotations

import pytest
from service_calls import call
from test_nodes import ContractVessel, _end, _start


def test_transitions_by_label_and_inactive_nodes_command_zero(ros_env, installed):
    import rclpy
    from lifecycle_msgs.srv import ChangeState, GetState
    from rclpy.executors import SingleThreadedExecutor
    from std_srvs.srv import SetBool

    procs = [_start(installed, name, ros_env, extra=["-p", "armed:=false"])
             for name in ("guidance", "autopilot")] + [_start(installed, "allocator", ros_env)]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy)
    try:
        ex = SingleThreadedExecutor()
        ex.add_node(vessel.node)

        def state(target: str) -> str:
            return call(vessel.node, ex, GetState, f"/{target}/get_state",
                        GetState.Request()).current_state.label

        def change(target: str, label: str) -> bool:
            req = ChangeState.Request()
            req.transition.label = label
            return call(vessel.node, ex, ChangeState, f"/{target}/change_state", req,
                        attempt_s=None).success

        for target in ("guidance", "autopilot", "allocator"):
            refused = ChangeState.Request()
            refused.transition.id = 99  # no such transition: refused, nothing moves
            # Answered (re-sent until it is), so the transitions below are not lost.
            call(vessel.node, ex, ChangeState, f"/{target}/change_state", refused)

        # Started disarmed: configured, inactive; the allocator (no `armed`) is active.
        assert state("guidance") == state("autopilot") == "inactive"
        assert state("allocator") == "active"
        vessel.run(ex, 0.5)
        assert vessel.surge_log and all(f == 0.0 for f in vessel.surge_log)
        assert change("guidance", "activate") and change("autopilot", "activate")
        assert state("guidance") == "active"
        vessel.surge_log.clear()
        vessel.run(ex, 1.0)
        assert any(abs(f) > 1e-3 for f in vessel.surge_log)
        assert change("guidance", "deactivate") and state("guidance") == "inactive"
        vessel.surge_log.clear()
        vessel.run(ex, 0.3)
        assert all(f == 0.0 for f in vessel.surge_log)
        # A transition that is not valid from here is refused, and the node lives on.
        assert not change("guidance", "deactivate")
        # The arm service drives the same state machine.
        res = call(vessel.node, ex, SetBool, "/guidance/arm", SetBool.Request(data=True))
        assert res.success and state("guidance") == "active"
        # The allocator deactivates too (its _publish then sends zero thrust).
        assert change("allocator", "deactivate") and state("allocator") == "inactive"
    finally:
        _end(rclpy, vessel, procs)


def _controller_node(which: str):
    """The guidance, autopilot or allocator node, in this process."""
    if which == "guidance":
        from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

        return GuidanceNode(HEOL)
    if which == "autopilot":
        from heol_usv_ros.nodes.autopilot import AutopilotNode

        return AutopilotNode()
    from heol_usv_ros.nodes.allocator import AllocatorNode

    return AllocatorNode()


@pytest.mark.parametrize("which", ["guidance", "autopilot", "allocator"])
def test_a_transition_not_available_is_refused_and_the_node_lives(ros_env, which):
    # rclpy#1209: ChangeState with an id invalid in the current state killed the node
    # (Nav2's lifecycle manager sends ids). Now: refused, and the valid ones still work.
    import rclpy
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState

    rclpy.init(args=["--ros-args", "-p", "armed:=true"] if which != "allocator" else [])
    try:
        node = _controller_node(which)
        assert node.lifecycle_state == "active"

        def ask(tid=0, label=""):  # what the ~/change_state service runs
            req = ChangeState.Request()
            req.transition.id, req.transition.label = tid, label
            return node.on_change_state(req, ChangeState.Response()).success

        assert not ask(Transition.TRANSITION_CONFIGURE)  # id 1 while active
        assert not ask(99)
        assert not ask(label="configure")
        assert node.lifecycle_state == "active"
        assert ask(Transition.TRANSITION_DEACTIVATE)  # by id, as Nav2 sends it
        assert node.lifecycle_state == "inactive"
        assert ask(label="activate") and node.lifecycle_state == "active"
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.parametrize("which", ["guidance", "autopilot", "allocator"])
def test_autostart_false_stays_unconfigured_until_a_manager_moves_it(ros_env, which):
    # Nav2's bringup with autostart false: the node waits unconfigured (zero commands, even
    # if its params file says armed), then configure and activate by id, as the lifecycle
    # manager sends them.
    import rclpy
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState

    args = ["--ros-args", "-p", "autostart:=false"]
    rclpy.init(args=args + (["-p", "armed:=true"] if which != "allocator" else []))
    try:
        node = _controller_node(which)
        assert node.lifecycle_state == "unconfigured"
        if which != "allocator":
            assert not node.health.armed and not node.get_parameter("armed").value

        def ask(tid):
            req = ChangeState.Request()
            req.transition.id = tid
            return node.on_change_state(req, ChangeState.Response()).success

        assert not ask(Transition.TRANSITION_ACTIVATE)  # not from unconfigured: refused
        assert ask(Transition.TRANSITION_CONFIGURE) and node.lifecycle_state == "inactive"
        assert ask(Transition.TRANSITION_ACTIVATE) and node.lifecycle_state == "active"
        if which != "allocator":
            assert node.health.armed
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.parametrize("which", ["guidance", "autopilot"])
def test_the_lifecycle_state_is_the_one_truth_about_arming(ros_env, which):
    # The parameter, ~/arm and ChangeState all move the lifecycle; the health reads it
    # (it keeps no arming flag of its own) and the parameter mirrors it, whoever asked.
    import rclpy
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState
    from rclpy.parameter import Parameter
    from std_srvs.srv import SetBool

    rclpy.init(args=["--ros-args", "-p", "armed:=false"])
    try:
        node = _controller_node(which)
        with pytest.raises(AttributeError):
            node.health.armed = True  # no second copy to keep in step

        def seen():
            return (node.lifecycle_state, node.health.armed,
                    node.get_parameter("armed").value)

        assert seen() == ("inactive", False, False)
        assert node.set_parameters([Parameter("armed", value=True)])[0].successful
        assert seen() == ("active", True, True)
        req = ChangeState.Request()
        req.transition.id = Transition.TRANSITION_DEACTIVATE
        assert node.on_change_state(req, ChangeState.Response()).success
        assert seen() == ("inactive", False, False)
        arm = node.health._on_arm
        assert arm(SetBool.Request(data=True), SetBool.Response()).success
        assert seen() == ("active", True, True)
        assert arm(SetBool.Request(data=False), SetBool.Response()).message == "disarmed"
        assert seen() == ("inactive", False, False)
        req.transition.id = Transition.TRANSITION_CLEANUP
        assert node.on_change_state(req, ChangeState.Response()).success
        assert seen() == ("unconfigured", False, False)
        # Arming an unconfigured node configures it first.
        assert node.set_parameters([Parameter("armed", value=True)])[0].successful
        assert seen() == ("active", True, True)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()


def test_the_lifecycle_services_answer_as_rclpys_own(ros_env):
    # The nodes serve the lifecycle services themselves (rclpy's public API only): their
    # answers, compared with a plain rclpy LifecycleNode's over the same services.
    import rclpy
    from lifecycle_msgs.msg import TransitionEvent
    from lifecycle_msgs.srv import (
        ChangeState,
        GetAvailableStates,
        GetAvailableTransitions,
        GetState,
    )
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import LifecycleNode

    rclpy.init(args=["--ros-args", "-p", "armed:=false"])
    try:
        ours, plain = _controller_node("autopilot"), LifecycleNode("plain_lifecycle")
        plain.trigger_configure()  # where `armed: false` leaves ours: inactive
        client = rclpy.create_node("asker")
        events: dict[str, list] = {}
        for node in ("autopilot", "plain_lifecycle"):
            client.create_subscription(
                TransitionEvent, f"/{node}/transition_event",
                lambda e, node=node: events.setdefault(node, []).append(
                    (e.transition.id, e.transition.label, e.start_state.label,
                     e.goal_state.label)), 10)
        ex = SingleThreadedExecutor()
        for n in (ours, plain, client):
            ex.add_node(n)

        def ask(node, srv, service, request=None):
            return call(client, ex, srv, f"/{node}/{service}", request or srv.Request())

        def transitions(node, service):
            return [(d.transition.id, d.transition.label, d.start_state.label,
                     d.goal_state.label)
                    for d in ask(node, GetAvailableTransitions, service).available_transitions]

        for service in ("get_transition_graph", "get_available_transitions"):
            assert transitions("autopilot", service) == transitions("plain_lifecycle",
                                                                    service), service
        assert len(transitions("autopilot", "get_transition_graph")) == 25
        states = [(s.id, s.label) for s in
                  ask("autopilot", GetAvailableStates, "get_available_states").available_states]
        assert states == [(s.id, s.label) for s in ask(
            "plain_lifecycle", GetAvailableStates, "get_available_states").available_states]
        req = ChangeState.Request()
        req.transition.label = "activate"
        for node in ("autopilot", "plain_lifecycle"):
            assert ask(node, ChangeState, "change_state", req).success
        for node in ("autopilot", "plain_lifecycle"):
            s = ask(node, GetState, "get_state").current_state
            assert (s.id, s.label) == (3, "active")
        assert transitions("autopilot", "get_available_transitions") == transitions(
            "plain_lifecycle", "get_available_transitions")
        # rcl's own ~/transition_event, the same for both.
        for _ in range(40):
            ex.spin_once(timeout_sec=0.05)
        assert events["autopilot"] and events["autopilot"] == events["plain_lifecycle"]
        for n in (ours, plain, client):
            n.destroy_node()
    finally:
        rclpy.try_shutdown()
