"""A node that dies on the boat is seen (issue 35, item 3): launch says in one ERROR line
what stops, respawns it with `respawn:=true` (disarmed, as it started), never the
trajectory publisher (a new one would start its params file's reference, not the mission);
the guidance's /diagnostics go ERROR once the reference's publisher is gone. boat.launch.py
under the real Jazzy launch, nodes killed with SIGKILL (no clean exit: the graph shows it
only after the DDS lease expires)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time

from conftest import REPO
from test_launch import RUNNER, pytestmark  # noqa: F401 - skipped where launch is absent

from heol_usv_ros.tools.run import child_env

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]


class LaunchOutput:
    """launch's output, read as it comes (a pipe left unread blocks launch, then its nodes'
    logging: doc/safety.md)."""

    def __init__(self, proc: subprocess.Popen):
        self.lines: list[str] = []
        self._thread = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._thread.start()

    def _read(self, proc) -> None:
        for line in proc.stdout:
            self.lines.append(line.rstrip("\n"))

    def text(self) -> str:
        return "\n".join(self.lines)

    def wait_for(self, pattern: str, timeout_s: float, count: int = 1) -> list[re.Match]:
        deadline = time.monotonic() + timeout_s
        while True:
            found = list(re.finditer(pattern, self.text()))
            if len(found) >= count:
                return found
            assert time.monotonic() < deadline, (pattern, self.text()[-3000:])
            time.sleep(0.1)


def _pid(out: LaunchOutput, node: str, count: int = 1) -> int:
    found = out.wait_for(rf"\[INFO\] \[{node}-\d+\]: process started with pid \[(\d+)\]",
                         30.0, count)
    return int(found[count - 1].group(1))


def _guidance_status(timeout_s: float, pred) -> str:
    """The guidance's /diagnostics message once `pred(level, message)` holds."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor

    rclpy.init(args=[])
    try:
        node = rclpy.create_node("diagnostics_probe")
        seen: list[tuple[int, str]] = []
        node.create_subscription(
            DiagnosticArray, "/diagnostics",
            lambda m: seen.extend((s.level[0] if isinstance(s.level, bytes) else s.level,
                                   s.message) for s in m.status if s.name == "/guidance"),
            10)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.2)
            for level, message in seen:
                if pred(level, message):
                    return message
        raise AssertionError(f"no such guidance status in {timeout_s} s: {seen[-3:]}")
    finally:
        rclpy.try_shutdown()


def test_launch_reports_a_dead_node_respawns_it_and_the_guidance_sees_the_trajectory_gone(
        ros_env, tmp_path):
    params = tmp_path / "boat.params.yaml"
    subprocess.run(HEOL_USV + ["params", "s1_hovercraft_line", "--boat", "--out",
                               str(params)], check=True, timeout=60, env=ros_env)
    env = {**child_env(), **ros_env}
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([str(REPO / "install" / "heol_usv_ros"),
                                                sys.prefix])
    launch = subprocess.Popen([sys.executable, str(RUNNER), "heol_usv_ros", "boat.launch.py",
                               f"params_file:={params}", "respawn:=true"], env=env,
                              cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, start_new_session=True)
    out = LaunchOutput(launch)
    try:
        autopilot = _pid(out, "autopilot")
        trajectory = _pid(out, "trajectory")
        out.wait_for(r"\[guidance\]: .*waiting for", 30.0)
        os.kill(autopilot, signal.SIGKILL)
        out.wait_for(r"autopilot exited with code -9 \(respawned in 2 s\): the yaw moment "
                     r"stops: the guidance goes ERROR", 10.0)
        assert _pid(out, "autopilot", count=2) != autopilot  # started again
        os.kill(trajectory, signal.SIGKILL)
        out.wait_for(r"trajectory exited with code -9: missions and the reference stop: "
                     r"the guidance follows the last reference to its end, holds its last "
                     r"point and goes ERROR; never respawned", 10.0)
        message = _guidance_status(60.0, lambda lvl, msg: "trajectory node is down" in msg)
        assert "nobody publishes /reference/trajectory any more" in message, message
        time.sleep(3.0)  # past the respawn delay: the trajectory publisher stays down
        assert len(re.findall(r"\[trajectory-\d+\]: process started", out.text())) == 1
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)  # Ctrl-C in the terminal: the whole group
        launch.wait(timeout=60)
    text = out.text()
    assert launch.returncode == 0, text[-3000:]
    assert "Traceback" not in text, text[-3000:]
    # At Ctrl-C nobody is reported dead: only the two nodes killed above were.
    assert len(re.findall(r"exited with code", text)) == 2, text[-3000:]
