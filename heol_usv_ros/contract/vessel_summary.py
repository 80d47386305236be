"""One status per vessel (issue 38): what an operator reads instead of every node's
/diagnostics. The vessel's level is its worst node's; a node that stopped reporting for
`stale_s` counts as ERROR; the message names each node not OK with its own message, else
says all is well. ROS-free: the `vessel_status` node feeds it what it hears."""

from __future__ import annotations

from dataclasses import dataclass

OK, WARN, ERROR = 0, 1, 2
_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR"}


@dataclass(frozen=True)
class Report:
    """A node's last /diagnostics status: level (0 OK, 1 WARN, 2 ERROR), message, when it
    came [s, the receiver's monotonic clock]."""

    level: int
    message: str
    t_s: float


def summary(reports: dict[str, Report], now_s: float, stale_s: float = 3.0
            ) -> tuple[int, str, dict[str, str]]:
    """(level, message, values) of the vessel from its nodes' reports (fully qualified
    node name -> Report). No report at all: WARN, waiting."""
    if not reports:
        return WARN, "waiting for the vessel's nodes' /diagnostics", {}
    levels: dict[str, tuple[int, str]] = {}
    for name, r in sorted(reports.items()):
        if now_s - r.t_s > stale_s:
            levels[name] = (ERROR, f"no report for {now_s - r.t_s:.0f} s (node down?)")
        else:
            levels[name] = (min(max(r.level, OK), ERROR), r.message)
    worst = max(level for level, _ in levels.values())
    values = {name.rsplit("/", 1)[-1]: _NAMES[level] for name, (level, _) in levels.items()}
    if worst == OK:
        return OK, f"all {len(levels)} nodes OK", values
    parts = [f"{name.rsplit('/', 1)[-1]} {_NAMES[level]}: {message}"
             for name, (level, message) in sorted(levels.items(), key=lambda kv: -kv[1][0])
             if level != OK]
    return worst, "; ".join(parts), values
