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
(rclpy#1209): these nodes serve the lifecycle services themselves, with rclpy's public API
only (`enable_communication_interface=False`, the `trigger_*` methods, lifecycle_msgs):
`~/change_state` checks the request first and refuses such a transition with a log line
(by id or by label, as Nav2's lifecycle manager sends them), the node lives;
`~/get_state`, `~/get_available_states`, `~/get_available_transitions` and
`~/get_transition_graph` answer as rclpy's own (the standard graph, `GRAPH`); rcl
publishes `~/transition_event` still.
"""

from __future__ import annotations

from collections.abc import Callable

from lifecycle_msgs.msg import State, TransitionDescription
from lifecycle_msgs.srv import ChangeState, GetAvailableStates, GetAvailableTransitions, GetState
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter

from heol_usv_ros.nodes.estop import EStop
from heol_usv_ros.nodes.runtime import result

SUCCESS = TransitionCallbackReturn.SUCCESS

#: The states of the standard lifecycle (lifecycle_msgs/State), id by label.
STATES = {"unknown": 0, "unconfigured": 1, "inactive": 2, "active": 3, "finalized": 4,
          "configuring": 10, "cleaningup": 11, "shuttingdown": 12, "activating": 13,
          "deactivating": 14, "errorprocessing": 15}
#: The transitions a request may ask: (id, label, from, through), then each one's outcomes
#: success, failure, error (ids 10 x the request's, + 0, 1, 2) to the states below.
REQUESTS = ((1, "configure", "unconfigured", "configuring"),
            (2, "cleanup", "inactive", "cleaningup"),
            (3, "activate", "inactive", "activating"),
            (4, "deactivate", "active", "deactivating"),
            (5, "shutdown", "unconfigured", "shuttingdown"),
            (6, "shutdown", "inactive", "shuttingdown"),
            (7, "shutdown", "active", "shuttingdown"))
_OUTCOMES = {"configuring": (10, "inactive", "unconfigured"),
             "cleaningup": (20, "unconfigured", "inactive"),
             "activating": (30, "active", "inactive"),
             "deactivating": (40, "inactive", "active"),
             "shuttingdown": (50, "finalized", "finalized"),
             "errorprocessing": (60, "unconfigured", "finalized")}


def _graph() -> tuple[tuple[int, str, str, str], ...]:
    """(id, label, start, goal) of every transition of the standard lifecycle, in rcl's
    order (each request, then its outcomes; error processing last)."""
    out = []

    def outcomes(through: str) -> list[tuple[int, str, str, str]]:
        base, success, failure = _OUTCOMES[through]
        error = "finalized" if through == "errorprocessing" else "errorprocessing"
        return [(base, "transition_success", through, success),
                (base + 1, "transition_failure", through, failure),
                (base + 2, "transition_error", through, error)]

    for tid, label, start, through in REQUESTS:
        out.append((tid, label, start, through))
        if tid <= 4 or tid == 7:
            out += outcomes(through)
    return tuple(out + outcomes("errorprocessing"))


#: The standard lifecycle graph, as `~/get_transition_graph` gives it.
GRAPH = _graph()


def _description(tid: int, label: str, start: str, goal: str) -> TransitionDescription:
    d = TransitionDescription()
    d.transition.id, d.transition.label = tid, label
    d.start_state.id, d.start_state.label = STATES[start], start
    d.goal_state.id, d.goal_state.label = STATES[goal], goal
    return d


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
        super().__init__(*args, enable_communication_interface=False, **kwargs)
        self.create_service(ChangeState, "~/change_state", self.on_change_state)
        self.create_service(GetState, "~/get_state", self._on_get_state)
        self.create_service(GetAvailableStates, "~/get_available_states",
                            self._on_get_available_states)
        self.create_service(GetAvailableTransitions, "~/get_available_transitions",
                            self._on_get_available_transitions)
        self.create_service(GetAvailableTransitions, "~/get_transition_graph",
                            self._on_get_transition_graph)

    def available_transitions(self) -> list[tuple[int, str, str, str]]:
        """(id, label, start, goal) of the transitions a request may ask now."""
        return [t for t in GRAPH if t[0] < 10 and t[2] == self.lifecycle_state]

    def on_change_state(self, request: ChangeState.Request,
                        response: ChangeState.Response) -> ChangeState.Response:
        """~/change_state: a transition (by id or label) not available from the current
        state is refused with a log line (rclpy's own service would raise and end the
        process); an available one runs through the public trigger methods."""
        available = self.available_transitions()
        label = request.transition.label
        match = [t for t in available if (t[1] == label if label else t[0] ==
                                          request.transition.id)]
        if not match:
            names = ", ".join(f"{t[1]} ({t[0]})" for t in available)
            self.get_logger().warn(f"lifecycle transition {label or request.transition.id!r} "
                                   f"is not available from {self.lifecycle_state} "
                                   f"(available: {names}): refused")
            response.success = False
            return response
        trigger = {"configure": self.trigger_configure, "cleanup": self.trigger_cleanup,
                   "activate": self.trigger_activate, "deactivate": self.trigger_deactivate,
                   "shutdown": self.trigger_shutdown}[match[0][1]]
        response.success = trigger() == SUCCESS
        return response

    def _on_get_state(self, request, response: GetState.Response) -> GetState.Response:
        response.current_state = State(id=STATES[self.lifecycle_state],
                                       label=self.lifecycle_state)
        return response

    def _on_get_available_states(self, request, response):
        response.available_states = [State(id=i, label=label) for label, i in STATES.items()]
        return response

    def _on_get_available_transitions(self, request, response):
        response.available_transitions = [_description(*t)
                                          for t in self.available_transitions()]
        return response

    def _on_get_transition_graph(self, request, response):
        response.available_transitions = [_description(*t) for t in GRAPH]
        return response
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
