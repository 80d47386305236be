"""`vessel_status` node: one /diagnostics status for the vessel of its namespace (issue 38),
`<namespace>/vessel`, from the statuses its nodes publish (`contract/vessel_summary.py`):
the worst level, each node not OK named with its own message, a node silent for
`stale_s` counted as ERROR. What an operator watches on the boat; the nodes' own statuses
stay for the detail."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node

from heol_usv_ros.contract import parameters
from heol_usv_ros.contract.vessel_summary import Report, summary
from heol_usv_ros.nodes.diagnostics import (
    ERROR,
    OK,
    WARN,
    DiagnosticsPublisher,
    Status,
    level_number,
)
from heol_usv_ros.nodes.runtime import NODE_OPTIONS, declare_all, run_node

_BACK = {0: OK, 1: WARN, 2: ERROR}


class VesselStatusNode(Node):
    def __init__(self) -> None:
        super().__init__("vessel_status", **NODE_OPTIONS)
        v = declare_all(self, parameters.VESSEL_STATUS)
        self.stale_s = v["stale_s"]
        ns = self.get_namespace().rstrip("/")
        #: the statuses of this vessel's nodes: names under its namespace (all but its own
        #: at the root namespace, where every node is the vessel's)
        self.prefix = ns + "/"
        self.own = self.get_fully_qualified_name()
        self.reports: dict[str, Report] = {}
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)
        self.diagnostics = DiagnosticsPublisher(self, self._status)

    def mine(self, name: str) -> bool:
        return (name.startswith(self.prefix) and name != self.own
                and "/" not in name[len(self.prefix):])

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        for s in msg.status:
            if self.mine(s.name):
                # STALE (3) and anything unknown count as ERROR
                level = level_number(s.level)
                self.reports[s.name] = Report(level if level in _BACK else 2, s.message, now)

    def _status(self) -> Status:
        level, message, values = summary(self.reports, time.monotonic(), self.stale_s)
        return _BACK[level], message, values


def main(args: list[str] | None = None) -> int:
    return run_node(VesselStatusNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
