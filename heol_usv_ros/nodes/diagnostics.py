"""/diagnostics (diagnostic_msgs/DiagnosticArray) at 1 Hz for any node of the package.

Each node gives a function returning (level, message, values); the level is one of OK,
WARN, ERROR. A change of level or message is also logged once, so a problem shows in the
console without a diagnostics viewer.
"""

from __future__ import annotations

from collections.abc import Callable

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from heol_usv_ros.contract import cdr

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
Status = tuple[bytes, str, dict[str, str]]
_LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}


def level_number(level: bytes | int) -> int:
    """A DiagnosticStatus level as a number (0 OK, 1 WARN, 2 ERROR, 3 STALE): rclpy hands
    the byte field as bytes, other readers (rosbags, a bag's typestore) as an int."""
    return level[0] if isinstance(level, bytes) else int(level)


def level_name(level: bytes | int) -> str:
    return _LEVEL_NAMES.get(bytes([level_number(level)]), str(level))


class DiagnosticsPublisher:
    """Publishes `status()` every `period_s` on a steady clock (so also before /clock)."""

    def __init__(self, node: Node, status: Callable[[], Status], period_s: float = 1.0):
        self.node = node
        self.status = status
        self.pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._last: tuple[bytes, str] | None = None
        self._name = node.get_fully_qualified_name()
        node.create_timer(period_s, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publish(self) -> None:
        level, message, values = self.status()
        if (level, message) != self._last:
            if self._last is not None or level != OK:
                # rclpy wants one severity per call site, hence three calls.
                log, text = self.node.get_logger(), f"diagnostics {level_name(level)}: {message}"
                if level == OK:
                    log.info(text)
                elif level == WARN:
                    log.warn(text)
                else:
                    log.error(text)
            self._last = (level, message)
        # The bytes, not a message object: rclpy converts one field by field (about 0.5 ms
        # for a report, on the thread that runs the control steps).
        self.pub.publish(cdr.diagnostic_array(
            self.node.get_clock().now().nanoseconds, level, self._name, message,
            "heol_usv_ros", values))
