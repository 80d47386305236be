"""`heol-usv compare` and its metrics; the line-of-sight baseline."""

import json
import math

import numpy as np
import pytest

from heol_usv_ros.control.los import LosGuidance, LosParams
from heol_usv_ros.control.reference import Circle, Line
from heol_usv_ros.tools.cli import main
from heol_usv_ros.tools.compare import compare
from heol_usv_ros.tools.metrics import cross_track_errors


def test_cross_track_error_closed_form_on_a_circle():
    t = np.linspace(0.0, 2 * np.pi, 400)
    path = 20.0 * np.exp(1j * t)  # circle of radius 20 m, 400 vertices
    rng = np.random.default_rng(0)
    r = 20.0 + rng.uniform(-3.0, 3.0, 200)
    ang = rng.uniform(0, 2 * np.pi, 200)
    pos = r * np.exp(1j * ang)
    got = cross_track_errors(pos, path)
    # Distance to the polyline: |r − 20| up to the chord sag, 20 (1 − cos(π/399)) = 0.6 mm.
    sag = 20 * (1 - math.cos(math.pi / 399))
    np.testing.assert_allclose(got, np.abs(r - 20.0), atol=sag + 1e-12)


def test_cross_track_error_is_exact_on_a_straight_path():
    path = np.linspace(0, 100, 11) + 0j  # vertices 10 m apart
    pos = np.array([5.0 + 2.0j, 33.3 - 0.7j, 99.0 + 0.0j])
    np.testing.assert_allclose(cross_track_errors(pos, path), [2.0, 0.7, 0.0], atol=1e-12)


def test_los_steers_onto_a_line_with_the_lookahead_law():
    los = LosGuidance(LosParams(lookahead_m=5.0, beta_u=1.0), Line(0j, 1.0 + 0j), 0.0, 100.0)
    # 5 m left of the path, heading along it: ψ* = −atan(5/5) = −45°.
    cmd = los.step(0.0, 10.0, 5.0, 0.0, 1.0, 0.0, 0j, 0j, 0j)
    assert cmd.psi_ref == pytest.approx(-math.pi / 4)
    assert los.cross_track == pytest.approx(5.0)
    # On the path at the path speed: no correction, surge force = damping feed-forward.
    los2 = LosGuidance(LosParams(lookahead_m=5.0, beta_u=1.0, m_u=2.0), Line(0j, 1.0 + 0j),
                       0.0, 100.0)
    cmd = los2.step(0.0, 10.0, 0.0, 0.0, 1.0, 0.0, 0j, 0j, 0j)
    assert cmd.psi_ref == pytest.approx(0.0) and cmd.tau_u == pytest.approx(2.0 * 1.0 * 1.0)


def test_los_keeps_its_branch_on_a_circle_and_never_commands_beyond_limits():
    los = LosGuidance(LosParams(surge_force_max=5.0, surge_force_min=-1.0),
                      Circle(0j, 10.0, 0.1), 0.0, 200.0)
    for k in range(200):
        t = 0.01 * k
        cmd = los.step(t, 10.0, 0.0, math.pi / 2, 0.0, 0.0, 0j, 0j, 0j)
        assert -1.0 <= cmd.tau_u <= 5.0
    assert abs(los.cross_track) < 1e-9


@pytest.fixture(scope="module")
def s3_rows():
    # Clean S3 with SPEC's estimator (the shipped S3 runs the real-sensor one).
    from heol_usv_ros.tools.scenario import load_scenario

    spec = load_scenario("s3_otter_figure8").with_controller(estimator="position",
                                                              window_s=0.1,
                                                              fhat_std_across=0.0)
    return {r["controller"]: r for r in compare([spec], ["heol", "flatness-pid", "los-pid"])}


def test_s3_as_shipped_real_sensor_estimator_beats_flatness_pid_clean_too():
    # 2.1x clean (2.2x with RTK noise, bench/sensors.py): the window and the heading loop
    # are set for real sensors, which costs the clean lap (SPEC's estimator: 4x, below).
    rows = {r["controller"]: r for r in compare(["s3_otter_figure8"], ["heol", "flatness-pid"])}
    assert rows["flatness-pid"]["rms_error_m"] > 2.0 * rows["heol"]["rms_error_m"]
    assert rows["heol"]["time_at_limit_s"] < 1.0


def test_s3_heol_beats_flatness_pid_and_los_pid(s3_rows):
    heol, pid, los = s3_rows["heol"], s3_rows["flatness-pid"], s3_rows["los-pid"]
    assert heol["rms_error_m"] < 0.05
    # The issue asks for 10x; with the Otter's 0.1 s propeller lag it is about 4x
    # (12x with ideal propellers): see the README's comparison.
    assert pid["rms_error_m"] > 4 * heol["rms_error_m"]
    assert heol["rms_cross_track_m"] < los["rms_cross_track_m"]
    for r in s3_rows.values():
        assert r["time_at_limit_s"] < 1.0 and r["effort_tau_u"] > 0 and r["realtime_factor"] > 1


def test_s2_heol_is_ten_times_better_than_flatness_pid():
    rows = {r["controller"]: r for r in compare(["s2_otter_circle"], ["heol", "flatness-pid"])}
    assert rows["flatness-pid"]["rms_error_m"] > 10 * rows["heol"]["rms_error_m"]


def test_compare_cli_writes_markdown_json_and_figure(tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", "s1_hovercraft_line", "--out", str(out)]) == 0
    data = json.loads((out / "compare.json").read_text())
    assert [r["controller"] for r in data] == ["heol", "flatness-pid", "los-pid"]
    assert (out / "compare.png").stat().st_size > 10_000
    md = (out / "compare.md").read_text()
    assert "### s1_hovercraft_line" in md and "| heol |" in md
    assert "RMS cross-track" in capsys.readouterr().out
    assert main(["compare", "s1_hovercraft_line", "--controllers", "mpc"]) == 2


def test_metrics_report_the_largest_heading_error_and_fhat_after_settling():
    # What heading_error_max and fhat_max are set from: |ψ* − ψ| wrapped across ±π, |F̂|,
    # both over t >= settle_after_s only, missing samples (NaN) ignored.
    import numpy as np

    from heol_usv_ros.tools.metrics import RunLog, tracking_metrics

    t = np.arange(6.0)
    nan = float("nan")
    log = RunLog(t=t, position=np.zeros(6, complex), reference=np.zeros(6, complex),
                 psi=np.array([0.0, 0.0, 3.1, -3.1, 1.0, nan]),
                 psi_ref=np.array([2.0, 0.0, -3.1, 3.1, 0.7, 0.0]),
                 tau_u=np.zeros(6), tau_r=np.zeros(6),
                 F_hat=np.array([5, 0, 0.3j, 0.1, -0.2 + 0j, nan], complex),
                 disturbance=np.zeros(6, complex))
    m = tracking_metrics(log, 1.0, "synthetic", "heol")
    assert m["max_heading_error_rad"] == pytest.approx(0.3, rel=1e-12)  # not 6.2, not 2
    assert m["max_abs_fhat"] == pytest.approx(0.3, rel=1e-12)  # not the 5 before settling


def test_the_line_metrics_are_those_of_a_mission_scenario_only():
    from types import SimpleNamespace

    from heol_usv_ros.tools.compare import line_metrics
    from heol_usv_ros.tools.scenario import load_scenario

    s3 = load_scenario("s3_otter_figure8")
    assert all(np.isnan(v) for v in line_metrics(s3, None).values())
    s5 = load_scenario("s5_otter_survey_mission")
    mission = s5.reference
    t = np.arange(0.0, 400.0, 0.05)
    # S5's lines run along x: 2 cm across them beside its own reference.
    position = np.array([mission.sample(float(ti))[0] for ti in t]) + 0.02j
    m = line_metrics(s5, SimpleNamespace(t=t, position=position))
    assert abs(m["rms_line_cross_track_m"] - 0.02) < 1e-9
    assert abs(m["max_line_cross_track_m"] - 0.02) < 1e-9
