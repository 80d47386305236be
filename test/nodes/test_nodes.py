"""Installed nodes started alone: a vessel written here drives them over the contract only."""

from __future__ import annotations

import math
import signal
import subprocess
import time

import pytest
from conftest import REPO
from service_calls import call

PARAMS_S1 = REPO / "config" / "s1_hovercraft_line.params.yaml"


class ContractVessel:
    """A hovercraft written against the topic contract only (no project code), stepped in
    lockstep: publish odom(t_k), wait for both commands stamped t_k, integrate."""

    def __init__(self, rclpy, odom_reliability=None):
        from builtin_interfaces.msg import Duration, Time
        from geometry_msgs.msg import Transform, Twist, WrenchStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

        self.rclpy = rclpy
        self.Time, self.Odometry = Time, Odometry
        self.node = rclpy.create_node("contract_vessel")
        reliable = QoSProfile(depth=20, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        odom_qos = reliable if odom_reliability is None else QoSProfile(
            depth=20, reliability=odom_reliability)
        self.pub_odom = self.node.create_publisher(Odometry, "odom", odom_qos)
        self.pub_ref = self.node.create_publisher(MultiDOFJointTrajectory,
                                                  "reference/trajectory", latched)
        self.surge, self.yaw = {}, {}
        self.node.create_subscription(WrenchStamped, "cmd/surge_force", lambda m: self.surge.
                                      __setitem__(self._ns(m.header.stamp), m.wrench.force.x),
                                      reliable)
        self.node.create_subscription(WrenchStamped, "cmd/yaw_moment", lambda m: self.yaw.
                                      __setitem__(self._ns(m.header.stamp), m.wrench.torque.z),
                                      reliable)
        # Reference x* = 2t, y* = 0 for 200 s, one point every 0.1 s: long enough for any
        # wait on /diagnostics (the vessel's time runs on while a test waits for a report,
        # faster than the wall clock; 40 s ran out once and the boat passed the end).
        ref = MultiDOFJointTrajectory()
        ref.header.frame_id = "odom"
        ref.joint_names = ["base_link"]
        for k in range(2001):
            t = 0.1 * k
            tf, vel, acc = Transform(), Twist(), Twist()
            tf.translation.x = 2.0 * t
            tf.rotation.w = 1.0
            vel.linear.x = 2.0
            ns = round(t * 1e9)
            ref.points.append(MultiDOFJointTrajectoryPoint(
                transforms=[tf], velocities=[vel], accelerations=[acc],
                time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9)))
        self.pub_ref.publish(ref)
        self.ref = ref
        self.state = [0.0, 10.0, 0.0, 0.0, 0.0, 0.0]  # x, y, psi, u, v, r
        self.k = 0  # steps done: time goes on across calls of run()
        self.surge_log: list[float] = []  # the surge force applied at each step

    @staticmethod
    def _ns(stamp) -> int:
        return stamp.sec * 10**9 + stamp.nanosec

    def publish(self, ns: int) -> None:
        x, y, psi, u, v, r = self.state
        m = self.Odometry()
        m.header.stamp = self.Time(sec=ns // 10**9, nanosec=ns % 10**9)
        m.header.frame_id, m.child_frame_id = "odom", "base_link"
        m.pose.pose.position.x, m.pose.pose.position.y = x, y
        m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(psi / 2), math.cos(psi / 2)
        m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z = u, v, r
        self.pub_odom.publish(m)

    def integrate(self, tau_u: float, tau_r: float, h: float, substeps: int = 20) -> None:
        beta, gamma, wind = 10.0, 5.0, (0.0, -50.0)
        dt = h / substeps
        for _ in range(substeps):
            x, y, psi, u, v, r = self.state
            c, s = math.cos(psi), math.sin(psi)
            du = tau_u + v * r - beta * u + (wind[0] * c + wind[1] * s)
            dv = -u * r - beta * v + (-wind[0] * s + wind[1] * c)
            dr = tau_r - gamma * r
            self.state = [x + dt * (u * c - v * s), y + dt * (u * s + v * c), psi + dt * r,
                          u + dt * du, v + dt * dv, r + dt * dr]

    def run(self, executor, seconds: float, h: float = 0.01) -> list[tuple[float, float]]:
        errors = []
        first = self.k
        for k in range(first, first + int(round(seconds / h)) + 1):
            self.k = k + 1
            ns = round(k * h * 1e9)
            self.publish(ns)
            t_pub = t_resend = time.monotonic()
            while not (ns in self.surge and ns in self.yaw):
                executor.spin_once(timeout_sec=0.01)
                if time.monotonic() - t_resend > 0.5:
                    t_resend = time.monotonic()
                    self.publish(ns)
                assert time.monotonic() - t_pub < (30.0 if k == first else 5.0), \
                    f"no commands for t={k * h:.2f} s"
            t = k * h
            errors.append((t, math.hypot(2.0 * t - self.state[0], self.state[1])))
            self.surge_log.append(self.surge[ns])
            self.integrate(self.surge.pop(ns), self.yaw.pop(ns), h)
        return errors


def _start(installed, name, env, params=PARAMS_S1, extra=()):
    return subprocess.Popen([str(installed(name)), "--ros-args", "--params-file", str(params),
                             *extra], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def _stop(procs):
    for p in procs:
        p.send_signal(2)
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:  # where it is stuck (faulthandler), then kill
            p.send_signal(signal.SIGUSR1)
            time.sleep(1.0)
            p.kill()
            p.wait()


def _end(rclpy, vessel, procs) -> None:
    """Tear down a contract-vessel test: the vessel (its latched reference must not outlive
    the test), rclpy, then the nodes, which must all exit 0."""
    vessel.node.destroy_node()
    rclpy.try_shutdown()
    _stop(procs)
    for p in procs:
        assert p.returncode == 0, p.stdout.read()


def _set(rclpy, node, executor, target: str, **values):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    req = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg()
                                            for k, v in values.items()])
    return call(node, executor, SetParameters, f"/{target}/set_parameters", req).results[0]


def test_installed_guidance_and_autopilot_drive_a_contract_vessel(ros_env, installed):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    procs = [_start(installed, "guidance", ros_env), _start(installed, "autopilot", ros_env)]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy)
    try:
        executor = SingleThreadedExecutor()
        executor.add_node(vessel.node)
        errors = vessel.run(executor, 20.0)
        e = dict((round(t, 2), err) for t, err in errors)
        assert e[0.0] == pytest.approx(10.0)
        assert e[10.0] < 0.05 and e[20.0] < 0.005 and e[20.0] < e[10.0]

        # Runtime updates: refused with a reason (old value kept), accepted otherwise.
        bad = _set(rclpy, vessel.node, executor, "guidance", Kd=-1.0)
        assert not bad.successful and "Kd" in bad.reason
        bad = _set(rclpy, vessel.node, executor, "guidance", window_s=0.01)
        assert not bad.successful and "even" in bad.reason
        bad = _set(rclpy, vessel.node, executor, "autopilot", k_psi=0.0)
        assert not bad.successful and "Hurwitz" in bad.reason
        ok = _set(rclpy, vessel.node, executor, "guidance", Kp=1.0, Kd=2.0)
        assert ok.successful
        # Still tracking after the refused updates.
        more = vessel.run(executor, 1.0)
        assert all(err < 0.01 for _, err in more)
    finally:
        _end(rclpy, vessel, procs)


def test_a_best_effort_odometry_publisher_drives_guidance_and_autopilot(ros_env, installed):
    # MAVROS and sensor-data drivers publish odometry best effort: a reliable subscription
    # would receive nothing from them.
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import ReliabilityPolicy

    procs = [_start(installed, "guidance", ros_env), _start(installed, "autopilot", ros_env)]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy, odom_reliability=ReliabilityPolicy.BEST_EFFORT)
    try:
        executor = SingleThreadedExecutor()
        executor.add_node(vessel.node)
        errors = dict((round(t, 2), err) for t, err in vessel.run(executor, 10.0))
        assert errors[10.0] < 0.05 < errors[0.0]
    finally:
        _end(rclpy, vessel, procs)


def _first_lines_until(proc, needle: str, timeout_s: float = 30.0) -> str:
    import os
    import select

    seen, deadline, fd = b"", time.monotonic() + timeout_s, proc.stdout.fileno()
    while needle.encode() not in seen and time.monotonic() < deadline:
        if select.select([fd], [], [], 0.2)[0]:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            seen += chunk
    return seen.decode(errors="replace")


def test_p_after_the_shipped_params_file_overrides_it(ros_env, installed):
    # What a ROS user types: the shipped file, then -p. The file has no `/**:` section, so
    # rcl lets the later -p win; the node logs the values it runs with.
    proc = _start(installed, "guidance", ros_env, extra=["-p", "period_s:=0.02", "-p",
                                                           "window_s:=0.12", "-p",
                                                           "Kp:=0.5", "-p", "armed:=false"])
    try:
        out = _first_lines_until(proc, "waiting for")
    finally:
        _stop([proc])
    assert "Kp 0.5," in out and "at 0.02 s" in out, out
    ap = _start(installed, "autopilot", ros_env, extra=["-p", "k_psi:=64.0"])
    try:
        out = _first_lines_until(ap, "autopilot, k_psi")
    finally:
        _stop([ap])
    assert "k_psi 64.0" in out, out


@pytest.mark.parametrize("body,needle", [
    ("/**/guidance:\n  ros__parameters:\n    Kpp: 1.0\n", "unknown parameter 'Kpp'"),
    ("/**/guidance:\n  ros__parameters:\n    Kp: -1.0\n", "Kp"),
    ("/**/guidance:\n  ros__parameters:\n    Kp: fast\n", "Kp"),
    ("/**/guidance:\n  ros__parameters:\n    Kd: 0.0\n", "Hurwitz"),
    ("/**/guidance:\n  ros__parameters:\n    window_s: 0.05\n", "even"),
    ("/**/guidance:\n  ros__parameters:\n    Kp: [1.0\n", "params"),
])
def test_bad_params_file_is_one_line_and_nonzero_exit(body, needle, ros_env, installed,
                                                      tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text(body)
    proc = subprocess.run([str(installed("guidance")), "--ros-args", "--params-file", str(f)],
                          env=ros_env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and needle in lines[0], proc.stderr


def test_missing_params_file(ros_env, installed, tmp_path):
    proc = subprocess.run([str(installed("autopilot")), "--ros-args", "--params-file",
                           str(tmp_path / "none.yaml")], env=ros_env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    assert len([x for x in proc.stderr.splitlines() if x.strip()]) == 1


class DiagnosticsProbe:
    def __init__(self, node):
        from diagnostic_msgs.msg import DiagnosticArray

        self.levels: dict[str, list[int]] = {}
        self.messages: dict[str, list[str]] = {}
        node.create_subscription(DiagnosticArray, "/diagnostics", self._on, 50)

    def _on(self, msg):
        for s in msg.status:
            self.messages.setdefault(s.name, []).append(s.message)
            self.levels.setdefault(s.name, []).append(int.from_bytes(s.level, "little")
                                                       if isinstance(s.level, bytes)
                                                       else int(s.level))


def test_stale_odometry_zero_commands_error_then_recovery(ros_env, installed):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_srvs.srv import SetBool

    procs = [_start(installed, "guidance", ros_env), _start(installed, "autopilot", ros_env)]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy)
    try:
        diag = DiagnosticsProbe(vessel.node)
        executor = SingleThreadedExecutor()
        executor.add_node(vessel.node)
        vessel.run(executor, 12.0)
        # OK once a report covers a period of live estimates: wait for it on the wall clock
        # (the vessel's 12 s may take less: CI once had only the start-up reports, WARN).
        deadline = time.monotonic() + 20.0
        while not (diag.levels.get("/guidance") and diag.levels["/guidance"][-1] == 0) \
                and time.monotonic() < deadline:
            vessel.run(executor, 0.5)
        assert diag.levels.get("/guidance") and diag.levels["/guidance"][-1] == 0, diag.levels
        # Odometry stops for 2 s: both nodes publish one zero command and report ERROR.
        vessel.surge.clear()
        vessel.yaw.clear()
        t_end = time.monotonic() + 2.0
        while time.monotonic() < t_end:
            executor.spin_once(timeout_sec=0.05)
        assert list(vessel.surge.values()) == [0.0] and list(vessel.yaw.values()) == [0.0]
        assert 2 in diag.levels["/guidance"] and 2 in diag.levels["/autopilot"]
        vessel.surge.clear()
        vessel.yaw.clear()
        # Back: the stamps jumped 0 s (the vessel's clock paused) and tracking goes on.
        after = vessel.run(executor, 8.0)
        assert after[-1][1] < 0.05 and after[-1][1] < max(e for _, e in after[:200])
        # The report that covers the fresh window says WARN (F_hat not live for its first
        # samples); the next full period says OK. Wait for it, however fast the run went.
        deadline, n = time.monotonic() + 20.0, len(diag.levels["/guidance"])
        while (len(diag.levels["/guidance"]) < n + 2 or diag.levels["/guidance"][-1] != 0) \
                and time.monotonic() < deadline:
            vessel.run(executor, 0.5)
        assert diag.levels["/guidance"][-1] == 0, diag.levels["/guidance"][-5:]
        # Disarmed: zero commands on every sample; armed again: tracking resumes.
        assert call(vessel.node, executor, SetBool, "/guidance/arm",
                    SetBool.Request(data=False)).success
        k0 = vessel.k
        vessel.run(executor, 0.5)
        assert all(vessel_surge == 0.0 for vessel_surge in vessel.surge_log[k0:])
        assert call(vessel.node, executor, SetBool, "/guidance/arm",
                    SetBool.Request(data=True)).success
        again = vessel.run(executor, 8.0)
        assert again[-1][1] < 0.2 and again[-1][1] < 0.1 * max(e for _, e in again)
    finally:
        vessel.node.destroy_node()
        rclpy.try_shutdown()
        _stop(procs)


def test_hostile_odometry_and_reference_never_reach_a_command(ros_env, installed):
    """Hypothesis sequences (NaN, Inf, 1e300, jumps, reordered stamps) over the topics."""
    import rclpy
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st
    from rclpy.executors import SingleThreadedExecutor

    limits = ["-p", "surge_force_max:=200.0", "-p", "surge_force_min:=-100.0", "-p",
              "m_u:=2.0", "-p", "yaw_moment_max:=50.0"]
    procs = [_start(installed, "guidance", ros_env, extra=limits[:6]),
             _start(installed, "autopilot", ros_env, extra=limits[6:])]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy)
    executor = SingleThreadedExecutor()
    executor.add_node(vessel.node)
    received = []
    hostile = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                        st.sampled_from([1e300, -1e300, 5e6, math.nan, math.inf, -math.inf]),
                        st.floats(-100.0, 100.0))
    sample = st.tuples(st.sampled_from([10, 10, 10, -500, 0, 3000]),  # stamp step [ms]
                       *[hostile] * 7)  # x, y, q.z, q.w, u, v, r

    @settings(max_examples=6, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.lists(sample, min_size=20, max_size=200))
    def feed(seq):
        ns = 10**10
        for step_ms, x, y, qz, qw, u, v, r in seq:
            ns = max(0, ns + step_ms * 10**6)
            m = vessel.Odometry()
            m.header.stamp = vessel.Time(sec=ns // 10**9, nanosec=ns % 10**9)
            m.header.frame_id, m.child_frame_id = "odom", "base_link"
            m.pose.pose.position.x, m.pose.pose.position.y = x, y
            m.pose.pose.orientation.z, m.pose.pose.orientation.w = qz, qw
            m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z = u, v, r
            vessel.pub_odom.publish(m)
            executor.spin_once(timeout_sec=0.001)
        t_end = time.monotonic() + 0.3
        while time.monotonic() < t_end:
            executor.spin_once(timeout_sec=0.02)
        received.extend(vessel.surge.values())
        received.extend(("yaw", v) for v in vessel.yaw.values())
        for tau_u in vessel.surge.values():
            assert math.isfinite(tau_u) and -100.0 <= tau_u <= 200.0, tau_u
        for tau_r in vessel.yaw.values():
            assert math.isfinite(tau_r) and abs(tau_r) <= 50.0, tau_r
        vessel.surge.clear()
        vessel.yaw.clear()

    try:
        vessel.run(executor, 1.0)  # nodes up and commanding (the reference is latched)
        feed()
        assert any(isinstance(v, tuple) for v in received) and any(
            not isinstance(v, tuple) for v in received), "no command came back at all"
        # Hostile references: refused (NaN) or refused per sample (1e300): zero surge force.
        import copy

        vessel.state = [0.0, 10.0, 0.0, 0.0, 0.0, 0.0]
        vessel.k = 5000  # t = 50 s: later than every hostile stamp
        for bad in (math.nan, 1e300, -math.inf):
            ref = copy.deepcopy(vessel.ref)
            for pt in ref.points[::7]:
                pt.transforms[0].translation.y = bad
                pt.accelerations[0].linear.x = bad
            vessel.pub_ref.publish(ref)
            vessel.surge_log.clear()
            vessel.run(executor, 0.3)
            assert all(math.isfinite(f) and -100.0 <= f <= 200.0 for f in vessel.surge_log)
        # Still alive and tracking with a sane reference and odometry afterwards.
        vessel.pub_ref.publish(vessel.ref)
        vessel.run(executor, 1.0)
        assert all(p.poll() is None for p in procs)
    finally:
        vessel.node.destroy_node()
        rclpy.try_shutdown()
        _stop(procs)


def test_odometry_at_another_rate_than_period_s_is_an_error_with_its_reason(ros_env,
                                                                            installed):
    # A 50 Hz driver under the shipped 100 Hz file: every sample a gap for the position
    # kernel, F̂ never live. Diagnostics must not say OK: ERROR, naming period_s.
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    procs = [_start(installed, "guidance", ros_env), _start(installed, "autopilot", ros_env)]
    rclpy.init(args=[])
    vessel = ContractVessel(rclpy)
    try:
        diag = DiagnosticsProbe(vessel.node)
        executor = SingleThreadedExecutor()
        executor.add_node(vessel.node)
        t_end = time.monotonic() + 20.0

        def reported():
            return [(lvl, m) for lvl, m in zip(diag.levels.get("/guidance", []),
                                               diag.messages.get("/guidance", []))
                    if "period_s" in m]

        vessel.run(executor, 3.0, h=0.02)
        while time.monotonic() < t_end and not reported():
            vessel.run(executor, 0.5, h=0.02)
        level, message = reported()[0]
        assert level == 2 and "0.0200 s but period_s is 0.01 s" in message, message
        assert "F_hat not live" in message, message
    finally:
        vessel.node.destroy_node()
        rclpy.try_shutdown()
        _stop(procs)


def _odom_reliability(installed, env, extra=()):
    """The reliability the installed guidance subscribes `/odom` with, seen from the graph."""
    import rclpy

    proc = _start(installed, "guidance", env, extra=list(extra))
    rclpy.init(args=[])
    try:
        node = rclpy.create_node("qos_probe")
        deadline, infos = time.monotonic() + 30, []
        while time.monotonic() < deadline and not infos:
            infos = [i for i in node.get_subscriptions_info_by_topic("/odom")
                     if i.node_name == "guidance"]
            time.sleep(0.1)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
        _stop([proc])
    assert proc.returncode == 0, proc.stdout.read()
    assert infos, "guidance never subscribed to /odom"
    return infos[0].qos_profile.reliability


def test_qos_of_the_odometry_subscription_is_overridable(ros_env, installed, tmp_path):
    # Best effort by default (any publisher matches); QoSOverridingOptions lets a params
    # file ask for reliable delivery.
    from rclpy.qos import ReliabilityPolicy

    assert _odom_reliability(installed, ros_env) == ReliabilityPolicy.BEST_EFFORT
    f = tmp_path / "qos.yaml"
    f.write_text("/**/guidance:\n  ros__parameters:\n"
                 "    qos_overrides./odom.subscription.reliability: reliable\n")
    assert _odom_reliability(installed, ros_env, ["--params-file", str(f)]) == \
        ReliabilityPolicy.RELIABLE


def test_a_process_stuck_after_a_stop_request_says_where_and_exits():
    # SIGINT/SIGTERM arm faulthandler: a node still alive SHUTDOWN_GRACE_S after a stop
    # request prints every thread's stack and exits 1 (here with the grace made short).
    import sys

    code = ("import time, heol_usv_ros.nodes.runtime as r; r.SHUTDOWN_GRACE_S = 0.5; "
            "r._ask_stop(2, None); time.sleep(30)")
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True,
                          text=True, timeout=20)
    assert done.returncode == 1 and time.monotonic() - t0 < 15.0
    assert "Timeout" in done.stderr
    assert "line 1 in <module>" in done.stderr  # where it was stuck
