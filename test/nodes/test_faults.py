"""Fault injection with the real nodes, each in its own process (issue: safety).

- 10 % of odometry lost at random (lockstep, so the run is reproducible): S2 stays below
  twice its bar and equals its offline twin.
- The autopilot killed mid-run (realtime) and restarted: the vessel applies zero yaw
  moment within cmd_timeout_s, guidance reports it on /diagnostics, tracking recovers.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.highlevel import AnyReader

from heol_usv_ros.config_files import resolve_scenario_path
from heol_usv_ros.control.reference import Offset
from heol_usv_ros.tools.bags import read_run, read_samples
from heol_usv_ros.tools.metrics import tracking_metrics
from heol_usv_ros.tools.run import Proc, child_env, plan, stop
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]
S2_BAR_M = 0.1


def _s2_variant(tmp_path: Path, name: str, **top) -> Path:
    data = yaml.safe_load(resolve_scenario_path("s2_otter_circle").read_text())
    data["name"] = name
    for key, value in top.items():
        data.setdefault(key, {}).update(value)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.lockstep
def test_lockstep_run_with_10_percent_of_odometry_lost(ros_env, tmp_path):
    scenario = _s2_variant(tmp_path, "s2_dropout",
                           disturbances={"dropout": {"probability": 0.1, "seed": 1}})
    out = tmp_path / "run"
    proc = subprocess.run(HEOL_USV + ["run", str(scenario), "--out", str(out), "--no-figures"],
                          env=ros_env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["rms_error_m"] < 2 * S2_BAR_M, m
    sim_log = (out / "logs" / "sim.log").read_text()
    dropped = int(sim_log.rsplit("odometry dropped on purpose ", 1)[1].split()[0])
    assert 1000 < dropped < 1400  # 10 % of 12 000 steps
    assert "reply timeouts 0" in sim_log  # a lost sample is not waited for
    # The graph sees exactly the samples the offline loop sees: same trajectory.
    bag_log = read_run(out / "bag")
    off = run_offline(load_scenario(str(scenario)))
    assert np.abs(bag_log.position - off.position).max() < 1e-6
    odom = read_samples(out / "bag").odom
    assert len(np.unique(odom.stamps)) == off.t.size - dropped


def _wait_for(path: Path, text: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.1)
    pytest.fail(f"{path.name} never said {text!r}")


def _diagnostics(bag: Path) -> list[tuple[int, str, int, str]]:
    """(receive time ns, node name, level, message) of every /diagnostics status."""
    out = []
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        for conn, t, raw in reader.messages(connections=conns):
            for s in reader.deserialize(raw, conn.msgtype).status:
                out.append((t, s.name, int(s.level), s.message))
    return out


@pytest.mark.long_realtime
@pytest.mark.xdist_group("s2_realtime")
def test_killed_autopilot_means_zero_yaw_moment_and_a_restart_recovers(ros_env, tmp_path):
    kill_at_s, down_s = 25.0, 5.0
    scenario = load_scenario("s2_otter_circle")
    out = tmp_path / "kill"
    out.mkdir()
    procs, bag = plan(scenario, "s2_otter_circle", out, "realtime", 1)
    env = child_env()
    ready = out / "recorder.ready"
    by_name = {p.name: p for p in procs}
    by_name["sim"].args += ["-p", "duration_s:=60.0"]  # 30 s after the restart
    try:
        for p in procs[:-1]:
            p.start(env)
        deadline = time.monotonic() + 120
        while not ready.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert ready.exists(), "the recorder never found the nodes"
        procs[-1].start(env)
        _wait_for(procs[-1].log, "graph ready", 60)
        time.sleep(kill_at_s)
        autopilot = by_name["autopilot"]
        autopilot.popen.send_signal(signal.SIGKILL)  # a crash: nothing is published on exit
        autopilot.popen.wait(5)
        time.sleep(down_s)
        again = Proc("autopilot", autopilot.args, out / "logs" / "autopilot-restarted.log")
        procs.append(again)
        again.start(env)
        assert procs[-2].popen.wait(timeout=scenario.duration_s + 60) == 0  # the sim
    finally:
        stop(procs)

    s = read_samples(bag)
    period_ns = round(scenario.period_s * 1e9)
    yaw_stamps = np.unique(s.yaw.stamps)
    gaps = np.diff(yaw_stamps)
    i = int(np.argmax(gaps))
    last_ns = yaw_stamps[i]
    assert gaps[i] * 1e-9 > down_s, "the autopilot was not down"
    # The simulator's applied yaw moment: the last command until cmd_timeout_s, then zero
    # until the restarted autopilot's first command. "Back" is read from what the simulator
    # applied, not from the bag's next yaw stamp: the recorder may discover the restarted
    # publisher later than the simulator does.
    timeout_ns = round(0.5e9)
    t_applied, tau_r = s.applied.stamps, s.applied.values[:, 1]
    after_timeout = t_applied > last_ns + timeout_ns
    back_ns = t_applied[after_timeout & (tau_r != 0.0)].min()
    assert back_ns - last_ns > down_s * 1e9, "a yaw moment was applied while the autopilot was down"
    zeroed = after_timeout & (t_applied < back_ns)
    assert zeroed.sum() >= (back_ns - last_ns - timeout_ns) // period_ns - 1, \
        "the simulator stalled"
    held = (t_applied > last_ns) & (t_applied <= last_ns + timeout_ns - 2 * period_ns)
    assert np.all(tau_r[held] != 0.0), "the last command was not held until cmd_timeout_s"
    sim_log = procs[-2].log.read_text()
    assert "yaw moment command older than cmd_timeout_s" in sim_log
    assert "yaw moment commands are back" in sim_log

    # Guidance said so on /diagnostics (ERROR, issue 35) while the autopilot was down, and
    # OK once it was back.
    diag = _diagnostics(bag)
    guidance = [(t, lvl, msg) for t, name, lvl, msg in diag if name == "/guidance"]
    warned = [i for i, (_t, lvl, msg) in enumerate(guidance)
              if lvl == 2 and "autopilot is down" in msg]
    assert warned, guidance
    assert any(lvl == 0 for _t, lvl, _m in guidance[warned[-1]:]), "no OK after the restart"
    # Every node of the graph publishes diagnostics.
    assert {"/sim", "/guidance", "/autopilot", "/trajectory", "/recorder"} <= {
        name for _t, name, _l, _m in diag}

    log = read_run(bag)
    m = tracking_metrics(log, scenario.settle_after_s, scenario.name, "heol")
    assert m["rms_error_m"] < S2_BAR_M, m


class _ClockReader:
    """The simulated time [s] of the graph under test, read from /clock in this process."""

    def __enter__(self):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        rclpy.init(args=[])
        self.node = rclpy.create_node("pause_probe")
        self.t = 0.0
        self.node.create_subscription(
            Clock, "/clock", self._on_clock,
            QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        return self

    def _on_clock(self, msg) -> None:
        self.t = max(self.t, msg.clock.sec + msg.clock.nanosec * 1e-9)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def now(self) -> float:
        self.spin(0.05)
        return self.t

    def wait_until(self, t_s: float, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while self.t < t_s:
            assert time.monotonic() < deadline, f"simulated time still {self.t:.2f} s"
            self.executor.spin_once(timeout_sec=0.05)

    def __exit__(self, *exc) -> None:
        import rclpy

        self.node.destroy_node()
        rclpy.try_shutdown()


@pytest.mark.lockstep
def test_a_vessel_paused_in_a_lockstep_fleet_changes_neither_run(ros_env, tmp_path):
    # One vessel's guidance stopped (SIGSTOP) for longer than odom_timeout_s: the simulator
    # waits for it and re-sends its odometry; simulated time stands still, so neither
    # vessel's odometry is stale. On the wall-clock watchdog the other vessel went stale,
    # restarted its window and left its offline twin (8 cm on a loaded CI machine).
    pause_s = 1.2  # > odom_timeout_s 0.5, < reply_timeout_s 2.0
    scenario = load_scenario("s1_hovercraft_line")
    out = tmp_path / "pause"
    out.mkdir()
    procs, bag = plan(scenario, "s1_hovercraft_line", out, "lockstep", 2)
    env = child_env()
    by_name = {p.name: p for p in procs}
    try:
        for p in procs[:-1]:
            p.start(env)
        deadline = time.monotonic() + 120
        while not (out / "recorder.ready").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        procs[-1].start(env)
        _wait_for(procs[-1].log, "graph ready", 60)
        # Paused mid-run on the simulated clock, not after a fixed wall time: a lockstep
        # run of 30 s takes 6 s of wall time on a quiet machine, more on a loaded one.
        with _ClockReader() as clock:
            clock.wait_until(10.0, timeout_s=120)
            paused = by_name["usv2/guidance"].popen
            paused.send_signal(signal.SIGSTOP)
            held = clock.now()
            time.sleep(pause_s)
            clock.spin(0.1)
            held = clock.now() - held
            paused.send_signal(signal.SIGCONT)
        # Simulated time stood still while the vessel could not answer (a few steps at
        # most, read late: unpaused, 1.2 s of wall time are seconds of simulated time).
        assert held <= 0.1, f"simulated time went on {held:.3f} s during the pause"
        assert procs[-1].popen.wait(timeout=scenario.duration_s + 120) == 0
    finally:
        stop(procs)
    sim_log = procs[-1].log.read_text()
    assert "reply timeouts 0" in sim_log, sim_log[-2000:]
    assert int(sim_log.rsplit("resent odometry ", 1)[1].split(",")[0]) >= 1, "no pause seen"
    for i, ns in enumerate(("usv1", "usv2")):
        log = (out / "logs" / f"{ns}_guidance.log").read_text()
        assert "fresh window" not in log, log[-2000:]
        offline = scenario
        if i:
            off = complex(60.0, 0.0)
            x, y, *rest = scenario.initial_state
            offline = replace(scenario.with_plant(initial_state=(x + off.real, y + off.imag,
                                                                 *rest)),
                              reference=Offset(scenario.reference, off))
        dpos = np.abs(read_run(bag, ns).position - run_offline(offline).position).max()
        assert dpos < 1e-6, f"{ns}: largest position difference {dpos:.3g} m"
