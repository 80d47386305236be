"""`heol-usv sweep`: identical tables across worker counts and backends, resume, failing
cases recorded, malformed campaigns refused in one line."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from heol_usv_ros.tools.sweep import cases, load_campaign, sweep

CAMPAIGN = {
    "name": "t",
    "scenarios": ["s1_hovercraft_line"],
    "controllers": ["heol", "flatness-pid"],
    "seeds": [1, 2],
    "set": {"duration_s": 3.0, "settle_after_s": 1.0},
    "axes": {"disturbances.noise.velocity_std": [0.0, 0.02],
             "disturbances.wind.gust_std": {"distribution": "uniform", "low": 0.0,
                                            "high": 10.0, "count": 2, "seed": 3}},
    "metrics": ["rms_error_m", "max_error_m"],
}


def _campaign(tmp_path, **changes):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({**CAMPAIGN, **changes}))
    return load_campaign(path)


def _table(rows):
    return [(r["id"], r["status"], r["rms_error_m"], r["max_error_m"]) for r in rows]


def test_same_table_with_one_and_two_workers_and_a_dask_cluster(tmp_path):
    c = _campaign(tmp_path)
    assert len(cases(c)) == 2 * 2 * 2 * 2
    one = sweep(c, tmp_path / "one", workers=1, progress=False)
    two = sweep(c, tmp_path / "two", workers=2, progress=False)
    assert all(r["status"] == "ok" for r in one)
    assert _table(one) == _table(two)
    assert (tmp_path / "one" / "results.csv").read_text().splitlines()[0].startswith("id,")
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        dask = sweep(c, tmp_path / "dask", dask=cluster.scheduler_address, progress=False)
    assert _table(one) == _table(dask)


def test_an_interrupted_campaign_resumes_without_redoing_finished_cases(tmp_path):
    c = _campaign(tmp_path)
    out = tmp_path / "run"
    full = sweep(c, out, workers=1, progress=False)
    lines = (out / "results.jsonl").read_text().splitlines()
    # As if interrupted: five cases done, the sixth cut mid-line.
    (out / "results.jsonl").write_text("\n".join(lines[:5]) + "\n" + lines[5][:20])
    again = sweep(c, out, workers=1, progress=False)
    after = (out / "results.jsonl").read_text().splitlines()
    assert len(after) == len(full)  # the 5 kept, then the 11 others (the cut one again)
    assert after[:5] == lines[:5]
    assert _table(again) == _table(full)
    done_ids = {json.loads(x)["id"] for x in lines[:5]}
    assert not done_ids & {json.loads(x)["id"] for x in after[5:]}


def test_a_failing_case_is_recorded_with_its_reason_and_the_campaign_goes_on(tmp_path):
    c = _campaign(tmp_path, axes={"disturbances.noise.velocity_std": [-1.0, 0.0]})
    rows = sweep(c, tmp_path / "f", workers=2, progress=False)
    bad = [r for r in rows if r["disturbances.noise.velocity_std"] == -1.0]
    good = [r for r in rows if r["disturbances.noise.velocity_std"] == 0.0]
    assert bad and all(r["status"] == "failed" and "velocity_std" in r["reason"]
                       and "\n" not in r["reason"] for r in bad)
    assert good and all(r["status"] == "ok" for r in good)
    assert "## Failed cases" in (tmp_path / "f" / "summary.md").read_text()


@pytest.mark.parametrize("changes,needle", [
    ({"controllers": ["mpc"]}, "controllers"),
    ({"axes": {"x.y": []}}, "axes.x.y"),
    ({"seeds": "one"}, "seeds"),
    ({"speed": 3}, "speed"),
    ({"metrics": ["happiness"]}, "metrics"),
])
def test_a_malformed_campaign_is_one_line_and_exit_2(tmp_path, changes, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({**CAMPAIGN, **changes}))
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "sweep", str(path),
                           "--out", str(tmp_path / "o")], capture_output=True, text=True,
                          timeout=120)
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and needle in lines[0], proc.stderr


def test_dask_address_that_does_not_answer_is_one_line(tmp_path):
    pytest.importorskip("distributed")
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(CAMPAIGN))
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "sweep", str(path),
                           "--out", str(tmp_path / "o"), "--dask", "tcp://127.0.0.1:9",
                           "--no-progress"], capture_output=True, text=True, timeout=120)
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and "--dask" in lines[0], proc.stderr


def test_one_at_a_time_scaled_and_polar_axes_resolve_to_the_scenario_numbers(tmp_path):
    import math

    from heol_usv_ros.tools.scenario import load_scenario

    base = load_scenario("s3_otter_figure8")
    c = _campaign(tmp_path, scenarios=["s3_otter_figure8"], design="one_at_a_time",
                  controllers=["heol"], seeds=[1],
                  axes={"controller.m_u": {"scale": [0.5, 2.0]},
                        "controller.actuator_lag_s+autopilot.actuator_lag_s":
                            {"scale": [0.0, 3.0]},
                        "disturbances.current": {"norm": [0.0, 0.4],
                                                 "toward_deg": [0, 90, 225]}})
    all_cases = cases(c)
    # The base case, then each axis alone: 2 + 2 + (1 + 3) levels.
    assert [len(x.levels) for x in all_cases] == [0] + [1] * 8
    assert len({x.id for x in all_cases}) == len(all_cases)
    data = {json.dumps(x.levels): x.data for x in all_cases}

    def by(levels):
        return data[json.dumps(levels)]

    assert by((("controller.m_u", 2.0),))["controller"]["m_u"] == 2.0 * base.controller.guidance.m_u
    lag = by((("controller.actuator_lag_s+autopilot.actuator_lag_s", 3.0),))
    assert lag["controller"]["actuator_lag_s"] == 3.0 * base.controller.guidance.actuator_lag_s
    assert lag["autopilot"]["actuator_lag_s"] == 3.0 * base.autopilot.actuator_lag_s > 0.0
    south_west = by((("disturbances.current", [round(0.4 * math.cos(math.radians(225)), 12),
                                               round(0.4 * math.sin(math.radians(225)), 12)]),))
    assert south_west["disturbances"]["current"] == pytest.approx([-0.2828427, -0.2828427])
    assert by((("disturbances.current", [0.0, 0.0]),))["disturbances"]["current"] == [0.0, 0.0]
    # The base case leaves the file's own numbers.
    assert "m_u" not in by(()).get("controller", {})


def test_summary_marks_a_case_held_at_a_limit_and_gives_a_verdict():
    from heol_usv_ros.tools.sweep import Axis, Campaign, summary

    axis = Axis("controller.m_u", (0.5, 2.0), scale=True)
    c = Campaign("t", ("s",), ("heol", "flatness-pid"), (axis,), (1,),
                 metrics=("rms_error_m",), thresholds={"rms_error_m": 0.05},
                 design="one_at_a_time")
    rows = [
        {"id": "a", "controller": "heol", "controller.m_u": 0.5, "rms_error_m": 0.02,
         "limit_share": 0.0, "status": "ok"},
        {"id": "b", "controller": "heol", "controller.m_u": 2.0, "rms_error_m": 0.08,
         "limit_share": 0.3, "status": "ok"},
        {"id": "c", "controller": "flatness-pid", "controller.m_u": 0.5, "rms_error_m": 0.04,
         "limit_share": 0.0, "status": "ok"},
        {"id": "d", "controller": "flatness-pid", "controller.m_u": 2.0, "rms_error_m": 0.06,
         "limit_share": 0.0, "status": "ok"},
    ]
    text = summary(c, rows)
    assert "| x2 | 0.08 / 0.08 (at a limit 30 %) | 0.06 / 0.06 |" in text
    assert "| x0.5 | 0.02 / 0.02 | 0.04 / 0.04 |" in text
    assert "worse at 1 level(s) (`controller.m_u` = x2)" in text
    assert "median flatness-pid / median HEOL = 1.00" in text  # 0.05 / 0.05
    assert "HEOL runs over 0.05: 1, of which 0 without" in text
    # Rows without the yaw authority's share (a campaign resumed across the change) say so.
    assert "4 of the rows were recorded before the yaw authority counted" in text
    for r in rows:
        r.update(actuator_limit_share=r["limit_share"], yaw_limit_share=0.0)
    assert "recorded before" not in summary(c, rows)


@pytest.mark.parametrize("path", sorted((Path(__file__).parents[2] / "config" / "campaigns")
                                        .glob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_campaign_expands_to_valid_scenarios(path):
    from heol_usv_ros.tools.scenario import scenario_from_dict

    c = load_campaign(path)
    all_cases = cases(c)
    assert len({x.id for x in all_cases}) == len(all_cases)
    # Each level of each axis builds a valid scenario.
    for x in {json.dumps(x.levels): x for x in all_cases}.values():
        scenario_from_dict(x.data, x.scenario)


def test_a_kept_row_without_its_levels_is_read_as_its_case_not_the_base(tmp_path):
    # Rows kept from another run (converted from results.csv, say) name their case by id;
    # a row that lost its axis values must still count at its level in the summary.
    c = _campaign(tmp_path)
    out = tmp_path / "run"
    full = sweep(c, out, workers=1, progress=False)
    stripped = [{k: v for k, v in r.items() if "." not in k} for r in full]
    (out / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in stripped))
    again = sweep(c, out, workers=1, progress=False)
    assert again == full
    kept = [json.loads(x) for x in (out / "results.jsonl").read_text().splitlines()]
    assert kept == full  # the file is mended too
