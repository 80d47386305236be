"""`heol-usv sweep` interrupted (issue 36, item 5): Ctrl-C printed a traceback in 3 of 7
tries (the pool's manager thread: InvalidStateError: CANCELLED). Ctrl-C as a terminal
sends it (SIGINT to the whole process group): 10 times at any moment, never a traceback;
10 times during the sweep, drawn by progress: exit 130, one line, and the campaign resumed
to the end gives the table of an uninterrupted run."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import yaml

CAMPAIGN = {
    "name": "interrupted",
    "scenarios": ["s1_hovercraft_line"],
    "controllers": ["heol", "flatness-pid"],
    "seeds": [1, 2, 3],
    "set": {"duration_s": 40.0, "settle_after_s": 15.0},
    "axes": {"disturbances.noise.velocity_std": [0.0, 0.01, 0.02, 0.03]},
    "metrics": ["rms_error_m", "max_error_m"],
}
SWEEP = [sys.executable, "-m", "heol_usv_ros.tools.cli", "sweep"]


def _rows(out):
    import csv

    with open(out / "results.csv") as f:
        return sorted((r["id"], r["status"], r["rms_error_m"]) for r in csv.DictReader(f))


def _rows_written(out) -> int:
    try:
        return len((out / "results.jsonl").read_text().splitlines())
    except FileNotFoundError:
        return 0


def _interrupt(proc) -> tuple[int, str, str]:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    return proc.returncode, stdout, stderr


def _one_line_no_traceback(returncode: int, stdout: str, stderr: str) -> bool:
    """True when the interrupt came during the sweep and said so on one line."""
    assert "Traceback" not in stderr + stdout, stderr
    assert returncode in (0, 130), (returncode, stderr)
    if returncode == 130 and "sweep interrupted" in stderr:
        assert len([x for x in stderr.splitlines() if "heol-usv" in x]) == 1, stderr
        return True
    return False


def test_ctrl_c_at_any_moment_is_one_line_and_the_resume_is_identical(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(CAMPAIGN))
    reference = tmp_path / "whole"
    t0 = time.monotonic()
    subprocess.run(SWEEP + [str(path), "--out", str(reference), "--workers", "2"],
                   check=True, capture_output=True, text=True)
    whole_s = time.monotonic() - t0
    total = len(_rows(reference))
    rng = np.random.default_rng(5)
    # At any moment over the uninterrupted run's length, from after the interpreters'
    # start-up (the ROS wheels' site hook re-executes Python: a Ctrl-C in there is theirs) to
    # past the end. An interrupt before the sweep's pool is up may end the interpreter by
    # the signal itself (exit -2: what Python does for a KeyboardInterrupt left at exit,
    # and what a shell reports as 130 too); it must never print a traceback.
    for k, share in enumerate(rng.uniform(0.3, 1.1, 10)):
        proc = subprocess.Popen(SWEEP + [str(path), "--out", str(tmp_path / f"any{k}"),
                                         "--workers", "2"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True)
        time.sleep(share * whole_s)
        returncode, stdout, stderr = _interrupt(proc)
        assert "Traceback" not in stderr + stdout, stderr
        assert returncode in (0, 130, -signal.SIGINT), (returncode, stderr)
    # During the sweep: Ctrl-C once a drawn number of cases are in (progress, not a clock,
    # so a slow or a fast machine interrupts the same moments); each says so on one line,
    # and a few are resumed to the end and give the uninterrupted table.
    said = 0
    resumed = 0
    for k, after in enumerate(rng.integers(1, total - 2, 10)):
        out = tmp_path / f"during{k}"
        proc = subprocess.Popen(SWEEP + [str(path), "--out", str(out), "--workers", "2"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        while proc.poll() is None and _rows_written(out) < after:
            time.sleep(0.005)
        if _one_line_no_traceback(*_interrupt(proc)):
            said += 1
            if resumed < 3:
                done = subprocess.run(SWEEP + [str(path), "--out", str(out), "--workers",
                                               "2"], capture_output=True, text=True)
                assert done.returncode == 0, done.stderr
                assert _rows(out) == _rows(reference)
                resumed += 1
    assert said >= 8 and resumed == 3, (said, resumed)
