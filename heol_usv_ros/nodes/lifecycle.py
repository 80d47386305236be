"""Managed lifecycle for the controller nodes, as ros2_control and Nav2 run theirs.

The nodes are `rclpy.lifecycle.LifecycleNode`s: `configure` (parameters are already
validated at start, so it always succeeds), `activate` = armed, `deactivate` = disarmed
(zero commands on every sample), `cleanup` forgets the estimator window. At start a node
configures itself, and activates itself when it starts armed (`armed: true`, what the
scenario params files say), so a graph without a lifecycle manager runs as before. The
`armed` parameter and the `~/arm` service drive the same transitions: arming an inactive
node activates it, disarming an active one deactivates it. Request transitions by label
(`activate`, `deactivate`): a transition requested by an id that is invalid in the
current state kills an rclpy node (rclpy#1209): these nodes check the request first and
refuse such a transition with a log line (by id or by label, as Nav2's lifecycle manager
sends them), the node lives.
"""

from __future__ import annotations

from collections.abc import Callable

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter

SUCCESS = TransitionCallbackReturn.SUCCESS


class ArmedLifecycle(LifecycleNode):
    """A lifecycle node whose `active` state is its `armed` parameter.

    Subclasses call `start_lifecycle(armed, set_armed)` once their health is set up;
    `set_armed(bool)` arms or disarms the node's commands. `lifecycle_state` is the label of
    the current primary state (unconfigured, inactive, active, finalized)."""

    lifecycle_state = "unconfigured"
    _set_armed: Callable[[bool], None] | None = None

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        service = self._service_change_state
        self._rclpy_change_state = service.callback
        service.callback = self._change_state_checked

    def _change_state_checked(self, request, response):
        """~/change_state: a transition (by id or label) not available from the current
        state is refused here; rclpy would raise in the service and end the process."""
        available = {t[0]: t[1] for t in self._state_machine.available_transitions}
        wanted = request.transition.label or request.transition.id
        ok = (wanted in available.values()) if request.transition.label \
            else (wanted in available)
        if not ok:
            names = ", ".join(f"{label} ({tid})" for tid, label in available.items())
            self.get_logger().warn(f"lifecycle transition {wanted!r} is not available from "
                                   f"{self.lifecycle_state} (available: {names}): refused")
            response.success = False
            return response
        return self._rclpy_change_state(request, response)
    _in_transition = False
    _from_parameter = False  # inside the on-set callback: rclpy forbids setting parameters

    def start_lifecycle(self, armed: bool, set_armed: Callable[[bool], None] | None,
                        autostart: bool = True) -> None:
        """Configure (and activate when armed); with `autostart` false stay unconfigured,
        disarmed, until a manager moves the node (or `~/arm` does)."""
        self._set_armed = set_armed
        if not autostart:
            if armed and set_armed is not None:
                set_armed(False)
                self.set_parameters([Parameter("armed", value=False)])
            self.get_logger().info("autostart false: unconfigured, zero commands, until "
                                   "configured and activated")
            return
        self.trigger_configure()
        if armed:
            self.trigger_activate()

    def follow_armed(self, armed: bool) -> None:
        """The `armed` parameter changed (parameter update or ~/arm): move the lifecycle to
        match (arming an unconfigured node configures it first)."""
        if self._in_transition:
            return
        self._from_parameter = True
        try:
            if armed and self.lifecycle_state == "unconfigured":
                self.trigger_configure()
            if armed and self.lifecycle_state == "inactive":
                self.trigger_activate()
            elif not armed and self.lifecycle_state == "active":
                self.trigger_deactivate()
        finally:
            self._from_parameter = False

    def _transition(self, armed: bool | None, to: str) -> TransitionCallbackReturn:
        self._in_transition = True
        try:
            if armed is not None and self._set_armed is not None:
                self._set_armed(armed)
                if not self._from_parameter:
                    # The parameter says what the node does (its on-set callback re-arms
                    # as a no-op).
                    self.set_parameters([Parameter("armed", value=armed)])
        finally:
            self._in_transition = False
        self.lifecycle_state = to
        return SUCCESS

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition(None, "inactive")

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        super().on_activate(state)
        return self._transition(True, "active")

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        super().on_deactivate(state)
        return self._transition(False, "inactive")

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition(False, "unconfigured")

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition(False, "finalized")

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._transition(False, "unconfigured")
        return SUCCESS
