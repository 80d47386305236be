"""Shared fixtures: an isolated ROS 2 environment per test, the installed executables."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


class _NextDomain:
    """Hands out each domain once per session (then wraps), so that a participant that
    outlives its test cannot talk to the next one; domain_coordinator keeps other test
    runs on this machine off the domain in use."""

    def __init__(self):
        self.value = os.getpid() % 100

    def __call__(self):
        self.value += 1
        return self.value % 100 + 1


_next_domain = _NextDomain()


def fresh_domain():
    from domain_coordinator import domain_id

    return domain_id(_next_domain)


@pytest.fixture
def ros_env(monkeypatch, tmp_path):
    """Own ROS_DOMAIN_ID (domain_coordinator), loopback discovery, logs in tmp_path."""
    with fresh_domain() as dom:
        monkeypatch.setenv("ROS_DOMAIN_ID", str(dom))
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
        yield dict(os.environ)


@pytest.fixture(scope="session")
def installed():
    """Path of an installed executable (colcon layout), failing clearly if not built."""
    from heol_usv_ros.tools.run import executable

    return executable


def processes_mentioning(text: str) -> list[str]:
    """Command lines of live processes that contain `text` (e.g. a run's folder)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            continue
        if text in cmd and int(pid) != os.getpid():
            found.append(f"{pid}: {cmd}")
    return found


def stop_nodes(procs) -> list[str]:
    """SIGINT every node process (as Ctrl-C does) and return their outputs; one still
    alive after 20 s is asked for its stacks (SIGUSR1, faulthandler), then killed, and its
    output says where it was stuck."""
    import signal
    import subprocess
    import time

    for p in procs:
        p.send_signal(signal.SIGINT)
    outs = []
    for p in procs:
        try:
            outs.append(p.communicate(timeout=20)[0])
        except subprocess.TimeoutExpired:
            p.send_signal(signal.SIGUSR1)
            time.sleep(1.0)
            p.kill()
            outs.append(f"{p.communicate()[0]}\n[test: no exit 20 s after SIGINT: killed]")
    return outs

