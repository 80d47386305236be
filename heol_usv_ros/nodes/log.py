"""Throttled log lines that cost nothing while they are held back.

rclpy's own `throttle_duration_sec` finds the caller's source line with `inspect` on every
call, held back or not: 0.4 ms a call, and 50 ms the first time in a process (inspect maps
every loaded module to its file). A warning about a late tick, called on every late tick,
then makes the next tick late. This throttle keys on the caller's code object and line,
and calls the logger only when the line is written.
"""

from __future__ import annotations

import sys
import time
from typing import Any

_last: dict[tuple[str, object, int], float] = {}


def throttled(logger: Any, level: str, message: str, period_s: float) -> bool:
    """`logger.<level>(message)` at most once every period_s [s] (monotonic clock) per
    logger and call site; True if the line was written."""
    caller = sys._getframe(1)
    key = (logger.name, caller.f_code, caller.f_lineno)
    now = time.monotonic()
    last = _last.get(key)
    if last is not None and now - last < period_s:
        return False
    _last[key] = now
    # One call line per severity: rclpy keys each call site's context on the line that
    # called it, and refuses a second severity from the same line.
    if level == "error":
        logger.error(message)
    elif level == "warn":
        logger.warn(message)
    elif level == "info":
        logger.info(message)
    else:
        raise ValueError(f"log level {level!r}: error, warn or info")
    return True


#: [s] stamps above this are the wall clock (epoch seconds, after 2001-09-09); below, a
#: simulation's time since its start.
EPOCH_FROM_S = 1e9


def clock_text(t_s: float) -> str:
    """A node-clock time [s] as an operator reads it: "14:03:07.2 UTC" on the wall clock,
    "t = 12.3 s" on simulated time."""
    if t_s >= EPOCH_FROM_S:
        whole = time.gmtime(t_s)
        return time.strftime("%H:%M:%S", whole) + f".{int(10 * (t_s % 1.0))} UTC"
    return f"t = {t_s:.1f} s"
