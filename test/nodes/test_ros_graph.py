"""The ROS 2 graph (separate processes) against the offline loop, and its failure modes."""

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
from conftest import processes_mentioning

from heol_usv_ros.config_files import resolve_scenario_path
from heol_usv_ros.control.reference import Offset
from heol_usv_ros.tools.bags import read_run
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]


def _run(args, env, timeout=600):
    proc = subprocess.run(HEOL_USV + args, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def _offline_for_vessel(name: str, index: int):
    s = load_scenario(name)
    if index:
        off = index * complex(60.0, 0.0)
        x, y, *rest = s.initial_state
        s = replace(s.with_plant(initial_state=(x + off.real, y + off.imag, *rest)),
                    reference=Offset(s.reference, off))
    return run_offline(s)


def _log_errors(out) -> str:
    """The ERROR/WARN lines and the simulator's summary of a run's logs (why it differed)."""
    lines = []
    for log in sorted((out / "logs").glob("*.log")):
        lines += [f"{log.stem}: {line}" for line in log.read_text(errors="replace").splitlines()
                  if "[ERROR]" in line or "[WARN]" in line or "done:" in line]
    return "\n".join(lines[-40:])


def _assert_same_run(bag_log, offline_log, tol=1e-6, out=None):
    assert bag_log.t.size == offline_log.t.size
    np.testing.assert_allclose(bag_log.t, offline_log.t, atol=1e-9)
    dpos = np.abs(bag_log.position - offline_log.position).max()
    assert dpos <= tol, f"largest position difference {dpos:.3g} m\n" + (
        _log_errors(out) if out is not None else "")
    assert np.nanmax(np.abs(bag_log.tau_u - offline_log.tau_u)) < 1e-6 * max(
        1.0, np.abs(offline_log.tau_u).max())


@pytest.mark.parametrize("scenario", ["s1_hovercraft_line", "s2_otter_circle",
                                      "s4_otter_survey"])
@pytest.mark.lockstep
def test_lockstep_run_reproduces_offline_simulation(scenario, ros_env, tmp_path):
    out = tmp_path / "run"
    _run(["run", scenario, "--out", str(out), "--no-figures"], ros_env)
    _assert_same_run(read_run(out / "bag"), _offline_for_vessel(scenario, 0), out=out)
    ros = json.loads((out / "metrics.json").read_text())
    sim = tmp_path / "sim"
    _run(["simulate", scenario, "--out", str(sim), "--no-figures"], ros_env)
    off = json.loads((sim / "metrics.json").read_text())
    for key in ("rms_error_m", "max_error_m", "final_error_m"):
        assert ros[key] == pytest.approx(off[key], abs=1e-6)
    assert processes_mentioning(str(out)) == []


@pytest.mark.lockstep
def test_two_vessels_each_reproduce_their_own_offline_run(ros_env, tmp_path):
    # Any message crossing namespaces would make a vessel differ from its offline twin.
    out = tmp_path / "fleet"
    _run(["run", "s2_otter_circle", "--vessels", "2", "--out", str(out), "--no-figures"],
         ros_env)
    summary = json.loads((out / "metrics.json").read_text())
    assert set(summary["vessels"]) == {"usv1", "usv2"}
    for i, ns in enumerate(("usv1", "usv2")):
        assert summary["vessels"][ns]["rms_error_m"] < 0.1
        _assert_same_run(read_run(out / "bag", ns), _offline_for_vessel("s2_otter_circle", i),
                         out=out)


@pytest.mark.lockstep
@pytest.mark.parametrize("scenario", ["s1_hovercraft_line", "s4_otter_survey"])
def test_composed_controllers_reproduce_offline_for_each_vessel(scenario, ros_env, tmp_path):
    # Guidance, autopilot (and allocator, S4) of two vessels in one process: the same
    # run as the separate processes give, each vessel its own offline run. S4's first 90 s
    # (of 240): the whole of it through the separate nodes is
    # test_lockstep_run_reproduces_offline_simulation's.
    if scenario == "s4_otter_survey":
        data = yaml.safe_load(resolve_scenario_path(scenario).read_text())
        data["duration_s"] = 90.0
        scenario = str(tmp_path / "s4_otter_survey.yaml")
        Path(scenario).write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    proc = _run(["run", scenario, "--vessels", "2", "--composed", "--out", str(out),
                 "--no-figures"], ros_env)
    log = (out / "logs" / "controllers.log").read_text()
    assert "nodes for 2 vessel(s) in one process" in log, proc.stdout
    for i, ns in enumerate(("usv1", "usv2")):
        _assert_same_run(read_run(out / "bag", ns), _offline_for_vessel(scenario, i))
    assert processes_mentioning(str(out)) == []


@pytest.mark.long_realtime
@pytest.mark.xdist_group("s2_realtime")
def test_realtime_run_meets_the_s2_bar(ros_env, tmp_path):
    out = tmp_path / "rt"
    _run(["run", "s2_otter_circle", "--mode", "realtime", "--out", str(out), "--no-figures"],
         ros_env)
    m = json.loads((out / "metrics.json").read_text())
    assert m["rms_error_m"] < 0.15, m


def test_sigint_stops_every_process_of_the_run(ros_env, tmp_path):
    out = tmp_path / "int"
    proc = subprocess.Popen(HEOL_USV + ["run", "s2_otter_circle", "--out", str(out)],
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    sim_log = out / "logs" / "sim.log"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if sim_log.exists() and "graph ready" in sim_log.read_text():
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail("the run did not start")
    time.sleep(1.0)
    assert len(processes_mentioning(str(out))) >= 5
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    assert proc.returncode != 0
    assert processes_mentioning(str(out)) == []
    assert (out / "bag" / "metadata.yaml").exists()  # the recorder closed its bag


@pytest.mark.lockstep
def test_otter_through_the_allocator_reproduces_offline_and_respects_thrust_limits(
        ros_env, tmp_path):
    import yaml
    from rosbags.highlevel import AnyReader

    from heol_usv_ros.config_files import resolve_scenario_path

    data = yaml.safe_load(resolve_scenario_path("s3_otter_figure8").read_text())
    data.update(name="s3_short", duration_s=40.0, settle_after_s=20.0)
    scenario = tmp_path / "s3_short.yaml"
    scenario.write_text(yaml.safe_dump(data))
    out = tmp_path / "s3"
    _run(["run", str(scenario), "--out", str(out), "--no-figures"], ros_env)
    assert "allocator" in (out / "params.yaml").read_text()
    off = run_offline(load_scenario(str(scenario)))
    _assert_same_run(read_run(out / "bag"), off)
    thrust = {}
    with AnyReader([out / "bag"]) as reader:
        for side in ("left", "right"):
            conns = [c for c in reader.connections if c.topic == f"/thrusters/{side}/thrust"]
            thrust[side] = np.array([reader.deserialize(raw, c.msgtype).data
                                     for c, _t, raw in reader.messages(connections=conns)])
        conns = [c for c in reader.connections if c.topic == "/thrusters/command"]
        stamped = [reader.deserialize(raw, c.msgtype)
                   for c, _t, raw in reader.messages(connections=conns)]
    # The stamped command the simulator reads: one per step, stamped with that step's
    # odometry (re-sends repeat a stamp), the same thrusts as the Float64 pair.
    by_stamp = {}
    for m in stamped:
        ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
        assert by_stamp.setdefault(ns, tuple(m.effort)) == tuple(m.effort), ns
    step_ns = np.round(off.t * 1e9).astype(np.int64)
    assert set(step_ns) <= set(by_stamp) and len(by_stamp) <= step_ns.size + 1
    np.testing.assert_allclose([by_stamp[ns] for ns in step_ns], off.thrust, atol=1e-9)
    th = load_scenario(str(scenario)).vessel.thrusters
    for side, col in (("left", 0), ("right", 1)):
        values = thrust[side]
        if values.size == off.t.size + 1:  # the allocator's zero once the run has ended
            assert values[-1] == 0.0
            values = values[:-1]
        assert values.size == off.t.size  # one allocation per step
        assert np.all((values >= th.thrust_min_n) & (values <= th.thrust_max_n))
        np.testing.assert_allclose(values, off.thrust[:, col], atol=1e-9)


@pytest.mark.lockstep
def test_full_otter_with_a_plain_driver_in_the_graph_reproduces_offline(ros_env, tmp_path):
    # Fossen's 6-DOF Otter taking the wrench as a plain driver does (no allocator node):
    # the graph runs the same plant and driver as `simulate`.
    import yaml

    from heol_usv_ros.config_files import resolve_scenario_path

    data = yaml.safe_load(resolve_scenario_path("s3_otter_figure8").read_text())
    data.update(name="s3_full_plain", duration_s=20.0, settle_after_s=10.0)
    data["vessel"] = {"model": "otter_fossen_6dof", "payload_kg": 25.0, "driver": "plain"}
    scenario = tmp_path / "s3_full_plain.yaml"
    scenario.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    _run(["run", str(scenario), "--out", str(out), "--no-figures"], ros_env)
    assert "allocator" not in (out / "params.yaml").read_text()
    _assert_same_run(read_run(out / "bag"), run_offline(load_scenario(str(scenario))))


@pytest.mark.lockstep
def test_baseline_guidance_executables_run_the_baselines(ros_env, tmp_path):
    from heol_usv_ros.tools.compare import controller_setup, run_metrics

    scenario = load_scenario("s1_hovercraft_line")
    for controller in ("flatness-pid", "los-pid"):
        out = tmp_path / controller
        _run(["run", "s1_hovercraft_line", "--guidance", controller, "--out", str(out),
              "--no-figures"], ros_env)
        m = json.loads((out / "metrics.json").read_text())
        assert m["controller"] == controller
        offline = run_metrics(scenario, controller, run_offline(*controller_setup(scenario,
                                                                                  controller)))
        # The same core on the same (published) reference: the same run.
        _assert_same_run(read_run(out / "bag"), run_offline(*controller_setup(scenario,
                                                                              controller)))
        assert m["rms_error_m"] == pytest.approx(offline["rms_error_m"], abs=1e-6)


@pytest.mark.lockstep
def test_lockstep_with_real_sensors_reproduces_offline(ros_env, tmp_path):
    # RTK noise from a 10 Hz receiver carried to 50 Hz odometry (its fix period declared),
    # 3 ms of stamp jitter, 0.1 s + up to 20 ms of latency, the plant integrated at 5 ms:
    # the graph and the offline loop share one timeline and one sensor model.
    import yaml

    from heol_usv_ros.config_files import resolve_scenario_path

    data = yaml.safe_load(resolve_scenario_path("s3_otter_figure8").read_text())
    data.update(name="s3_sensors", duration_s=30.0, settle_after_s=10.0,
                control_period_s=0.02, integration_step_s=0.005)
    data["disturbances"].update(
        noise={"position_std": 0.02, "heading_std": 0.005, "velocity_std": 0.03,
               "yaw_rate_std": 0.01, "seed": 3, "fix_period_s": 0.1},
        odometry={"latency_s": 0.1, "latency_jitter_s": 0.02, "stamp_jitter_s": 0.003,
                  "seed": 5})
    data["controller"].update(estimator="velocity", window_s=0.0, velocity_std=0.03,
                              velocity_period_s=0.1, odom_latency_s=0.11)
    scenario = tmp_path / "s3_sensors.yaml"
    scenario.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    _run(["run", str(scenario), "--out", str(out), "--no-figures"], ros_env)
    off = run_offline(load_scenario(str(scenario)))
    bag = read_run(out / "bag")
    assert np.unique(np.round(np.diff(bag.t), 6)).size > 10  # uneven stamps
    _assert_same_run(bag, off)
