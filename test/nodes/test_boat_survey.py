"""A surveyor's run through the README's boat recipe on the wall clock (issue 35's
acceptance): `boat.launch.py namespace:=usv1 adapter:=gnss_odometry` against the VRX-style
stand-in (NavSatFix 10 Hz, Vector3Stamped fix velocity, Imu 50 Hz, RTK-grade noise, S3's
Otter and weather) powered on 5 m from the survey; a lawnmower with 10 m lanes sent in
WGS-84 20 s after power-on, a second survey mid-run, a 15 s pause and resume through
`~/pause` and `~/resume`, the end held; every mission setting at its default.

Measured on the boat's true position, as a surveyor would: off the planned lines over the
lines' middles (10 % cut at each end), the surge force in each join (mission, re-task,
resume), the hold at the end. HEOL_FULL_SURVEY=1 runs the issue's 60 m x 40 m survey
(about 9 minutes); by default (CI) a shorter one with the same events (about 8).
HEOL_SURVEY_DUMP=F.npz keeps the run's series, HEOL_SURVEY_LOG=F the launch output.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import test_boat_recipe as recipe
from conftest import REPO
from test_boat_launch import _arm
from test_launch import RUNNER, pytestmark  # noqa: F401 - skipped where launch is absent

from heol_usv_ros.contract.geodesy import fix_of_enu
from heol_usv_ros.tools.run import child_env

FULL = os.environ.get("HEOL_FULL_SURVEY") == "1"
NS = recipe.NS
if FULL:  # the issue's: 60 m x 40 m, 10 m lanes; then the same box, lanes 5 m over
    SURVEY_A = [(5, 0), (65, 0), (65, 10), (5, 10), (5, 20), (65, 20), (65, 30), (5, 30),
                (5, 40), (65, 40)]
    SURVEY_B = [(5, 5), (65, 5), (65, 15), (5, 15), (5, 25), (65, 25), (65, 35), (5, 35)]
    T_B, T_PAUSE, T_END = 150.0, 330.0, 900.0
else:
    SURVEY_A = [(5, 0), (45, 0), (45, 10), (5, 10), (5, 20), (45, 20)]
    SURVEY_B = [(5, 5), (45, 5), (45, 15), (5, 15)]
    T_B, T_PAUSE, T_END = 90.0, 160.0, 420.0
# The hold is measured over 60 s, 10 s after the survey's end (the bar).
MISSION_AFTER_S, PAUSE_S, HOLD_S = 20.0, 15.0, 70.0


def _lines(points):
    return [(complex(*points[i]), complex(*points[i + 1])) for i in range(0, len(points), 2)]


def _send(boat, points) -> float:
    from geometry_msgs.msg import PoseStamped

    path = boat.Path()
    path.header.frame_id = "wgs84"
    for e, n in points:
        lat, lon, _ = fix_of_enu(e, n, 0.0, recipe.ORIGIN)
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y = lon, lat
        path.poses.append(pose)
    boat.pub_mission.publish(path)
    return time.monotonic()


def _trigger(boat, executor, client) -> str:
    from std_srvs.srv import Trigger

    future = client.call_async(Trigger.Request())
    while not future.done():
        boat.run(executor, 0.05)
    assert future.result().success, future.result().message
    return future.result().message


@pytest.mark.long_realtime
@pytest.mark.xdist_group("survey")
def test_a_survey_re_tasked_paused_and_held_through_the_boat_recipe(ros_env, tmp_path):
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from heol_usv_interfaces.msg import MissionStatus
    from rclpy.executors import SingleThreadedExecutor
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    params = tmp_path / "my_boat.params.yaml"
    recipe._boat_params(params)
    env = {**child_env(), **ros_env}
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([str(REPO / "install" / "heol_usv_ros"),
                                                sys.prefix])
    # The launch output to a file, never a pipe: a pipe nobody reads during the run fills
    # (64 KB, about 280 s of this graph's log), launch blocks on it, stops reading its
    # nodes, and the most talkative node (the guidance) blocks in a log call: the boat
    # was no longer driven (the first 5 wall-clock surveys, read as a control failure).
    log_path = tmp_path / "launch.log"
    log = open(log_path, "w")  # noqa: SIM115 - closed after the launch ends
    launch = subprocess.Popen([sys.executable, str(RUNNER), "heol_usv_ros", "boat.launch.py",
                               f"params_file:={params}", f"namespace:={NS}",
                               "adapter:=gnss_odometry"], env=env, cwd=tmp_path,
                              stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    rclpy.init(args=[])
    out = ""
    try:
        boat = recipe.WallClockVrx(rclpy)
        # Powered on 5 m from the survey's first waypoint (the stand-in starts at 0, 0).
        yaw: list[tuple[float, float]] = []  # (wall time, τ_r)
        boat.node.create_subscription(
            WrenchStamped, "cmd/yaw_moment",
            lambda m: yaw.append((time.monotonic(), m.wrench.torque.z)), 10)
        surge: list[tuple[float, float]] = []
        boat.node.create_subscription(
            WrenchStamped, "cmd/surge_force",
            lambda m: surge.append((time.monotonic(), m.wrench.force.x)), 10)
        track: list[tuple[float, float, complex]] = []  # (monotonic, wall, true position)
        states: list[tuple] = []  # (monotonic, x, y, psi, u, v, r): HEOL_SURVEY_DUMP
        run = boat.run

        def run_and_track(executor, seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                run(executor, min(0.5, end - time.monotonic()))
                track.append((time.monotonic(), time.time(), complex(*boat.sim.state[:2])))
                states.append((time.monotonic(), *boat.sim.state[:6]))

        # The stand-in's own copy of the reference is not needed here, and parsing each
        # re-plan's in its publishing thread would stall its sensors: the references are
        # kept raw and read after the run (to tell when the reference is on a line), with
        # the trajectory node's mission/status (past a line's lead-in: along_line_m > 0).
        for sub in list(boat.node.subscriptions):
            if sub.topic_name.endswith("reference/trajectory"):
                boat.node.destroy_subscription(sub)
        refs: list[bytes] = []
        boat.node.create_subscription(MultiDOFJointTrajectory, "reference/trajectory",
                                      refs.append, QOS_LATCHED, raw=True)
        statuses: list[tuple[float, int, str, float]] = []  # (wall, line, state, along)
        boat.node.create_subscription(
            MissionStatus, "mission/status",
            lambda m: statuses.append((time.time(), m.line, m.state, m.along_line_m)),
            QOS_LATCHED)
        from std_srvs.srv import Trigger

        clients = {name: boat.node.create_client(Trigger, f"/{NS}/trajectory/{name}")
                   for name in ("pause", "resume")}
        executor = SingleThreadedExecutor()
        executor.add_node(boat.node)
        deadline = time.monotonic() + 60
        while not any(name.endswith("gnss_odometry") for _, name, _, _ in boat.diagnostics):
            assert time.monotonic() < deadline, "no /diagnostics from gnss_odometry"
            run(executor, 0.5)
        boat.velocity = True
        t_power = time.monotonic()
        while not all(c.service_is_ready() for c in clients.values()):
            assert time.monotonic() < deadline + 60, "no ~/pause, ~/resume services"
            run(executor, 0.1)
        for name in ("guidance", "autopilot"):
            _arm(boat.node, executor, f"{NS}/{name}")
        run_and_track(executor, MISSION_AFTER_S - (time.monotonic() - t_power))
        events = {"mission": _send(boat, SURVEY_A)}
        run_and_track(executor, T_B - MISSION_AFTER_S)
        events["re-task"] = _send(boat, SURVEY_B)
        run_and_track(executor, T_PAUSE - T_B)
        events["pause"] = time.monotonic()
        _trigger(boat, executor, clients["pause"])
        run_and_track(executor, PAUSE_S)
        events["resume"] = time.monotonic()
        _trigger(boat, executor, clients["resume"])
        # Until the trajectory node says it holds the last waypoint (its /diagnostics).
        deadline = time.monotonic() + T_END - T_PAUSE - PAUSE_S
        seen = len(boat.diagnostics)
        while time.monotonic() < deadline and not any(
                name.endswith("trajectory") and "holding" in msg
                for _, name, _, msg in boat.diagnostics[seen:]):
            run_and_track(executor, 1.0)
        t_hold = time.monotonic()
        run_and_track(executor, HOLD_S)
        if os.environ.get("HEOL_SURVEY_DUMP"):  # everything, for a look afterwards
            np.savez(os.environ["HEOL_SURVEY_DUMP"], states=np.array(states),
                     surge=np.array(surge), yaw=np.array(yaw),
                     events=np.array([events[k] for k in ("mission", "re-task", "pause",
                                                           "resume")]),
                     wall_minus_monotonic=time.time() - time.monotonic(),
                     refs=np.array(refs, dtype=object))
        # Off the planned lines over their middles (the lines of the survey in force), when
        # the reference is on one past its lead-in (not a join running beside a line).
        reference = _reference_in_force(refs)
        off = []
        for t, wall, z in track:
            ref = reference(wall)
            if ref is None or not _past_lead_in(statuses, wall):
                continue
            line = _line_of(ref, _lines(SURVEY_A if t < events["re-task"] else SURVEY_B))
            if line is not None:
                a, d = line
                off.append(abs(((z - a) * d.conjugate()).imag))
        off = np.array(off)
        joins = {}
        for name in ("mission", "re-task", "resume"):
            f = [u for t, u in surge if events[name] <= t <= events[name] + 40.0]
            joins[name] = (max(f), min(f))
        goal = complex(*SURVEY_B[-1])
        hold = np.array([abs(z - goal) for t, _, z in track if t >= t_hold + 10.0])
        tau_max = boat_yaw_limit(params)
        held = [abs(r) >= 0.999 * tau_max for t, r in yaw if t >= t_hold]
        limit = boat.surge_limit
        print(f"survey through the boat recipe ({'full' if FULL else 'short'}): "
              f"off the lines over their middles {np.sqrt(np.mean(off ** 2)) * 100:.2f} cm "
              f"RMS, {off.max() * 100:.2f} cm max ({len(off)} samples); joins (largest, "
              f"least surge force [N] of {limit}): "
              + ", ".join(f"{k} {v[0]:.1f} / {v[1]:.1f}" for k, v in joins.items())
              + f"; hold {hold.mean():.3f} m mean, {hold.max():.3f} max, yaw moment at its "
              f"limit {np.mean(held) * 100:.0f} % of the time")
        assert len(off) > 60
        assert np.sqrt(np.mean(off ** 2)) <= 0.03 and off.max() <= 0.15
        for name, (most, least) in joins.items():
            # At most 60 % of the surge limit, never astern (astern_below_mps: the boat
            # turns toward an aft q instead of backing while its reference moves).
            assert most <= 0.6 * limit and least >= 0.0, (name, most, least)
        assert hold.mean() <= 0.2 and np.mean(held) < 0.1
    except AssertionError as failure:
        os.killpg(launch.pid, signal.SIGINT)
        out = recipe._finished(launch, log, log_path)
        if os.environ.get("HEOL_SURVEY_LOG"):
            with open(os.environ["HEOL_SURVEY_LOG"], "w") as f:
                f.write(out)
        said = "\n".join(line for line in out.splitlines() if "WARN" in line or "ERROR" in line)
        raise AssertionError(f"{failure}\n{said[-3000:]}") from None
    finally:
        rclpy.try_shutdown()
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
        if not out:
            out = recipe._finished(launch, log, log_path)
    assert launch.returncode == 0, out[-3000:]
    assert "Traceback" not in out, out[-3000:]


def _reference_in_force(raw: list[bytes]):
    """wall time [s] -> the reference's position [m] then (the newest message that had
    started), or None before the first."""
    from rclpy.serialization import deserialize_message
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    refs = []
    for data in raw:
        msg = deserialize_message(data, MultiDOFJointTrajectory)
        t0 = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9
                      for p in msg.points]) + t0
        z = np.array([complex(p.transforms[0].translation.x, p.transforms[0].translation.y)
                      for p in msg.points])
        refs.append((t0, t, z))
    refs.sort(key=lambda r: r[0])

    def at(wall: float):
        started = [r for r in refs if r[0] <= wall]
        if not started:
            return None
        _, t, z = started[-1]
        i = min(int(np.searchsorted(t, wall)), len(t) - 1)
        return z[i]

    return at


def _past_lead_in(statuses, wall: float) -> bool:
    before = [s for s in statuses if s[0] <= wall]
    return bool(before) and before[-1][2] == "running" and before[-1][3] > 0.0


def _line_of(ref: complex, lines, tol_m: float = 0.05):
    """(a, unit d) of the line whose middle (10 % cut at each end) the reference is on."""
    for a, b in lines:
        d = (b - a) / abs(b - a)
        w = (ref - a) * d.conjugate()
        if abs(w.imag) <= tol_m and 0.1 * abs(b - a) <= w.real <= 0.9 * abs(b - a):
            return a, d
    return None


def boat_yaw_limit(params) -> float:
    import yaml

    data = yaml.safe_load(params.read_text())
    return float(data["/**/autopilot"]["ros__parameters"]["yaw_moment_max"])
