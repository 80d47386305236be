"""Managed lifecycle for the controller nodes, as ros2_control and Nav2 run theirs.

The nodes are `rclpy.lifecycle.LifecycleNode`s: `configure` (parameters are already
validated at start, so it always succeeds), `activate` = armed, `deactivate` = disarmed
(zero commands on every sample), `cleanup` forgets the estimator window. The state is the
one truth about arming: the `armed` parameter and the `~/arm` service request the same
transitions (arming an inactive node activates it, disarming an active one deactivates
it), and the parameter mirrors the state after any transition, whoever asked. At start a
node configures itself, and activates itself when it starts armed (`armed: true`, what
the scenario params files say), so a graph without a lifecycle manager runs as before.
A transition requested by an id that is invalid in the current state kills an rclpy node
(rclpy#1209): these nodes check the request first and refuse such a transition with a
log line (by id or by label, as Nav2's lifecycle manager sends them), the node lives.
"""

from __future__ import annotations

from collections.abc import Callable

from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter

from heol_usv_ros.nodes.estop import EStop
from heol_usv_ros.nodes.runtime import result

SUCCESS = TransitionCallbackReturn.SUCCESS


class ArmedLifecycle(LifecycleNode):
    """A lifecycle node whose `active` state is what arms it: the one truth.

    The `armed` parameter and `~/arm` request the transitions; the parameter then mirrors
    the state. Subclasses call `start_lifecycle(armed, on_armed_changed)` once their health
    is set up; `on_armed_changed(bool)` hears each entry into and exit from `active` (the
    state already changed). `lifecycle_state` is the label of the current primary state
    (unconfigured, inactive, active, finalized)."""

    lifecycle_state = "unconfigured"
    _on_armed_changed: Callable[[bool], None] | None = None
    #: the latched emergency stop (`enable_estop`), None for a node without one
    estop: EStop | None = None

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
    _from_parameter = False  # inside the on-set callback: rclpy forbids setting parameters

    def start_lifecycle(self, armed: bool, on_armed_changed: Callable[[bool], None] | None,
                        autostart: bool = True) -> None:
        """Configure (and activate when `armed`); with `autostart` false stay unconfigured,
        disarmed, until a manager moves the node (or `~/arm` does)."""
        self._on_armed_changed = on_armed_changed
        if not autostart:
            if armed and self.has_parameter("armed"):
                self.set_parameters([Parameter("armed", value=False)])  # what it is
            self.get_logger().info("autostart false: unconfigured, zero commands, until "
                                   "configured and activated")
            return
        self.trigger_configure()
        if armed:
            self.trigger_activate()

    def enable_estop(self, send_zero: Callable[[], None]) -> None:
        """The node's emergency stop (`nodes/estop.py`): `send_zero` publishes its zero
        command at once."""
        self.estop = EStop(self, self._leave_active, send_zero)

    def _leave_active(self) -> None:
        if self.lifecycle_state == "active":
            self.trigger_deactivate()

    def estopped(self) -> str | None:
        """The latched e-stop's ERROR line, or None."""
        return self.estop.reason if self.estop is not None and self.estop.latched else None

    def arming_refusal(self, params):
        """A SetParametersResult refusing `armed: true` while the e-stop is latched, or
        None."""
        if self.estopped() and any(p.name == "armed" and p.value for p in params):
            return result(False, self.estop.refusal())
        return None

    def follow_armed(self, armed: bool) -> None:
        """The `armed` parameter changed (parameter update or ~/arm): request the
        transitions to `active` (configuring an unconfigured node first) or out of it. A
        node already there does nothing (the parameter mirroring a transition)."""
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

    def _transition(self, to: str) -> TransitionCallbackReturn:
        was = self.lifecycle_state == "active"
        self.lifecycle_state = to
        now = to == "active"
        if now != was:
            if self._on_armed_changed is not None:
                self._on_armed_changed(now)
            if not self._from_parameter and self.has_parameter("armed"):
                # The parameter mirrors the state (its on-set callback finds the node
                # already there).
                self.set_parameters([Parameter("armed", value=now)])
        return SUCCESS

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("inactive")

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.estopped():
            self.get_logger().error(self.estop.refusal())
            return TransitionCallbackReturn.FAILURE
        super().on_activate(state)
        return self._transition("active")

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        super().on_deactivate(state)
        return self._transition("inactive")

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("unconfigured")

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        return self._transition("finalized")

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        self._transition("unconfigured")
        return SUCCESS
