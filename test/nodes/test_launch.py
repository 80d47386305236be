"""The launch file as `ros2 launch` runs it: the real Jazzy launch / launch_ros from
../shared/ros2-launch (skipped when that folder or launch's own dependencies are absent)."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, processes_mentioning

from heol_usv_ros.tools.run import child_env

RUNNER = REPO.parent / "shared" / "ros2-launch" / "ros2-launch"

pytestmark = pytest.mark.skipif(
    not RUNNER.is_file() or importlib.util.find_spec("osrf_pycommon") is None
    or importlib.util.find_spec("lark") is None,
    reason="../shared/ros2-launch or launch's dependencies (osrf-pycommon, lark) absent")


def _launch(args: list[str], env: dict[str, str], cwd: Path, timeout: float = 300):
    env = {**child_env(), **env}
    prefix = REPO / "install" / "heol_usv_ros"
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([str(prefix), sys.prefix])
    return subprocess.run([sys.executable, str(RUNNER), "heol_usv_ros", "heol_usv.launch.py",
                           *args], env=env, cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.lockstep
def test_launch_runs_s1_in_lockstep_and_its_bag_meets_the_error_bar(ros_env, tmp_path):
    bag = tmp_path / "bag"
    proc = _launch(["scenario:=s1_hovercraft_line", f"bag:={bag}"], ros_env, tmp_path)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    assert "Traceback" not in out, out[-3000:]
    assert "process has died" not in out, out[-3000:]
    for node in ("recorder", "trajectory", "guidance", "autopilot", "sim"):
        assert f"[INFO] [{node}-" in out, node
    assert out.count("process has finished cleanly") == 5, out[-3000:]
    assert not processes_mentioning(str(bag))
    # SPEC's S1 bar from the bag alone: F̂_y → −50, error below 1 cm after 15 s.
    check = tmp_path / "limits.yaml"
    check.write_text("max_error_m: 0.01\n")
    res = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "analyze", str(bag),
                          "--json", "--no-figures", "--settle-after", "15",
                          "--check", str(check)], env=ros_env, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    m = json.loads(res.stdout[res.stdout.index("{"):res.stdout.rindex("}") + 1])
    assert m["samples"] == 3001 and m["max_error_m"] < 0.01
    assert abs(m["fhat_mean_last10s"][1] + 50.0) < 0.01 and abs(m["fhat_mean_last10s"][0]) < 0.01
