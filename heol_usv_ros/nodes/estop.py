"""The emergency stop of the nodes that command a vessel (guidance, autopilot, allocator):
latched zero until an operator clears it.

- `estop` (std_msgs/Bool, in the vessel's namespace; any reliability, so that a joystick's
  best-effort publisher is heard too): true stops, false clears. Publish it reliable and
  transient local (`ros2 topic pub --once -r 0 --qos-durability transient_local`), or
  repeatedly: a best-effort message can be lost.
- `~/estop` (std_srvs/SetBool) on each node: the same, for one node.

A stop deactivates the node at once (the lifecycle's `inactive`: zero commands on every
sample) and the node sends its zero then and there, not at the next sample; every
activation (`~/arm`, `armed: true`, a lifecycle manager) is refused while it is latched
(ERROR on /diagnostics, naming who stopped it and when). Clearing does not arm: the
operator arms again.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Bool
from std_srvs.srv import SetBool

from heol_usv_ros.contract import topics

#: Best effort, volatile: matches reliable and best-effort, volatile and latched publishers.
QOS_ESTOP = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE)


class EStop:
    """The latched stop of one node. `deactivate()` leaves `active` (if it is) and
    `send_zero()` publishes the node's zero command at once."""

    def __init__(self, node: Node, deactivate: Callable[[], None],
                 send_zero: Callable[[], None]):
        self.node, self._deactivate, self._send_zero = node, deactivate, send_zero
        self.latched = False
        self.reason = ""
        node.create_subscription(Bool, topics.ESTOP.name,
                                 lambda m: self.set(bool(m.data), "the estop topic"), QOS_ESTOP)
        node.create_service(SetBool, "~/estop", self._on_service)

    def set(self, stop: bool, by: str) -> None:
        """Stop (latched) or clear; a repeat of the state it is in changes nothing."""
        log = self.node.get_logger()
        if stop and not self.latched:
            self.latched = True
            self.reason = f"E-STOP by {by} at {time.strftime('%H:%M:%S')}: zero commands " \
                          "until cleared (estop false), then arm again"
            self._deactivate()
            self._send_zero()
            log.error(self.reason)
        elif stop:
            self._send_zero()
        elif self.latched:
            self.latched = False
            log.warn(f"E-STOP cleared by {by}: still disarmed, arm to command")

    def refusal(self) -> str | None:
        """Why an activation is refused now, or None."""
        return f"{self.reason}: activation refused" if self.latched else None

    def _on_service(self, request: SetBool.Request, response: SetBool.Response):
        self.set(bool(request.data), "~/estop")
        response.success = True
        response.message = "stopped, latched" if self.latched else "cleared (still disarmed)"
        return response
