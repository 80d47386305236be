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

from heol_usv_ros.contract import cdr, parameters, topics
from heol_usv_ros.contract.messages import stamp_to_ns, yaw_of_quaternion
from heol_usv_ros.control.autopilot import AutopilotParams, HeadingAutopilot
from heol_usv_ros.control.vessel_controller import Steer
from heol_usv_ros.nodes.command_stamps import CommandStampGate
from heol_usv_ros.nodes.health import Health, SinceReport, has_listener
from heol_usv_ros.nodes.lifecycle import ArmedLifecycle
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_PUB,
    declare_all,
    run_node,
    safety_refusal,
    stream_subscription,
    update_core,
    warn_undeclared_limits,
)
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.AUTOPILOT
_CORE = tuple(f.name for f in fields(AutopilotParams))


class AutopilotNode(ArmedLifecycle):
    def __init__(self, namespace: str | None = None) -> None:
        super().__init__("autopilot", namespace=namespace, **NODE_OPTIONS)
        values = declare_all(self, PARAMS)
        try:
            self.core = HeadingAutopilot(AutopilotParams(**{k: values[k] for k in _CORE}))
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        #: the controller's heading stage, hosted
        self.steer = Steer(self.core)
        self.sync = bool(values["sync_heading"])
        warn_undeclared_limits(self, values)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.health = Health(self, lambda: self.lifecycle_state == "active",
                             values["odom_timeout_s"],
                             on_stale=self._publish_zero, on_disarm=self._publish_zero,
                             extra=lambda: {"saturated": str(self.core.saturated)},
                             checks=self._problems,
                             errors=lambda: self._peers_down() + self.stamps.problems())
        self.frame_id = values["frame_id"]
        self.health.max_age_s = values["max_odom_age_s"]
        self.health.max_lead_s = values["max_odom_lead_s"]
        # A heading setpoint answers an odometry sample: as old as the odometry may be.
        self.stamps = CommandStampGate(self, values["max_odom_age_s"], values["max_cmd_lead_s"],
                                       timeout_name="max_odom_age_s")
        # Recent odometry by stamp, to pair each heading with the state it was computed from.
        self._odom: OrderedDict[int, tuple] = OrderedDict()
        self._psi_ref: float | None = None
        self._psi_ref_ns: int | None = None
        self._done: int | None = None
        #: (body frame, τ_r) of the yaw moment that answered `_done` (a retry re-sends it)
        self._last: tuple[str, float] | None = None
        self._since = SinceReport("saturated", "clipped", "integral_held")
        self.pub = self.create_publisher(WrenchStamped, topics.YAW_MOMENT.name, QOS_PUB)
        stream_subscription(self, Odometry, topics.ODOM.name, self._on_odom, view=True)
        stream_subscription(self, QuaternionStamped, topics.HEADING.name, self._on_heading,
                            view=True)
        p = self.core.params
        self.get_logger().info(f"{p.type} autopilot, k_psi {p.k_psi}, k_r {p.k_r}, "
                               f"gamma {p.gamma} 1/s, sync_heading {self.sync}")
        self.enable_estop(self._publish_zero)
        self.start_lifecycle(values["armed"], self.health.armed_changed, values["autostart"])

    def _on_set_parameters(self, params):
        refused = self.arming_refusal(params) or safety_refusal(params, self.health.armed)
        if refused is not None:
            return refused
        updates = {p.name: p.value for p in params}
        result_ = update_core(self, self.core, updates)
        if result_.successful:
            if "sync_heading" in updates:
                self.sync = bool(updates["sync_heading"])
            if "odom_timeout_s" in updates:
                self.health.timeout_s = updates["odom_timeout_s"]
            self.health.max_age_s = updates.get("max_odom_age_s", self.health.max_age_s)
            self.health.max_lead_s = updates.get("max_odom_lead_s", self.health.max_lead_s)
            self.stamps.timeout_s = self.health.max_age_s
            self.stamps.max_lead_s = updates.get("max_cmd_lead_s", self.stamps.max_lead_s)
            if "armed" in updates:
                self.follow_armed(bool(updates["armed"]))
        return result_

    def _problems(self) -> list[str]:
        """Problems upstream or downstream of the autopilot, and a heading loop working at
        its limits since the last report, for /diagnostics."""
        problems = self._inputs_missing()
        n = self._since.take()
        p = self.core.params
        for key, what in (("saturated", f"yaw moment at its limit (yaw_moment_max "
                                        f"{p.yaw_moment_max:g} N.m)"),
                          ("clipped", f"heading error beyond heading_error_max "
                                      f"({p.heading_error_max:.3g} rad)"),
                          ("integral_held", f"heading integral held at integral_limit "
                                            f"({p.integral_limit:.3g} rad.s)")):
            share = SinceReport.share_over(n, key)
            if share is not None:
                problems.append(f"{what} in {share:.0f} % of the steps")
        return problems

    def _peers_down(self) -> list[str]:
        """The guidance gone quiet (issue 35: a node that dies is seen by its peers): its
        heading setpoint older than the odometry by more than odom_timeout_s."""
        if self._psi_ref_ns is None:
            return []
        last = next(reversed(self._odom), None)
        age = 0.0 if last is None else (last - self._psi_ref_ns) * 1e-9
        if age > self.health.timeout_s:
            return [f"heading setpoint over {self.health.timeout_s} s older than the "
                    "odometry: the guidance is down (holding the last psi*; its surge force "
                    "commands stopped with it)"]
        return []

    def _inputs_missing(self) -> list[str]:
        problems = []
        if self._psi_ref_ns is None:
            problems.append("waiting for a heading setpoint on cmd/heading")
        if not has_listener(self, self.pub.topic_name):
            problems.append(f"nobody subscribes to {self.pub.topic_name}: no vessel driver")
        return problems

    def _publish_zero(self) -> None:
        """Zero yaw moment, stamped with the last odometry."""
        if self._last is None:
            return
        self.pub.publish(_yaw_moment(self._done, self._last[0], 0.0))

    def _on_odom(self, msg: Odometry) -> None:
        if self.health.odometry_refusal(msg, self.frame_id) is not None:
            return
        ns = stamp_to_ns(msg.header.stamp)
        q = msg.pose.pose.orientation
        psi = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        r = msg.twist.twist.angular.z
        if not (math.isfinite(psi) and math.isfinite(r)):
            self.health.rejected += 1
            throttled(self.get_logger(), "error", "non-finite odometry rejected", 1.0)
            return
        # A sample already answered (one not answered yet is a sample like any other: its
        # heading may still be on its way).
        if ns == self._done and self._last is not None and self.health.armed:
            if self.health.retry(ns):
                self.pub.publish(_yaw_moment(ns, *self._last))
            elif self.health.stale:
                self._publish_zero()
            return
        last = next(reversed(self._odom), None)
        if not self.health.odometry():
            # Disarmed: zero yaw moment for this sample.
            self.pub.publish(_yaw_moment(ns, msg.child_frame_id or "base_link", 0.0))
            return
        if self.health.fresh_start or (last is not None and ns < last):
            self.health.fresh_start = False
            self.core.reset()
            self._odom.clear()
        self._odom[ns] = (psi, r, msg.child_frame_id or "base_link")
        while len(self._odom) > 50:
            self._odom.popitem(last=False)
        # The heading of this stamp may have overtaken its odometry on the way here.
        if self._psi_ref is not None and (not self.sync or self._psi_ref_ns == ns):
            self._command(ns)

    def _on_heading(self, msg: QuaternionStamped) -> None:
        q = msg.quaternion
        psi_ref = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        if not math.isfinite(psi_ref):
            throttled(self.get_logger(), "error", "non-finite heading rejected", 1.0)
            return
        ns = stamp_to_ns(msg.header.stamp)
        if self.stamps.refusal(topics.HEADING.name, ns) is not None:
            self.health.rejected += 1
            return  # too far ahead or too old: the setpoint held stands
        self._psi_ref, self._psi_ref_ns = psi_ref, ns
        if self.sync and ns in self._odom and ns != self._done:
            self._command(ns)

    def _command(self, ns: int) -> None:  # ns: the odometry stamp
        if not self.health.armed or self.health.stale:
            return
        t0 = time.perf_counter()
        psi, r, body_frame = self._odom[ns]
        t = ns / 1e9
        tau_r = self.steer(t, psi, r, self._psi_ref)
        self._since.add(saturated=self.core.saturated, clipped=self.core.clipped,
                        integral_held=self.core.integral_held)
        self.pub.publish(_yaw_moment(ns, body_frame, tau_r))
        self._done, self._last = ns, (body_frame, tau_r)
        self.health.took(time.perf_counter() - t0)


def _yaw_moment(ns: int, body_frame: str, tau_r: float) -> bytes:
    """cmd/yaw_moment of stamp ns [ns]: torque.z = τ_r [N.m] in body_frame."""
    return cdr.wrench_stamped(ns, body_frame, (0.0, 0.0, 0.0), (0.0, 0.0, tau_r))


def main(args: list[str] | None = None) -> int:
    return run_node(AutopilotNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
