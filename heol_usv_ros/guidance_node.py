"""`guidance` node: HEOL outer loop over the topic contract.

Subscribes `odom` and `reference/trajectory`; on each odometry message evaluates the
reference at the odometry stamp, runs one `HeolGuidance.step` and publishes
`cmd/surge_force` (τ_u*), `cmd/heading` (ψ*), `heol/disturbance_estimate` (F̂) and
`heol/tracking_error`, all stamped with the odometry stamp.
"""

from __future__ import annotations

import math
import time
from dataclasses import fields

from geometry_msgs.msg import QuaternionStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from trajectory_msgs.msg import MultiDOFJointTrajectory

from . import topics
from .guidance import LAWS, GuidanceParams, HeolGuidance
from .health import PARAMS as HEALTH_PARAMS
from .health import Health, has_listener
from .ros_common import (
    QOS_LATCHED,
    QOS_PUB,
    QOS_STREAM,
    Param,
    declare_all,
    result,
    run_node,
    set_yaw_quaternion,
    stamp_to_ns,
    update_core,
    yaw_of_quaternion,
)
from .trajectory import SampledReference
from .validation import ConfigError

_D = GuidanceParams()
PARAMS = (
    Param("law", _D.law, f"guidance law: {', '.join(LAWS)} (pd, pid: baselines without F_hat)"),
    Param("beta", _D.beta, "damping beta of the hovercraft model [1/s] (beta_u of the vessel)",
          0.0, 1e4),
    Param("Kp", _D.Kp, "iPD gain K_p [1/s^2]; s^2 + K_d s + K_p must be Hurwitz (> 0)", 0.0, 1e6),
    Param("Kd", _D.Kd, "iPD gain K_d [1/s] (> 0)", 0.0, 1e6),
    Param("window_s", _D.window_s, "estimator window T [s]: an even number (>= 2) of periods",
          0.0, 60.0),
    Param("period_s", _D.period_s, "control period T_s [s]: the odometry period", 1e-4, 10.0),
    Param("Kp_pid", _D.Kp_pid, "PID baseline gain [1/s^2]", 0.0, 1e6),
    Param("Kd_pid", _D.Kd_pid, "PID baseline gain [1/s]", 0.0, 1e6),
    Param("Ki_pid", _D.Ki_pid, "PID baseline integral gain [1/s^3]", 0.0, 1e6),
    Param("q_min", _D.q_min, "below this norm of q [m/s^2] the heading setpoint is held", 0.0, 1e3),
    Param("m_u", _D.m_u, "surge mass m_u = m - X_udot [kg] (1 for reduced-parameter vessels)",
          0.0, 1e9),
    Param("surge_force_max", _D.surge_force_max, "largest forward tau_u* [N] (inf: no limit)",
          0.0, math.inf),
    Param("surge_force_min", _D.surge_force_min, "largest reverse tau_u* [N], negative",
          -math.inf, 0.0),
    Param("velocity_feedforward", _D.velocity_feedforward,
          "velocity in q = w + beta v: reference (the paper's) or measured"),
    Param("gap_policy", _D.gap_policy,
          "F_hat when odometry samples go missing: bridge (fill one missed sample, hold F_hat "
          "across longer gaps shorter than the window), hold, or restart (F_hat = 0 until "
          "the window refills: SPEC section 4 literally)"),
    Param("actuator_lag_s", _D.actuator_lag_s,
          "first-order lag of the thrusters [s] (0: none); the estimator is fed the w they "
          "deliver (Fossen's Otter: 0.1)", 0.0, 10.0),
    Param("frame_id", "odom", "world frame of odometry, reference and estimates", read_only=True),
    *HEALTH_PARAMS,
)
_CORE = tuple(f.name for f in fields(GuidanceParams))


class GuidanceNode(Node):
    """HEOL guidance; subclasses swap the core (`make_core`) for a baseline."""

    NAME = "guidance"
    PARAMS = PARAMS

    def __init__(self) -> None:
        super().__init__(self.NAME)
        values = declare_all(self, self.PARAMS)
        self.frame_id = values["frame_id"]
        try:
            self.core = self.make_core(values)
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.health = Health(self, values["armed"], values["odom_timeout_s"],
                             on_stale=self._publish_zero, on_disarm=self._publish_zero,
                             extra=self._diagnostic_values, checks=self._problems)
        self._last_cmd = None
        self.reference: SampledReference | None = None
        self._last_stamp: int | None = None
        self._last_msgs: tuple | None = None
        self._warned_end = False
        self.pub_surge = self.create_publisher(WrenchStamped, topics.SURGE_FORCE.name, QOS_PUB)
        self.pub_heading = self.create_publisher(QuaternionStamped, topics.HEADING.name,
                                                 QOS_PUB)
        self.pub_fhat = self.create_publisher(Vector3Stamped, topics.F_HAT.name, QOS_PUB)
        self.pub_error = self.create_publisher(Vector3Stamped, topics.TRACKING_ERROR.name,
                                               QOS_PUB)
        self.create_subscription(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                 self._on_reference, QOS_LATCHED)
        self.create_subscription(Odometry, topics.ODOM.name, self._on_odom, QOS_STREAM)
        self._yaw_seen: float | None = None  # wall time of the last cmd/yaw_moment
        # Liveness only: best effort, and raw (no deserialization at 100 Hz).
        self.create_subscription(WrenchStamped, topics.YAW_MOMENT.name, self._on_yaw_moment,
                                 qos_profile_sensor_data, raw=True)
        self.get_logger().info(f"{self.describe()}; waiting for {topics.TRAJECTORY.name} and "
                               f"{topics.ODOM.name}")

    def describe(self) -> str:
        p = self.core.params
        return (f"law {p.law}, beta {p.beta} 1/s, Kp {p.Kp}, Kd {p.Kd}, window {p.window_s} s "
                f"at {p.period_s} s")

    def make_core(self, values: dict):
        return HeolGuidance(GuidanceParams(**{k: values[k] for k in _CORE}))

    def on_reference(self, ref: SampledReference) -> None:
        """A new reference arrived (the LOS baseline samples its track here)."""

    def _on_set_parameters(self, params):
        updates = {p.name: p.value for p in params}
        if "frame_id" in updates:
            return result(False, "frame_id is read-only")
        res = update_core(self, self.core, updates)
        if res.successful:
            if "odom_timeout_s" in updates:
                self.health.timeout_s = updates["odom_timeout_s"]
            if "armed" in updates:
                self.health.set_armed(bool(updates["armed"]))
        return res

    def _diagnostic_values(self) -> dict[str, str]:
        c = self._last_cmd
        return {"fhat_norm_m_s2": f"{abs(c.F_hat):.3f}" if c else "nan",
                "saturated": str(bool(c and c.saturated)),
                "window_restarts": str(self.core.window_restarts),
                "samples_bridged": str(self.core.samples_bridged),
                "refused_samples": str(self.core.refused)}

    def _problems(self) -> list[str]:
        """No reference yet, commands nobody acts on (a recorder does not count), or an
        autopilot gone quiet.

        The graph shows a node that exited cleanly at once, but one that crashed only after
        the DDS lease expires (Fast DDS: 20 s); the silence on cmd/yaw_moment shows it
        within odom_timeout_s. A vessel with its own autopilot never publishes there.
        """
        problems = []
        if self.reference is None:
            problems.append(f"no {topics.TRAJECTORY.name} yet: not commanding")
        if self._yaw_seen is not None and self.health.armed and not self.health.stale:
            age = time.monotonic() - self._yaw_seen
            if age > self.health.timeout_s:
                problems.append(f"no {topics.YAW_MOMENT.name} for over {self.health.timeout_s} "
                                "s: the heading autopilot is down (the vessel zeroes its yaw "
                                "moment)")
        for pub, what in ((self.pub_heading, "no autopilot follows psi*"),
                          (self.pub_surge, "no vessel driver takes the surge force")):
            if not has_listener(self, pub.topic_name):
                problems.append(f"nobody subscribes to {pub.topic_name}: {what}")
        return problems

    def _on_yaw_moment(self, _msg: bytes) -> None:
        self._yaw_seen = time.monotonic()

    def _publish_disarmed(self, odom: Odometry) -> None:
        """Disarmed: zero surge force, heading setpoint = the measured heading."""
        surge = WrenchStamped()
        surge.header.stamp = odom.header.stamp
        surge.header.frame_id = odom.child_frame_id or "base_link"
        heading = QuaternionStamped()
        heading.header.stamp = odom.header.stamp
        heading.header.frame_id = self.frame_id
        heading.quaternion = odom.pose.pose.orientation
        self.pub_surge.publish(surge)
        self.pub_heading.publish(heading)
        self._last_stamp, self._last_msgs = None, (surge, heading)

    def _publish_zero(self) -> None:
        """Zero surge force (stamped with the last odometry); the heading is held."""
        if self._last_msgs is None:
            return
        surge = WrenchStamped()
        surge.header = self._last_msgs[0].header
        self.pub_surge.publish(surge)

    def _on_reference(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            ref = SampledReference.from_msg(msg)
        except ValueError as exc:
            self.get_logger().error(f"rejected reference: {exc}")
            return
        self.reference = ref
        self.on_reference(ref)
        self._warned_end = False
        self.get_logger().info(f"reference: {len(ref.times)} points from t={ref.times[0]:.3f} "
                               f"to {ref.t_end:.3f} s")

    def _on_odom(self, msg: Odometry) -> None:
        stamp = msg.header.stamp
        ns = stamp_to_ns(stamp)
        if ns == self._last_stamp and self._last_msgs is not None and self.health.armed:
            # The vessel re-sent the same sample (lockstep retry): answer it again, do not
            # step the estimator twice.
            for pub, m in zip((self.pub_surge, self.pub_heading), self._last_msgs):
                pub.publish(m)
            return
        t0 = time.perf_counter()
        armed = self.health.odometry()
        if self._last_stamp is not None and ns < self._last_stamp:
            self.get_logger().warn("odometry time went backwards: fresh window")
            self.health.fresh_start = True
        if self.health.fresh_start:
            self.health.fresh_start = False
            self.core.reset()
        if not armed:
            self._publish_disarmed(msg)
            return
        ref = self.reference
        if ref is None:
            self.get_logger().warn(f"no {topics.TRAJECTORY.name} yet: not commanding",
                                   throttle_duration_sec=2.0)
            return
        pose, tw = msg.pose.pose, msg.twist.twist
        q = pose.orientation
        x, y = pose.position.x, pose.position.y
        u, v = tw.linear.x, tw.linear.y
        psi = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        t = ns / 1e9
        if t > ref.t_end and not self._warned_end:
            self.get_logger().warn(f"reference ended at t={ref.t_end:.3f} s: holding its end")
            self._warned_end = True
        p_ref, v_ref, a_ref = ref.sample(t)
        cmd = self.core.step(t, x, y, psi, u, v, p_ref, v_ref, a_ref)
        if cmd.event and cmd.tau_u == 0.0 and cmd.event.startswith(("rejected", "non-finite")):
            # Refused: zero surge force, heading held (logged at most once a second).
            self.get_logger().error(f"{cmd.event}: zero surge force",
                                    throttle_duration_sec=1.0)
        elif cmd.event:
            self.get_logger().warn(f"estimator window restarted ({self.core.window_restarts} "
                                   f"so far): {cmd.event}", throttle_duration_sec=1.0)

        surge = WrenchStamped()
        surge.header.stamp = stamp
        surge.header.frame_id = msg.child_frame_id or "base_link"
        surge.wrench.force.x = cmd.tau_u
        heading = QuaternionStamped()
        heading.header.stamp = stamp
        heading.header.frame_id = self.frame_id
        set_yaw_quaternion(heading.quaternion, cmd.psi_ref)
        self.pub_surge.publish(surge)
        self.pub_heading.publish(heading)
        self._last_stamp, self._last_msgs = ns, (surge, heading)

        fhat = Vector3Stamped()
        fhat.header.stamp = stamp
        fhat.header.frame_id = self.frame_id
        fhat.vector.x, fhat.vector.y = cmd.F_hat.real, cmd.F_hat.imag
        fhat.vector.z = 1.0 if self.core.estimate_live else 0.0
        err = Vector3Stamped()
        err.header = fhat.header
        err.vector.x, err.vector.y, err.vector.z = cmd.error.real, cmd.error.imag, abs(cmd.error)
        self.pub_fhat.publish(fhat)
        self.pub_error.publish(err)
        self._last_cmd = cmd
        self.health.took(time.perf_counter() - t0)


class FlatnessPidGuidanceNode(GuidanceNode):
    """Baseline: flatness + PID (no F̂), the guidance's parameters with law fixed to pid."""

    NAME = "flatness_pid_guidance"
    PARAMS = tuple(p for p in PARAMS if p.name != "law")

    def make_core(self, values: dict):
        return HeolGuidance(GuidanceParams(**{k: values[k] for k in _CORE if k != "law"},
                                           law="pid"))


def main(args: list[str] | None = None) -> int:
    return run_node(GuidanceNode, args)


def main_flatness_pid(args: list[str] | None = None) -> int:
    return run_node(FlatnessPidGuidanceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
