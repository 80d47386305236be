"""Command stamps checked against the receiver's own clock.

Every command carries the stamp of the odometry it answers. A receiver that orders
commands by stamp (the allocator's pairing, a vessel's "latest") is held by one stamped
far ahead: each later command looks older and is dropped, until the clock reaches that
stamp. So a command stamped further ahead of the receiver's clock than `max_cmd_lead_s`,
or older than the receiver's command timeout, is refused where it enters: it changes no
state, the commands before it stand, and the next good one is taken.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rclpy.node import Node

from heol_usv_ros.contract.messages import command_stamp_problem
from heol_usv_ros.nodes.log import throttled


class CommandStampGate:
    """Refuses commands stamped too far ahead of, or too long before, `now_ns()` (the
    node's clock by default: simulated time under use_sim_time)."""

    #: [s] how long a refusal stays on /diagnostics (ERROR)
    REPORT_S = 2.0

    def __init__(self, node: Node, timeout_s: float, max_lead_s: float,
                 now_ns: Callable[[], int] | None = None,
                 timeout_name: str = "cmd_timeout_s"):
        self.logger = node.get_logger()
        self._now_ns = now_ns or (lambda: node.get_clock().now().nanoseconds)
        self.timeout_s = timeout_s
        self.max_lead_s = max_lead_s
        self.timeout_name = timeout_name
        self.refused = 0
        self._last: tuple[float, str] | None = None  # (monotonic time, the refusal's line)

    def refusal(self, topic: str, ns: int) -> str | None:
        """Why the command of `topic` stamped ns [ns] is refused (logged, counted), or
        None to take it."""
        problem = command_stamp_problem(ns * 1e-9, self._now_ns() * 1e-9, self.timeout_s,
                                        self.max_lead_s, timeout_name=self.timeout_name)
        if problem is None:
            return None
        self.refused += 1
        line = f"{topic}: {problem}: refused"
        self._last = (time.monotonic(), line)
        throttled(self.logger, "error", line, 1.0)
        return problem

    def problems(self) -> list[str]:
        """The last refusal, for REPORT_S after it (an ERROR line for /diagnostics)."""
        last = self._last
        if last is None or time.monotonic() - last[0] >= self.REPORT_S:
            return []
        return [f"{last[1]} ({self.refused} refused so far)"]
