"""`heol-usv analyze` against the lines the user planned (issue 35, item 5): each mission
of the bag (odom metres or WGS-84 through gnss/datum) read back as its lines; cross-track
only while the boat runs along a line's middle (a join back along it, a turn, a boat 3 m
off do not count); time outside the survey area."""

from __future__ import annotations

import math

import numpy as np
import pytest

from heol_usv_ros.contract.geodesy import Datum, fix_of_enu
from heol_usv_ros.tools.metrics import RunLog
from heol_usv_ros.tools.planned import (
    PlannedMission,
    course_over_ground,
    cross_track_along,
    lines_of,
    mission_metrics,
    planned_missions,
)

LAWNMOWER = [0j, 60 + 0j, 60 + 10j, 10j]


def _log(t, z, psi) -> RunLog:
    n = len(t)
    nan = np.full(n, np.nan)
    return RunLog(np.asarray(t, float), np.asarray(z, complex), nan.astype(complex),
                  np.asarray(psi, float), nan, nan, nan, nan.astype(complex),
                  nan.astype(complex))


def test_only_running_along_a_lines_middle_counts():
    lines, survey = lines_of(LAWNMOWER)
    assert survey and lines == ((0j, 60 + 0j), (60 + 10j, 10j))
    x = np.linspace(0.0, 60.0, 601)
    t = np.arange(x.size) * 0.1
    along = cross_track_along(t, x + 0.03j, lines)  # on line 1, 3 cm off
    middle = (x >= 6.0) & (x <= 54.0)
    assert np.allclose(along[middle], 0.03) and np.isnan(along[~middle]).all()
    back = cross_track_along(t, x[::-1] + 0.5j, lines)
    assert np.isnan(back).all()  # a join back along line 1: not on it
    off = cross_track_along(t, x + 3j, lines)
    assert np.isnan(off).all()  # 3 m off (further than NEAR_M): not on it
    line2 = cross_track_along(t, (60 - x) + 10.05j, lines)
    assert np.allclose(line2[middle[::-1]], 0.05)
    held = cross_track_along(t, np.full_like(x, 30.0) + 0.01j, lines)
    assert np.isnan(held).all()  # at rest on the line: no course, not running along it


def test_a_boat_crabbing_along_its_line_is_on_it():
    # 30 degrees of crab into a cross current: the heading is not the course.
    x = np.linspace(0.0, 60.0, 601)
    t = np.arange(x.size) * 0.1
    lines = lines_of(LAWNMOWER)[0]
    along = cross_track_along(t, x + 0.02j, lines)
    assert np.isfinite(along[(x >= 6.0) & (x <= 54.0)]).all()
    # the course over ground of a straight run at 1 m/s, 45 degrees: exact
    z = (1 + 1j) / math.sqrt(2) * t
    assert np.allclose(course_over_ground(t, z), math.pi / 4)
    assert np.isnan(course_over_ground(t, np.zeros_like(z))).all()


def test_mission_metrics_per_mission_and_outside_the_area():
    t = np.arange(0.0, 100.0, 0.1)
    z = np.where(t < 50, t * 1.2 + 0.02j, 70.0 + 5j)  # along line 1, then 10 m beyond it
    m = mission_metrics(_log(t, z, np.zeros_like(t)),
                        [PlannedMission(0.0, lines_of(LAWNMOWER)[0], True),
                         PlannedMission(80.0, (), False)])  # a hold at 80 s ends it
    assert len(m) == 1 and m[0]["t_end_s"] == 80.0
    assert m[0]["rms_cross_track_m"] == pytest.approx(0.02)
    assert m[0]["max_outside_area_m"] == pytest.approx(10.0)
    beyond = (t < 80.0) & (z.real > 60.0)
    assert m[0]["outside_area_s"] == pytest.approx(0.1 * beyond.sum())


def test_missions_are_read_back_from_a_bag_in_wgs84_and_odom(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    T = ts.types
    datum = Datum(48.38, -4.49, 0.0)

    def header(sec, frame):
        return T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
            sec=sec, nanosec=0), frame_id=frame)

    def path(sec, frame, pts):
        poses = [T["geometry_msgs/msg/PoseStamped"](
            header=header(sec, frame), pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
            for x, y in pts]
        return T["nav_msgs/msg/Path"](header=header(sec, frame), poses=poses)

    wgs = []
    for z in LAWNMOWER:
        lat, lon, _ = fix_of_enu(z.real, z.imag, 0.0, datum)
        wgs.append((lon, lat))
    fix = T["sensor_msgs/msg/NavSatFix"](
        header=header(1, "gps"), status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1),
        latitude=datum[0], longitude=datum[1], altitude=datum[2],
        position_covariance=np.zeros(9), position_covariance_type=0)
    bag = tmp_path / "missions"
    with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.SQLITE3) as w:
        c_datum = w.add_connection("/usv1/gnss/datum", "sensor_msgs/msg/NavSatFix",
                                   typestore=ts)
        c_mission = w.add_connection("/usv1/mission", "nav_msgs/msg/Path", typestore=ts)
        w.write(c_datum, 1 * 10**9, ts.serialize_cdr(fix, "sensor_msgs/msg/NavSatFix"))
        w.write(c_mission, 20 * 10**9, ts.serialize_cdr(path(20, "wgs84", wgs),
                                                        "nav_msgs/msg/Path"))
        w.write(c_mission, 90 * 10**9, ts.serialize_cdr(
            path(90, "odom", [(0, 0), (30, 0), (30, 30)]), "nav_msgs/msg/Path"))
    got = planned_missions(bag, "usv1")
    assert [m.t_s for m in got] == [20.0, 90.0]
    assert got[0].survey and len(got[0].lines) == 2
    for (a, b), (a0, b0) in zip(got[0].lines, lines_of(LAWNMOWER)[0]):
        assert abs(a - a0) < 1e-6 and abs(b - b0) < 1e-6  # WGS-84 back to odom metres
    assert not got[1].survey and got[1].lines == ((0j, 30 + 0j), (30 + 0j, 30 + 30j))


def test_a_bag_without_missions_has_none(tmp_path):
    # rosbags reads every topic for an empty list of connections: analyze failed on any
    # bag without a mission topic (AttributeError on a trajectory's `poses`).
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    bag = tmp_path / "none"
    with Writer(bag, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.SQLITE3) as w:
        c = w.add_connection("/reference/path", "nav_msgs/msg/Path", typestore=ts)
        w.write(c, 10**9, ts.serialize_cdr(ts.types["nav_msgs/msg/Path"](
            header=ts.types["std_msgs/msg/Header"](
                stamp=ts.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0),
                frame_id="odom"), poses=[]), "nav_msgs/msg/Path"))
    assert planned_missions(bag, "") == []


def test_each_missions_join_runs_to_its_first_sample_on_a_line(tmp_path):
    # The boat comes in from 5 m off line 1 (a straight approach, x = 7 m .. 10 m), on the
    # line from t = 10 s; its surge force a known profile: the join's extremes are those of
    # the profile before 10 s, whatever comes after.
    t = np.arange(0.0, 40.0, 0.1)
    approach = t < 10.0
    x = np.where(approach, 7.0 + 0.3 * t, 10.0 + 1.5 * (t - 10.0))
    y = np.where(approach, 5.0 * (1.0 - t / 10.0), 0.01)
    psi = np.where(approach, math.atan2(-0.5, 0.3), 0.0)
    tau_u = np.where(approach, 40.0 + 60.0 * np.sin(t), 200.0)  # 100 N peak, -20 N least
    log = _log(t, x + 1j * y, psi)
    log.tau_u = tau_u
    log.reference = x + 0j
    missions = [PlannedMission(0.0, lines_of(LAWNMOWER)[0], True)]
    (m,) = mission_metrics(log, missions)
    first = t[~approach][0]
    assert m["join_s"] == pytest.approx(first)
    assert m["join_max_tau_u"] == pytest.approx(tau_u[approach].max())
    assert m["join_min_tau_u"] == pytest.approx(tau_u[approach].min())
    assert m["join_max_tau_u"] < 200.0  # the line's 200 N not counted
    # never on a line: the whole mission is its join
    (never,) = mission_metrics(_log(t, x + 30j, psi), missions)
    assert never["join_s"] == pytest.approx(t[-1])
    from heol_usv_ros.tools.planned import mission_figures

    (path,) = mission_figures(log, missions, [m], tmp_path)
    assert path.name == "mission_1.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_analyze_writes_a_figure_per_mission_and_reports_its_join(tmp_path):
    import json
    import subprocess
    import sys

    from foreign_bag import write_foreign_bag

    from heol_usv_ros.tools.scenario import load_scenario
    from heol_usv_ros.tools.simulate import run_offline

    s = load_scenario("s1_hovercraft_line")  # the line y = 0 from x = 0 to 80; 10 m off
    log = run_offline(s)
    bag = tmp_path / "bag"
    write_foreign_bag(bag, s, log, missions=[(0.0, "odom", [(0.0, 0.0), (80.0, 0.0)])])
    out = tmp_path / "analysis"
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "analyze",
                           str(bag), "--out", str(out)], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "join" in proc.stdout and "mission 1 (route, 1 line," in proc.stdout
    assert (out / "mission_1.png").read_bytes()[:4] == b"\x89PNG"
    (m,) = json.loads((out / "metrics.json").read_text())["missions"]
    # The join by its definition, from the log: the first sample within 2.5 m of the line,
    # over its middle (8..72 m), its course over ground (positions 0.5 s either side, the
    # log's 100 Hz) within 20 degrees of the line's.
    p = log.position
    course = np.full(p.shape, np.nan)
    course[50:-50] = np.angle(p[100:] - p[:-100])
    with np.errstate(invalid="ignore"):
        on = ((np.abs(p.imag) < 2.5) & (p.real >= 8.0) & (p.real <= 72.0)
              & (np.abs(course) < math.radians(20.0)))
    first = int(np.argmax(on))
    assert on.any() and first > 0
    assert m["join_s"] == pytest.approx(log.t[first] - log.t[0], abs=1e-6)
    assert m["join_max_tau_u"] == pytest.approx(float(log.tau_u[:first].max()), rel=1e-9)
    assert m["join_min_tau_u"] == pytest.approx(float(log.tau_u[:first].min()), rel=1e-9)


def test_a_resume_and_a_re_plan_are_read_from_the_trajectory_nodes_diagnostics(tmp_path):
    # The trajectory node reports paused at 0.5 and 1 s, running from 1.5 s (a resume then:
    # the first running report after a paused one), and its re-plan count goes up at 2.5 s:
    # each is joined like a mission's start, to the first sample back on the line (the
    # same sample the mission's own join ends at, since the boat joins later than both).
    import json
    import subprocess
    import sys

    from foreign_bag import write_foreign_bag

    from heol_usv_ros.tools.planned import restarts_of
    from heol_usv_ros.tools.scenario import load_scenario
    from heol_usv_ros.tools.simulate import run_offline

    s = load_scenario("s1_hovercraft_line")
    log = run_offline(s)
    bag = tmp_path / "bag"
    states = [(0.2, "running", 0), (0.5, "paused", 0), (1.0, "paused", 0),
              (1.5, "running", 0), (2.0, "running", 0), (2.5, "running", 1),
              (3.0, "running", 1), (30.0, "holding", 1)]
    write_foreign_bag(bag, s, log, missions=[(0.0, "odom", [(0.0, 0.0), (80.0, 0.0)])],
                      states=states)
    assert restarts_of(bag) == [(1.5, "resume"), (2.5, "re-plan")]
    assert restarts_of(bag, "usv9") == []  # another vessel's node
    proc = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "analyze",
                           str(bag), "--json"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (m,) = json.loads(proc.stdout)["missions"]
    t_on = m["t_start_s"] + m["join_s"]  # the first sample on the line
    assert t_on > 2.5
    assert [(r["t_s"], r["kind"]) for r in m["restarts"]] == [(1.5, "resume"),
                                                              (2.5, "re-plan")]
    for r in m["restarts"]:
        assert r["join_s"] == pytest.approx(t_on - r["t_s"], abs=1e-6)
        after = (log.t >= r["t_s"]) & (log.t < t_on - 1e-9)
        assert r["join_max_tau_u"] == pytest.approx(float(log.tau_u[after].max()), rel=1e-9)
        assert r["join_min_tau_u"] == pytest.approx(float(log.tau_u[after].min()), rel=1e-9)
    table = subprocess.run([sys.executable, "-m", "heol_usv_ros.tools.cli", "analyze",
                            str(bag)], capture_output=True, text=True, timeout=300).stdout
    assert "resume at 1.5 s" in table and "re-plan at 2.5 s" in table
