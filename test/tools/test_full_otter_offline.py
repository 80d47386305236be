"""Fossen's full Otter (6-DOF, its CG 0.153 m ahead of base_link) on S3 with SPEC §8's
RTK block, offline: HEOL told the boat's CG tracks within issue 19's 2 cm and ahead of
flatness + PID; told the CG is at base_link, its estimator reads the heading loop's own
sway (x_g ṙ) as disturbance and the heading chatters (the 0.66 Hz cycle this fixed)."""

from __future__ import annotations

import copy
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from heol_usv_ros.config_files import read_yaml, resolve_scenario_path
from heol_usv_ros.tools.compare import controller_setup, run_metrics
from heol_usv_ros.tools.scenario import load_scenario, scenario_from_dict
from heol_usv_ros.tools.simulate import run_offline

RTK = {"position_std": 0.02, "heading_std": 0.005236, "velocity_std": 0.03,
       "yaw_rate_std": 0.01, "seed": 1}


def _run(controller: str, **told):
    data = copy.deepcopy(read_yaml(resolve_scenario_path("s3_otter_figure8")))
    data["vessel"]["model"] = "otter_fossen_6dof"
    data["disturbances"]["noise"] = dict(RTK)
    data["controller"].update(told)
    s = scenario_from_dict(data, "s3_full_otter")
    log = run_offline(*controller_setup(s, controller))
    lap2 = log.t >= s.settle_after_s
    heading_error = np.angle(np.exp(1j * (log.psi_ref - log.psi)))[lap2]
    return s, run_metrics(s, controller, log), float(np.std(heading_error))


@pytest.fixture(scope="module")
def runs():
    return {"heol": _run("heol"), "cg at base_link": _run("heol", cg_x_m=0.0),
            "flatness-pid": _run("flatness-pid")}


def test_heol_told_the_cg_tracks_the_full_otter_within_2_cm_ahead_of_flatness_pid(runs):
    s, heol, _ = runs["heol"]
    assert s.controller.guidance.cg_x_m == pytest.approx(0.153125)  # from the vessel
    pid = runs["flatness-pid"][1]
    assert heol["rms_error_m"] < 0.02, heol["rms_error_m"]
    assert heol["rms_error_m"] < 0.75 * pid["rms_error_m"], (heol, pid)
    assert heol["actuator_limit_share"] < 0.05


def test_told_the_cg_at_base_link_the_heading_chatters(runs):
    _, told_right, spread_right = runs["heol"]
    _, told_zero, spread_zero = runs["cg at base_link"]
    assert spread_zero > 1.5 * spread_right, (spread_zero, spread_right)
    assert told_zero["rms_error_m"] > told_right["rms_error_m"]


def test_the_over_the_contract_file_runs_s3s_controller():
    # bench/s3_full_otter_plain_50hz.yaml is a copy of S3 (no scenario file inherits): its
    # controller must stay S3's, but for what its plant and rate change (the period, the
    # hold a plain driver does without, the full Otter's CG).
    s3 = load_scenario("s3_otter_figure8")
    bench = load_scenario(str(Path(__file__).resolve().parents[2] / "bench"
                              / "s3_full_otter_plain_50hz.yaml"))
    assert bench.controller.law_params == s3.controller.law_params
    assert bench.autopilot == s3.autopilot
    differ = {f.name for f in fields(s3.controller.guidance)
              if getattr(s3.controller.guidance, f.name)
              != getattr(bench.controller.guidance, f.name)}
    assert differ == {"period_s", "hold_beyond_rad", "cg_x_m"}
