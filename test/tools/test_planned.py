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
    along = cross_track_along(t, x + 0.03j, np.zeros_like(x), lines)  # on line 1, 3 cm off
    middle = (x >= 6.0) & (x <= 54.0)
    assert np.allclose(along[middle], 0.03) and np.isnan(along[~middle]).all()
    back = cross_track_along(t, x + 0.5j, np.full_like(x, math.pi), lines)
    assert np.isnan(back).all()  # a join back along line 1: not on it
    off = cross_track_along(t, x + 3j, np.zeros_like(x), lines)
    assert np.isnan(off).all()  # 3 m off (further than NEAR_M): not on it
    line2 = cross_track_along(t, (60 - x) + 10.05j, np.full_like(x, math.pi), lines)
    assert np.allclose(line2[middle[::-1]], 0.05)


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
