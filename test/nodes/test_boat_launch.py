"""launch/boat.launch.py under the real Jazzy launch (../shared/ros2-launch) against a
stand-in vessel driver on the wall clock (issue 21, item 4): the nodes start disarmed
(zero commands), arm through `~/arm`, track, and Ctrl-C ends every process cleanly. The
params file is the one `heol-usv params SCENARIO --boat` writes; the shipped
config/boat_otter.params.yaml is that file for S3."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time

from conftest import REPO
from service_calls import call
from test_launch import RUNNER, pytestmark  # noqa: F401 - skipped where launch is absent
from test_nodes import ContractVessel

from heol_usv_ros.tools.run import child_env

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]


def test_the_shipped_boat_params_file_is_what_the_generator_writes():
    out = subprocess.run(HEOL_USV + ["params", "s3_otter_figure8", "--boat"],
                         capture_output=True, text=True, timeout=60, check=True).stdout
    assert (REPO / "config" / "boat_otter.params.yaml").read_text() == out
    assert "use_sim_time: true" not in out and "armed: true" not in out
    assert "/**/sim:" not in out and "start_now: true" in out
    # The boat is the whole Otter: its CG (0.153 m ahead of base_link, from otter.py's
    # masses), which S3's 3-DOF plant leaves out (cg_x_m 0 in the simulated params file).
    import yaml

    from heol_usv_ros.model.vessel import otter_cg_x

    boat = yaml.safe_load(out)["/**/guidance"]["ros__parameters"]
    assert boat["cg_x_m"] == otter_cg_x(25.0) == 0.153125
    sim = yaml.safe_load((REPO / "config" / "s3_otter_figure8.params.yaml").read_text())
    assert sim["/**/guidance"]["ros__parameters"]["cg_x_m"] == 0.0


def follow_reference(owner) -> None:
    """`owner.reference` becomes the latest `reference/trajectory` (latched, as published),
    sampled as the guidance samples it; None until one comes."""
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from heol_usv_ros.control.reference import SampledReference
    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    owner.reference = None
    owner.node.create_subscription(
        MultiDOFJointTrajectory, "reference/trajectory",
        lambda m: setattr(owner, "reference", SampledReference.from_msg(m)), QOS_LATCHED)


class StandInDriver:
    """S1's hovercraft behind the contract on the wall clock, as a vessel driver: odom at
    100 Hz stamped now, the latest cmd/surge_force and cmd/yaw_moment applied (zero once
    older than 0.5 s)."""

    def __init__(self, rclpy, state):
        from geometry_msgs.msg import WrenchStamped
        from nav_msgs.msg import Odometry

        self.node = rclpy.create_node("driver")
        self.Odometry = Odometry
        self.pub = self.node.create_publisher(Odometry, "odom", 10)
        self.cmd = {"surge": (0.0, -1.0), "yaw": (0.0, -1.0)}  # (value, wall time)
        self.node.create_subscription(WrenchStamped, "cmd/surge_force",
                                      lambda m: self._take("surge", m.wrench.force.x), 10)
        self.node.create_subscription(WrenchStamped, "cmd/yaw_moment",
                                      lambda m: self._take("yaw", m.wrench.torque.z), 10)
        follow_reference(self)
        self.state = list(state)
        self.surge_seen: list[float] = []
        self._stamp_ns: int | None = None

    def _take(self, which: str, value: float) -> None:
        self.cmd[which] = (value, time.monotonic())
        if which == "surge":
            self.surge_seen.append(value)

    def _applied(self, which: str) -> float:
        value, at = self.cmd[which]
        return value if time.monotonic() - at < 0.5 else 0.0

    def run(self, executor, seconds: float, h: float = 0.01) -> float:
        """Run for `seconds` of wall time; the position error to the reference at the end."""
        t_next = time.monotonic()
        end = t_next + seconds
        # Each run starts on the clock now (the driver was paused in between: a gap).
        self._stamp_ns = max(self._stamp_ns or 0, self.node.get_clock().now().nanoseconds)
        while time.monotonic() < end:
            t_next += h
            while (left := t_next - time.monotonic()) > 0:
                executor.spin_once(timeout_sec=left)
            self._integrate(self._applied("surge"), self._applied("yaw"), h)
            # Stamped on the tick schedule the plant is integrated on (a driver's clock
            # ticks with its plant; the wall clock's jitter is not the vessel's).
            self._stamp_ns += round(h * 1e9)
            m = self.Odometry()
            m.header.stamp.sec, m.header.stamp.nanosec = divmod(self._stamp_ns, 10**9)
            m.header.frame_id, m.child_frame_id = "odom", "base_link"
            x, y, psi, u, v, r = self.state
            m.pose.pose.position.x, m.pose.pose.position.y = x, y
            m.pose.pose.orientation.z = math.sin(psi / 2)
            m.pose.pose.orientation.w = math.cos(psi / 2)
            m.twist.twist.linear.x, m.twist.twist.linear.y = u, v
            m.twist.twist.angular.z = r
            self.pub.publish(m)
        if self.reference is None:
            return math.inf
        ref = self.reference.sample(self._stamp_ns * 1e-9)[0]
        return abs(ref - complex(self.state[0], self.state[1]))

    _integrate = ContractVessel.integrate  # S1's hovercraft and wind, as test_nodes has it


def _arm(node, executor, name: str) -> None:
    from std_srvs.srv import SetBool

    res = call(node, executor, SetBool, f"/{name}/arm", SetBool.Request(data=True))
    assert res.success, res.message


def test_boat_bringup_starts_disarmed_arms_tracks_and_stops_cleanly(ros_env, tmp_path):
    import os

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from heol_usv_ros.tools.scenario import load_scenario

    params = tmp_path / "boat.params.yaml"
    subprocess.run(HEOL_USV + ["params", "s1_hovercraft_line", "--boat", "--out",
                               str(params)], check=True, timeout=60, env=ros_env)
    # A mission longer than the test (S1's 30 s line would end mid-test and its stop is a
    # step in the reference velocity).
    import yaml

    data = yaml.safe_load(params.read_text())
    data["/**/trajectory"]["ros__parameters"]["duration_s"] = 600.0
    params.write_text(yaml.safe_dump(data))
    env = {**child_env(), **ros_env}
    env["AMENT_PREFIX_PATH"] = os.pathsep.join([str(REPO / "install" / "heol_usv_ros"),
                                                sys.prefix])
    launch = subprocess.Popen([sys.executable, str(RUNNER), "heol_usv_ros", "boat.launch.py",
                               f"params_file:={params}"], env=env, cwd=tmp_path,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              start_new_session=True)
    rclpy.init(args=[])
    out = ""
    try:
        driver = StandInDriver(rclpy, load_scenario("s1_hovercraft_line").initial_state)
        executor = SingleThreadedExecutor()
        executor.add_node(driver.node)
        deadline = time.monotonic() + 60
        while not driver.surge_seen or driver.reference is None:
            assert time.monotonic() < deadline, "the guidance never answered the driver"
            driver.run(executor, 0.5)
        driver.surge_seen.clear()
        driver.run(executor, 2.0)
        assert driver.surge_seen and set(driver.surge_seen) == {0.0}  # disarmed: zero
        for name in ("guidance", "autopilot"):
            _arm(driver.node, executor, name)
        # The reference started with its node and ran on while the boat sat disarmed (a
        # mission that starts where the boat is: not yet): it catches up, then tracks.
        first = driver.run(executor, 1.0)
        deadline, error = time.monotonic() + 90.0, first
        while error >= 0.05 and time.monotonic() < deadline:
            error = driver.run(executor, 5.0)
        assert any(f != 0.0 for f in driver.surge_seen)
        assert error < 0.05 and error < first, (first, error)
        assert driver.run(executor, 5.0) < 0.05  # and stays on it
    except AssertionError:
        os.killpg(launch.pid, signal.SIGINT)
        out = launch.communicate(timeout=60)[0]
        raise AssertionError("\n".join(line for line in out.splitlines()
                                       if "WARN" in line or "ERROR" in line)[-3000:]) from None
    finally:
        rclpy.try_shutdown()
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)  # Ctrl-C in the terminal: the whole group
            out = launch.communicate(timeout=60)[0]
    assert launch.returncode == 0, out[-3000:]
    assert "Traceback" not in out, out[-3000:]
    assert out.count("process has finished cleanly") == 4, out[-3000:]  # guidance,
    # autopilot, trajectory, vessel_status
