"""nodes/log.py: a throttled line is written once per period and call site, and a held-back
call does not reach the logger (rclpy's own throttle inspects the caller's source on every
call: that is what this module avoids)."""

from __future__ import annotations

import pytest

from heol_usv_ros.nodes import log
from heol_usv_ros.nodes.log import throttled


class Logger:
    def __init__(self, name: str):
        self.name, self.lines = name, []

    def warn(self, message: str) -> None:
        self.lines.append(("warn", message))

    def error(self, message: str) -> None:
        self.lines.append(("error", message))

    def info(self, message: str) -> None:
        self.lines.append(("info", message))


def test_once_per_period_per_call_site_and_logger(monkeypatch):
    now = [100.0]
    monkeypatch.setattr(log.time, "monotonic", lambda: now[0])
    a, b = Logger("usv1.guidance"), Logger("usv2.guidance")
    written = []
    for k in range(30):  # 0.1 s apart: 3 s
        written.append(throttled(a, "warn", f"late {k}", 1.0))
        throttled(a, "error", f"other site {k}", 1.0)
        throttled(b, "warn", f"late {k}", 1.0)
        now[0] = 100.0 + (k + 1) * 0.1
    assert [m for lvl, m in a.lines if lvl == "warn"] == ["late 0", "late 10", "late 20"]
    assert [m for lvl, m in a.lines if lvl == "error"] == ["other site 0", "other site 10",
                                                           "other site 20"]
    assert b.lines == [("warn", "late 0"), ("warn", "late 10"), ("warn", "late 20")]
    assert sum(written) == 3


def test_an_unknown_level_is_refused():
    with pytest.raises(ValueError, match="log level 'fatal'"):
        throttled(Logger("x"), "fatal", "m", 1.0)
