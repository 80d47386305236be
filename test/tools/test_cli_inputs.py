"""Bad input to `heol-usv` (issue 22, item 5): one line, exit 2, found before any work;
sizes bounded before anything is allocated; `sweep` stops on Ctrl-C and says how to
resume; results.jsonl tolerates any line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml
from conftest import REPO, processes_mentioning

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]
S1 = yaml.safe_load((REPO / "config" / "s1_hovercraft_line.yaml").read_text())


def _cli(args, timeout=120, **kw):
    return subprocess.run(HEOL_USV + args, capture_output=True, text=True, timeout=timeout,
                          **kw)


def _one_line_exit_2(proc, needle: str) -> None:
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(err) == 1 and needle in err[0], proc.stderr


@pytest.fixture
def not_a_folder(tmp_path):
    """An --out that cannot be made: its parent is a file (refused even to root)."""
    (tmp_path / "file").write_text("")
    return str(tmp_path / "file" / "out")


@pytest.mark.parametrize("args", [
    ["simulate", "s1_hovercraft_line", "--no-figures"],
    ["compare", "s1_hovercraft_line", "--no-figures"],
    ["sweep", "smoke", "--no-progress"],
    ["run", "s1_hovercraft_line", "--no-figures"],
])
def test_an_unwritable_out_is_found_first(args, not_a_folder):
    t0 = time.monotonic()
    proc = _cli([*args, "--out", not_a_folder])
    _one_line_exit_2(proc, "cannot write there")
    assert time.monotonic() - t0 < 20  # before any run (S1 alone takes seconds)


def test_an_unwritable_params_file(not_a_folder):
    _one_line_exit_2(_cli(["params", "s1_hovercraft_line", "--out", not_a_folder + "/p.yaml"]),
                     "cannot write there")


@pytest.mark.parametrize("change, needle", [
    ({"duration_s": 1e12}, "duration_s: 1000000000000.0 is outside"),
    ({"duration_s": float("inf")}, "duration_s"),
    ({"duration_s": 1e5}, "samples, more than"),
    ({"integration_step_s": 1e-9}, "RK4 steps, more than"),
    ({"initial_state": {"x": float("inf")}}, "initial_state.x"),
    ({"controller": {"law": "heol", "window_s": 1e9}}, "window_s: 1000000000.0 is outside"),
])
def test_sizes_are_bounded_before_allocating(tmp_path, change, needle):
    data = {**S1, **change}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    t0 = time.monotonic()
    _one_line_exit_2(_cli(["simulate", str(path), "--no-figures", "--out",
                           str(tmp_path / "o")]), needle)
    assert time.monotonic() - t0 < 20


def test_a_file_that_is_not_text(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"name: x\nduration_s: \xff\xfe\x00\x01\n")
    _one_line_exit_2(_cli(["simulate", str(path)]), "not a UTF-8 text file")


def test_a_campaign_axis_on_an_unknown_key_stops_before_any_case(tmp_path):
    camp = tmp_path / "c.yaml"
    camp.write_text(yaml.safe_dump({
        "name": "c", "scenarios": ["s1_hovercraft_line"], "controllers": ["heol"],
        "seeds": [1], "axes": {"controller.gain": [1.0, 2.0]}}))
    out = tmp_path / "o"
    _one_line_exit_2(_cli(["sweep", str(camp), "--out", str(out), "--no-progress"]),
                     "controller.gain: unknown key")
    assert not (out / "results.jsonl").exists() or not (out / "results.jsonl").read_text()


def test_results_jsonl_tolerates_any_line(tmp_path):
    from heol_usv_ros.tools.sweep import _done

    results = tmp_path / "results.jsonl"
    results.write_text('[1, 2]\n"text"\n{"no": "id"}\n{"id": 7}\n{"id": "ab", "status": "ok"}'
                       '\n{"id": "cd", "sta\n')
    assert list(_done(results)) == ["ab"]


def test_settle_after_out_of_the_run_is_one_line(tmp_path):
    # A bag is needed: the cheapest is a replayed run's own, written by `run` elsewhere; here
    # the flag is refused before the bag is read.
    for bad in ("nan", "-1"):
        proc = _cli(["analyze", str(tmp_path / "nobag"), "--settle-after", bad])
        assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_ctrl_c_stops_a_sweep_within_two_seconds_and_says_how_to_resume(tmp_path):
    camp = tmp_path / "slow.yaml"
    camp.write_text(yaml.safe_dump({
        "name": "slow", "scenarios": ["s3_otter_figure8"], "controllers": ["heol"],
        "seeds": [1, 2, 3, 4], "set": {"duration_s": 30.0, "settle_after_s": 10.0},
        "axes": {"disturbances.wind.gust_std": [0.0, 5.0]}}))
    out = tmp_path / "o"
    proc = subprocess.Popen(HEOL_USV + ["sweep", str(camp), "--out", str(out),
                                        "--no-progress", "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if results.exists() and results.read_text().count("\n") >= 1:
            break
        time.sleep(0.1)
    assert results.exists() and results.read_text(), "no case finished"
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C reaches the whole process group
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 2.0
    assert proc.returncode == 130
    assert "run the same command again" in err
    time.sleep(0.5)
    assert processes_mentioning(str(out)) == []
    finished = [json.loads(line) for line in results.read_text().splitlines()]
    assert 1 <= len(finished) < 8
