"""`heol-usv sweep` interrupted (issue 36, item 5): Ctrl-C printed a traceback in 3 of 7
tries (the pool's manager thread: InvalidStateError: CANCELLED). Ctrl-C as a terminal
sends it (SIGINT to the whole process group) at 20 different moments: exit 130, one line,
no traceback, and the campaign resumed to the end gives the table of an uninterrupted
run."""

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


def test_ctrl_c_at_any_moment_is_one_line_and_the_resume_is_identical(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(CAMPAIGN))
    reference = tmp_path / "whole"
    t0 = time.monotonic()
    subprocess.run(SWEEP + [str(path), "--out", str(reference), "--workers", "2"],
                   check=True, capture_output=True, text=True)
    whole_s = time.monotonic() - t0
    # Each try from the start, in its own folder, Ctrl-C at a moment spread over the
    # uninterrupted run's length (on a fast machine a resumed campaign is done before any
    # fixed delay: an interrupt then lands in the interpreter's exit, the case that once
    # gave -2), a few of them resumed to the end.
    rng = np.random.default_rng(5)
    said = 0
    resumed = 0
    for k, share in enumerate(rng.uniform(0.3, 1.1, 20)):
        out = tmp_path / f"try{k}"
        proc = subprocess.Popen(SWEEP + [str(path), "--out", str(out), "--workers", "2"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        time.sleep(share * whole_s)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
        assert "Traceback" not in stderr + stdout, stderr
        assert proc.returncode in (0, 130), (proc.returncode, stderr)
        if proc.returncode == 130 and "sweep interrupted" in stderr:
            said += 1
            lines = [x for x in stderr.splitlines() if "heol-usv" in x]
            assert len(lines) == 1, stderr
            if resumed < 3 and (out / "results.jsonl").exists():
                done = subprocess.run(SWEEP + [str(path), "--out", str(out), "--workers",
                                               "2"], capture_output=True, text=True)
                assert done.returncode == 0, done.stderr
                assert _rows(out) == _rows(reference)
                resumed += 1
    assert said >= 5 and resumed >= 1  # most interrupts came during the sweep itself
