"""`autopilot` node: heading autopilot over the topic contract.

Subscribes `odom` and `cmd/heading`; publishes `cmd/yaw_moment` (torque.z = τ_r [N·m])
stamped with the odometry it was computed from. With `sync_heading` (default) it computes
when the heading computed from an odometry sample arrives, so that ψ* and the state are of
the same instant (lockstep runs match the offline loop); otherwise on every odometry
message with the latest ψ* held.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from dataclasses import fields

from geometry_msgs.msg import QuaternionStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node

from . import topics
from .autopilot import AUTOPILOTS, AutopilotParams, HeadingAutopilot
from .health import PARAMS as HEALTH_PARAMS
from .health import Health, has_listener
from .ros_common import (
    QOS_PUB,
    QOS_STREAM,
    Param,
    declare_all,
    run_node,
    stamp_to_ns,
    update_core,
    yaw_of_quaternion,
)
from .validation import ConfigError

_D = AutopilotParams()
PARAMS = (
    Param("type", _D.type, f"autopilot law: {', '.join(AUTOPILOTS)} (smc: sliding mode)"),
    Param("k_psi", _D.k_psi, "heading gain k_psi [1/s^2] (> 0)", 0.0, 1e6),
    Param("k_r", _D.k_r, "yaw-rate gain k_r [1/s] (> 0)", 0.0, 1e6),
    Param("k_i", _D.k_i, "integral gain [1/s^3] (pid)", 0.0, 1e6),
    Param("lambda_s", _D.lambda_s, "sliding surface slope [1/s] (smc)", 0.0, 1e4),
    Param("k_s", _D.k_s, "switching gain [rad/s^2] (smc)", 0.0, 1e6),
    Param("phi_s", _D.phi_s, "boundary layer width [rad/s] (smc)", 0.0, 1e3),
    Param("gamma", _D.gamma, "yaw damping gamma of the vessel [1/s], compensated", 0.0, 1e4),
    Param("I_r", _D.I_r, "yaw inertia I_r = I_z - N_rdot [kg m^2] (1: reduced vessel)",
          0.0, 1e9),
    Param("yaw_moment_max", _D.yaw_moment_max, "limit on abs(tau_r) [N m] (inf: none)",
          0.0, math.inf),
    Param("integral_limit", _D.integral_limit, "anti-windup bound on the heading integral "
          "[rad s] (pid)", 0.0, 1e3),
    Param("sync_heading", True, "compute when the heading of the same odometry stamp arrives "
          "(true) or on every odometry message with the last heading (false)"),
    *HEALTH_PARAMS,
)
_CORE = tuple(f.name for f in fields(AutopilotParams))


class AutopilotNode(Node):
    def __init__(self) -> None:
        super().__init__("autopilot")
        values = declare_all(self, PARAMS)
        try:
            self.core = HeadingAutopilot(AutopilotParams(**{k: values[k] for k in _CORE}))
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        self.sync = bool(values["sync_heading"])
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.health = Health(self, values["armed"], values["odom_timeout_s"],
                             on_stale=self._publish_zero, on_disarm=self._publish_zero,
                             extra=lambda: {"saturated": str(self.core.saturated)},
                             checks=self._inputs_missing)
        # Recent odometry by stamp, to pair each heading with the state it was computed from.
        self._odom: OrderedDict[int, tuple] = OrderedDict()
        self._psi_ref: float | None = None
        self._psi_ref_ns: int | None = None
        self._done: int | None = None
        self._last_msg: WrenchStamped | None = None
        self.pub = self.create_publisher(WrenchStamped, topics.YAW_MOMENT.name, QOS_PUB)
        self.create_subscription(Odometry, topics.ODOM.name, self._on_odom, QOS_STREAM)
        self.create_subscription(QuaternionStamped, topics.HEADING.name, self._on_heading,
                                 QOS_STREAM)
        p = self.core.params
        self.get_logger().info(f"{p.type} autopilot, k_psi {p.k_psi}, k_r {p.k_r}, "
                               f"gamma {p.gamma} 1/s, sync_heading {self.sync}")

    def _on_set_parameters(self, params):
        updates = {p.name: p.value for p in params}
        result_ = update_core(self, self.core, updates)
        if result_.successful:
            if "sync_heading" in updates:
                self.sync = bool(updates["sync_heading"])
            if "odom_timeout_s" in updates:
                self.health.timeout_s = updates["odom_timeout_s"]
            if "armed" in updates:
                self.health.set_armed(bool(updates["armed"]))
        return result_

    def _inputs_missing(self) -> list[str]:
        """Problems upstream or downstream of the autopilot, for /diagnostics."""
        problems = []
        if self._psi_ref_ns is None:
            problems.append("waiting for a heading setpoint on cmd/heading")
        else:
            last = next(reversed(self._odom), None)
            age = 0.0 if last is None else (last - self._psi_ref_ns) * 1e-9
            if age > self.health.timeout_s:
                problems.append(f"heading setpoint over {self.health.timeout_s} s older than "
                                "the odometry: holding the last psi*")
        if not has_listener(self, self.pub.topic_name):
            problems.append(f"nobody subscribes to {self.pub.topic_name}: no vessel driver")
        return problems

    def _publish_zero(self) -> None:
        """Zero yaw moment, stamped with the last odometry."""
        if self._last_msg is None:
            return
        out = WrenchStamped()
        out.header = self._last_msg.header
        self.pub.publish(out)

    def _on_odom(self, msg: Odometry) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        q = msg.pose.pose.orientation
        psi = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        r = msg.twist.twist.angular.z
        if not (math.isfinite(psi) and math.isfinite(r)):
            self.health.rejected += 1
            self.get_logger().error("non-finite odometry rejected", throttle_duration_sec=1.0)
            return
        if not self.health.odometry():
            out = WrenchStamped()  # disarmed: zero yaw moment for this sample
            out.header.stamp = msg.header.stamp
            out.header.frame_id = msg.child_frame_id or "base_link"
            self.pub.publish(out)
            return
        last = next(reversed(self._odom), None)
        if self.health.fresh_start or (last is not None and ns < last):
            self.health.fresh_start = False
            self.core.reset()
            self._odom.clear()
        if ns == self._done and self._last_msg is not None:
            self.pub.publish(self._last_msg)  # lockstep retry of the same sample
            return
        self._odom[ns] = (msg.header.stamp, psi, r, msg.child_frame_id)
        while len(self._odom) > 50:
            self._odom.popitem(last=False)
        # The heading of this stamp may have overtaken its odometry on the way here.
        if self._psi_ref is not None and (not self.sync or self._psi_ref_ns == ns):
            self._command(ns)

    def _on_heading(self, msg: QuaternionStamped) -> None:
        q = msg.quaternion
        psi_ref = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        if not math.isfinite(psi_ref):
            self.get_logger().error("non-finite heading rejected", throttle_duration_sec=1.0)
            return
        ns = stamp_to_ns(msg.header.stamp)
        self._psi_ref, self._psi_ref_ns = psi_ref, ns
        if self.sync and ns in self._odom and ns != self._done:
            self._command(ns)

    def _command(self, ns: int) -> None:  # ns: the odometry stamp
        if not self.health.armed or self.health.stale:
            return
        t0 = time.perf_counter()
        stamp, psi, r, child = self._odom[ns]
        t = ns / 1e9
        tau_r = self.core.step(t, psi, r, self._psi_ref)
        out = WrenchStamped()
        out.header.stamp = stamp
        out.header.frame_id = child or "base_link"
        out.wrench.torque.z = tau_r
        self.pub.publish(out)
        self._done, self._last_msg = ns, out
        self.health.took(time.perf_counter() - t0)


def main(args: list[str] | None = None) -> int:
    return run_node(AutopilotNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
