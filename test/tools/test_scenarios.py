"""The paper's scenarios reproduced offline, and the `heol-usv simulate` command."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
import yaml

from heol_usv_ros.config_files import resolve_scenario_path
from heol_usv_ros.tools.cli import main
from heol_usv_ros.tools.metrics import tracking_metrics
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline


def _metrics(name, law):
    s = load_scenario(name).with_law(law)
    return tracking_metrics(run_offline(s), s.settle_after_s, s.name, law)


@pytest.fixture(scope="module")
def s2_results():
    return {law: _metrics("s2_otter_circle", law) for law in ("heol", "heol-riachy", "pd", "pid")}


@pytest.mark.parametrize("law", ["heol", "heol-riachy"])
def test_s1_estimate_converges_to_the_wind_and_error_vanishes(law):
    m = _metrics("s1_hovercraft_line", law)
    fx, fy = m["fhat_mean_last10s"]
    assert abs(fy + 50.0) < 0.5 and abs(fx) < 0.5
    assert m["max_error_m"] < 0.01
    assert m["disturbance_mean_last10s"] == [0.0, -50.0]


@pytest.mark.parametrize("law", ["heol", "heol-riachy"])
def test_s2_rms_error_after_60s(s2_results, law):
    assert s2_results[law]["rms_error_m"] < 0.1


def test_s2_baselines_are_much_worse(s2_results):
    heol = s2_results["heol"]["rms_error_m"]
    assert s2_results["pid"]["rms_error_m"] >= 5 * heol
    assert s2_results["pd"]["rms_error_m"] > 10.0  # tens of metres without F̂
    assert 0.3 < s2_results["pid"]["rms_error_m"] < 3.0  # about 1 m (SPEC §6)


def test_cli_writes_metrics_and_figures_and_is_deterministic(tmp_path, capsys):
    for run in ("a", "b"):
        assert main(["simulate", "s1_hovercraft_line", "--out", str(tmp_path / run)]) == 0
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert a == b
    for key in ("scenario", "controller", "rms_error_m", "max_error_m", "final_error_m",
                "fhat_mean_last10s", "disturbance_mean_last10s"):
        assert key in a
    assert a["scenario"] == "s1_hovercraft_line" and a["controller"] == "heol"
    names = {p.name for p in (tmp_path / "a").glob("*.png")}
    assert {"trajectory.png", "errors.png", "estimates.png", "heading.png",
            "commands.png"} <= names
    assert "RMS error" in capsys.readouterr().out


@pytest.mark.parametrize("patch,key", [
    ("vessel:\n  model: reduced\n  a: 1\n  beta_u: -3\n  beta_v: 1\n  gamma: 1\n",
     "vessel.beta_u"),
    ("controller:\n  Kp: -1\n", "controller.Kp"),
    ("controller:\n  window: 0.2\n", "controller.window"),
    ("reference:\n  type: circle\n  radius: 20\n", "reference.omega"),
    ("duration: 3\n", "duration"),
    ("vessel: [1, 2\n", "malformed YAML"),
])
def test_malformed_scenario_is_one_line_naming_the_key_exit_2(tmp_path, patch, key):
    data = yaml.safe_load(resolve_scenario_path("s1_hovercraft_line").read_text())
    try:
        override = yaml.safe_load(patch)
    except yaml.YAMLError:
        override = None
    path = tmp_path / "bad.yaml"
    if override is None:
        path.write_text(patch)
    else:
        data.update(override)
        path.write_text(yaml.safe_dump(data))
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "simulate", str(path),
                           "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert proc.returncode == 2
    err = proc.stderr.strip()
    assert len(err.splitlines()) == 1 and key in err, err
    assert str(path) in err


def test_missing_scenario_file_is_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "simulate",
                           str(tmp_path / "nope.yaml")], capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert "cannot read" in proc.stderr


def _s2_with_dropout(policy, probability=0.1):
    from dataclasses import replace

    from sim_node.environment import Dropout

    s = load_scenario("s2_otter_circle")
    s = s.with_plant(environment=replace(s.environment, dropout=Dropout(probability, seed=1)))
    g = s.with_controller(gap_policy=policy).controller.make()
    return tracking_metrics(run_offline(s, g), s.settle_after_s, s.name, "heol"), g


def test_s2_with_10_percent_of_odometry_lost_stays_below_twice_the_bar():
    m, g = _s2_with_dropout("bridge")
    assert m["rms_error_m"] < 2 * 0.1, m
    # About 1 sample in 10 lost: most are single (bridged), the rest restart the window.
    assert 800 < g.law.bridged < 1200 and 50 < g.law.restarts < 200


def test_spec_literal_restart_policy_is_what_breaks_under_dropout():
    # Why the default departs from SPEC §4's wording: F̂ = 0 during each refill.
    restart, _ = _s2_with_dropout("restart")
    hold, _ = _s2_with_dropout("hold")
    bridge, _ = _s2_with_dropout("bridge")
    assert restart["rms_error_m"] > 10.0
    assert bridge["rms_error_m"] < hold["rms_error_m"] < 2 * 0.1


def test_dropout_probability_is_validated(tmp_path):
    from heol_usv_ros.validation import ConfigError

    data = yaml.safe_load(resolve_scenario_path("s2_otter_circle").read_text())
    data["disturbances"]["dropout"] = {"probability": 1.5}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError, match="disturbances.dropout.probability"):
        load_scenario(str(path))


@pytest.mark.parametrize("name", ["s3_otter_figure8", "s4_otter_survey"])
def test_otter_scenarios_track_within_5_cm_and_never_command_beyond_the_thrusters(name):
    s = load_scenario(name)
    log = run_offline(s)
    m = tracking_metrics(log, s.settle_after_s, s.name, "heol")
    assert m["rms_error_m"] < 0.05, m  # S3: after the first lap
    th = s.vessel.thrusters
    assert log.thrust.shape == (log.t.size, 2)
    assert np.all((log.thrust >= th.thrust_min_n) & (log.thrust <= th.thrust_max_n))
    assert np.all(np.isfinite(log.thrust))


def test_s3_needs_the_actuator_lag_in_the_estimator():
    # Without it, F̂ and w chase each other through the 0.1 s propeller lag (SPEC's
    # position estimator; the velocity one integrates the lag exactly, the same need).
    # The heading reach keeps the chase from running away: 8.9x (4.1 cm), 24x without it.
    # SPEC's heading loop (§5's PD, no lead, the reach at the yaw bound), as this was run
    # before issue 19's heading loop.
    s = load_scenario("s3_otter_figure8")
    s = replace(s, autopilot=replace(s.autopilot, type="pd")).with_controller(
        estimator="position", window_s=0.1, fhat_std_across=0.0, heading_lead_s=0.0,
        hull_fit_s=0.0,
        heading_reach_rad=s.autopilot.heading_error_max)
    rms = {}
    for lag in (0.0, 0.1):
        s_lag = s.with_controller(actuator_lag_s=lag)
        rms[lag] = tracking_metrics(run_offline(s_lag), s.settle_after_s, s.name,
                                    "heol")["rms_error_m"]
    assert rms[0.0] > 5 * rms[0.1], rms
    assert rms[0.1] == pytest.approx(0.004600813264933892, rel=1e-9)  # SPEC's, unchanged


@pytest.mark.parametrize("seed", [7, 19])
def test_s3_as_shipped_with_rtk_noise_meets_issue_10(seed):
    # S3 plus only the RTK noise block: <= 1.5 cm on lap 2 and a propeller at a limit
    # < 5 % of it. Seeds 7 and 19 were the two worst of twenty for the earlier heading loop
    # (1.92 and 1.98 cm: psi* swinging where little thrust is needed, near t = 328 s).
    from dataclasses import replace

    from heol_usv_ros.tools.compare import run_metrics
    from sim_node.environment import Noise

    s = load_scenario("s3_otter_figure8")
    noise = Noise(position_std=0.02, heading_std=np.radians(0.3), velocity_std=0.03,
                  yaw_rate_std=0.01, seed=seed)
    s = s.with_plant(environment=replace(s.environment, noise=noise))
    m = run_metrics(s, "heol", run_offline(s))
    assert m["rms_error_m"] <= 0.015, m
    # The propellers at a limit under 5 % of the window (limit_share also counts the
    # heading error beyond heading_error_max: about 6 % here).
    assert m["actuator_limit_share"] < 0.05, m


def test_s3_told_half_the_mass_gains_from_the_hull_fit():
    # Told m_u x 0.5, F̂ carries half the thrust the cruise takes, fixed in the hull; its
    # lag T/2 on a turn leaves a force across the track (control/hull_fixed.py). The fit
    # carries it over the lag: clean S3, the error on lap 2 with the fit against without
    # (2.21 -> 1.88 cm; what stays is the phase the mismatch adds to the loop itself).
    s = load_scenario("s3_otter_figure8")
    s = s.with_controller(m_u=0.5 * s.controller.guidance.m_u)
    rms = {fit: tracking_metrics(run_offline(s.with_controller(hull_fit_s=fit)),
                                 s.settle_after_s, s.name, "heol")["rms_error_m"]
           for fit in (0.0, 60.0)}
    assert rms[60.0] < 0.9 * rms[0.0], rms
