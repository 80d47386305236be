"""A VRX-style driver (NavSatFix at 20 Hz, Imu at 100 Hz, u-blox-style fix_velocity,
thrust commands on thrusters/*/thrust) through `gnss_odometry` and the installed
controllers tracks S3's figure-eight. The stand-in knows only those documented topics;
its plant is the project's Otter model."""

from __future__ import annotations

import math
import subprocess
import time
from dataclasses import replace

import numpy as np
from conftest import REPO, stop_nodes

from heol_usv_ros.contract.geodesy import Datum, fix_of_enu
from heol_usv_ros.tools.scenario import load_scenario
from sim_node.dynamics import VesselSimulator
from sim_node.environment import Noise

PARAMS_S3 = REPO / "config" / "s3_otter_figure8.params.yaml"
DATUM = Datum(-33.7228, 150.6740, 0.0)  # VRX's Sydney Regatta Centre, roughly
FIX_PERIOD_S, IMU_PERIOD_S = 0.05, 0.01
NOISE = {"position": 0.02, "heading": math.radians(0.3), "velocity": 0.03, "yaw_rate": 0.01}


class VrxStandIn:
    """Publishes what VRX's WAM-V publishes, takes what it takes; stepped in lockstep."""

    def __init__(self, rclpy, seed: int = 1, fix_period_s: float = FIX_PERIOD_S,
                 imu_period_s: float = IMU_PERIOD_S, vector3: bool = False,
                 reply_per_imu: bool = False):
        from geometry_msgs.msg import TwistWithCovarianceStamped, Vector3Stamped
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu, NavSatFix
        from std_msgs.msg import Float64

        self.fix_period_s, self.imu_period_s = fix_period_s, imu_period_s
        self.vector3 = vector3  # VRX's gps/fix_velocity: Vector3Stamped, no covariance
        self.reply_per_imu = reply_per_imu  # the adapter publishes odom per IMU sample
        velocity_type = Vector3Stamped if vector3 else TwistWithCovarianceStamped
        self.msgs = Imu, NavSatFix, velocity_type
        self.node = rclpy.create_node("vrx_stand_in")
        # Sensor-data QoS, as Gazebo bridges publish: best effort.
        self.pub_fix = self.node.create_publisher(NavSatFix, "gps/fix", qos_profile_sensor_data)
        self.pub_imu = self.node.create_publisher(Imu, "imu/data", qos_profile_sensor_data)
        self.pub_vel = self.node.create_publisher(velocity_type, "gps/fix_velocity",
                                                  qos_profile_sensor_data)
        # Gazebo's /clock: the nodes judge the stamps' age on the simulation's clock.
        from rosgraph_msgs.msg import Clock

        self.Clock = Clock
        self.pub_clock = self.node.create_publisher(Clock, "/clock", 10)
        self.thrust = {"left": [], "right": []}
        for side in self.thrust:
            self.node.create_subscription(
                Float64, f"thrusters/{side}/thrust",
                lambda m, s=side: self.thrust[s].append(m.data), 10)
        s = load_scenario("s3_otter_figure8")
        self.scenario = s
        self.sim = VesselSimulator(s.vessel, s.initial_state, replace(s.environment,
                                                                       noise=Noise()),
                                   s.limits)
        self.rng = np.random.default_rng(seed)

    def _stamp(self, t: float):
        from builtin_interfaces.msg import Time

        ns = round(t * 1e9)
        return Time(sec=ns // 10**9, nanosec=ns % 10**9)

    def publish_imu(self, t: float) -> None:
        self.pub_clock.publish(self.Clock(clock=self._stamp(t)))
        Imu = self.msgs[0]
        x, y, psi, u, v, r = self.sim.state
        m = Imu()
        m.header.stamp, m.header.frame_id = self._stamp(t), "wamv/imu_link"
        yaw = psi + NOISE["heading"] * self.rng.standard_normal()
        m.orientation.z, m.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        m.orientation_covariance[8] = NOISE["heading"] ** 2
        m.angular_velocity.z = r + NOISE["yaw_rate"] * self.rng.standard_normal()
        m.angular_velocity_covariance[8] = NOISE["yaw_rate"] ** 2
        self.pub_imu.publish(m)

    def publish_fix(self, t: float) -> None:
        _, NavSatFix, Twist = self.msgs
        x, y, psi, u, v, r = self.sim.state
        e = x + NOISE["position"] * self.rng.standard_normal()
        n = y + NOISE["position"] * self.rng.standard_normal()
        fix = NavSatFix()
        fix.header.stamp, fix.header.frame_id = self._stamp(t), "wamv/gps_link"
        fix.status.status = 0  # STATUS_FIX
        fix.latitude, fix.longitude, fix.altitude = fix_of_enu(e, n, 0.0, DATUM)
        fix.position_covariance = [NOISE["position"] ** 2, 0.0, 0.0, 0.0,
                                   NOISE["position"] ** 2, 0.0, 0.0, 0.0, 0.01]
        fix.position_covariance_type = 2  # diagonal known
        vel = Twist()
        vel.header.stamp = fix.header.stamp
        c, s = math.cos(psi), math.sin(psi)
        lin = vel.vector if self.vector3 else vel.twist.twist.linear
        lin.x = u * c - v * s + NOISE["velocity"] * self.rng.standard_normal()
        lin.y = u * s + v * c + NOISE["velocity"] * self.rng.standard_normal()
        if not self.vector3:
            vel.twist.covariance[0] = vel.twist.covariance[7] = NOISE["velocity"] ** 2
        self.pub_vel.publish(vel)
        self.pub_fix.publish(fix)

    def first_sample(self, executor, send_at) -> float:
        """Step 0 of the lockstep: `send_at(t)` publishes the first sample at t = 0, again
        every 0.5 s, until a thrust comes back; the stamp it answered [s]. The allocator
        answers a stamp once (a re-send is not allocated again), so a first thrust sent
        before the allocator has matched this node's subscription is lost for good: after
        2 s without one the sample goes again 1 ms later (a new stamp; the boat is at rest)."""
        t_start = time.monotonic()
        for attempt in range(100):
            t = attempt * 1e-3
            seen = (len(self.thrust["left"]), len(self.thrust["right"]))
            send_at(t)
            t0 = t_resend = time.monotonic()
            while time.monotonic() - t0 < 2.0:
                executor.spin_once(timeout_sec=0.005)
                if len(self.thrust["left"]) > seen[0] and len(self.thrust["right"]) > seen[1]:
                    return t
                if time.monotonic() - t_resend > 0.5:  # best effort: ask again
                    t_resend = time.monotonic()
                    send_at(t)
            assert time.monotonic() - t_start < 60.0, "no thrust for the first sample"
        raise AssertionError("no thrust for the first sample")

    def run(self, executor, seconds: float) -> list[tuple[float, float]]:
        """Errors (t, |ζ* − ζ|) of the true position, one per fix."""
        if self.reply_per_imu:
            return self._run_per_imu(executor, seconds)
        ref = self.scenario.reference
        errors = []
        steps = int(round(seconds / FIX_PERIOD_S))
        per = int(round(FIX_PERIOD_S / IMU_PERIOD_S))
        t_first = self.first_sample(executor, lambda t: (self.publish_imu(t),
                                                         self.publish_fix(t)))
        for k in range(steps):
            t = t_first + k * FIX_PERIOD_S
            if k:
                seen = (len(self.thrust["left"]), len(self.thrust["right"]))
                self.publish_imu(t)
                self.publish_fix(t)
                self._wait_thrust(executor, seen, lambda t=t: (self.publish_imu(t),
                                                               self.publish_fix(t)), t)
            x, y = self.sim.state[:2]
            errors.append((t, abs(ref.sample(t)[0] - complex(x, y))))
            cmd = (self.thrust["left"][-1], self.thrust["right"][-1])
            for j in range(1, per + 1):  # the IMU keeps publishing between fixes
                self.sim.advance(t + j * IMU_PERIOD_S, cmd, 0.01, thrusters=True)
                if j < per:
                    self.publish_imu(t + j * IMU_PERIOD_S)
        return errors

    def _wait_thrust(self, executor, seen, resend, t: float) -> None:
        t0 = t_resend = time.monotonic()
        while not (len(self.thrust["left"]) > seen[0] and len(self.thrust["right"]) > seen[1]):
            executor.spin_once(timeout_sec=0.005)
            if time.monotonic() - t_resend > 0.5:  # best effort: ask again
                t_resend = time.monotonic()
                resend()
            assert time.monotonic() - t0 < 5.0, f"no thrust at {t}"

    def _run_per_imu(self, executor, seconds: float) -> list[tuple[float, float]]:
        """Lockstep per IMU sample (the adapter's `publish_on: imu`): the fix and velocity
        every fix period, the thrust of each IMU sample applied over the next one."""
        ref = self.scenario.reference
        errors = []
        per = int(round(self.fix_period_s / self.imu_period_s))

        def send(t: float, k: int) -> None:
            if k % per == 0:
                self.publish_fix(t)
            self.publish_imu(t)

        t_first = self.first_sample(executor, lambda t: send(t, 0))
        for k in range(int(round(seconds / self.imu_period_s))):
            t = t_first + k * self.imu_period_s
            if k:
                seen = (len(self.thrust["left"]), len(self.thrust["right"]))
                send(t, k)
                self._wait_thrust(executor, seen, lambda t=t, k=k: send(t, k), t)
            if k % per == 0:
                x, y = self.sim.state[:2]
                errors.append((t, abs(ref.sample(t)[0] - complex(x, y))))
            cmd = (self.thrust["left"][-1], self.thrust["right"][-1])
            self.sim.advance(t + self.imu_period_s, cmd, 0.01, thrusters=True)
        return errors


def _rms_through_the_graph(ros_env, installed, adapter: list[str], period_s: float,
                           guidance: tuple[str, ...] = ("-p", "position_std:=0.02"),
                           **stand_in) -> float:
    """The installed gnss_odometry (with `adapter`'s parameters), guidance (at period_s,
    with `guidance`'s parameters: the receiver's numbers), autopilot, allocator and
    trajectory behind a VRX-style stand-in for 120 s: RMS of the true position's error
    after 60 s [m]."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    common = ["--ros-args", "--params-file", str(PARAMS_S3), "-p", "use_sim_time:=true"]
    datum = ["-p", "datum_from_first_fix:=false", "-p", f"datum_latitude_deg:={DATUM.lat_deg}",
             "-p", f"datum_longitude_deg:={DATUM.lon_deg}"]
    nodes = {
        "gnss_odometry": ["-p", "velocity_topic:=gps/fix_velocity", *datum, *adapter],
        "guidance": ["-p", f"period_s:={period_s}", *guidance],
        "autopilot": [],
        "allocator": [],
        "trajectory": [],
    }
    procs = [subprocess.Popen([str(installed(name)), *common, *extra], env=ros_env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for name, extra in nodes.items()]
    rclpy.init(args=[])
    failure = None
    try:
        driver = VrxStandIn(rclpy, **stand_in)
        executor = SingleThreadedExecutor()
        executor.add_node(driver.node)
        errors = np.array(driver.run(executor, 120.0))
    except AssertionError as e:
        failure = e
    finally:
        rclpy.try_shutdown()
        outs = stop_nodes(procs)
    if failure is not None:  # name what each node said, not only "no thrust"
        said = "\n".join(f"--- {name}:\n{out[-1500:]}" for name, out in zip(nodes, outs))
        raise AssertionError(f"{failure}\n{said}")
    for p, out in zip(procs, outs):
        assert p.returncode == 0, out[-2000:]
    return float(np.sqrt(np.mean(errors[errors[:, 0] >= 60.0, 1] ** 2)))


def test_vrx_style_driver_through_the_adapter_tracks_s3(ros_env, installed):
    rms = _rms_through_the_graph(ros_env, installed, [], FIX_PERIOD_S)
    print(f"VRX-style stand-in, S3, 20 Hz fixes, RTK noise: RMS after 60 s {rms * 100:.2f} cm")
    assert rms < 0.05, rms


def test_vrx_10_hz_fixes_50_hz_imu_vector3_velocity_odometry_at_the_imus_rate(ros_env,
                                                                            installed):
    """Issue 21's VRX-style case: NavSatFix 10 Hz, gps/fix_velocity as Vector3Stamped, Imu 50 Hz,
    RTK noise, with `velocity_type: vector3` and `publish_on: imu` (the guidance at 50 Hz), the
    guidance told the receiver's fix period (`velocity_period_s: 0.1`: its window counts one
    independent velocity per fix). Prints the RMS: 2.91 cm in two runs on 24 Dec 2026 (2.98 with
    one estimator window), 2.71 in three runs on 18 Dec 2026; 2.81, 3.14 and 2.81 that day with
    `position_std: 0.02` declared and the fix period not (2.93, 3.73, 2.99 before the velocity
    turned with the boat between fixes). It reached 7.1 m with the velocity topic unmatched and
    one odometry per fix; 3.7 cm with the velocity relayed by hand and odometry at 10 Hz. The
    bar holds what it reaches."""
    rms = _rms_through_the_graph(
        ros_env, installed, ["-p", "velocity_type:=vector3", "-p", "publish_on:=imu"], 0.02,
        guidance=("-p", "velocity_period_s:=0.1"),
        fix_period_s=0.1, imu_period_s=0.02, vector3=True, reply_per_imu=True)
    print(f"VRX-style stand-in, S3, 10 Hz fixes + 50 Hz IMU, Vector3Stamped velocity, "
          f"odometry per IMU sample, RTK noise: RMS after 60 s {rms * 100:.2f} cm")
    assert rms < 0.04, rms
