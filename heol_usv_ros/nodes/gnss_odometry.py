"""`gnss_odometry` adapter: GNSS fix + IMU (+ optional velocity) -> `odom` of the contract.

For drivers that publish no nav_msgs/Odometry (VRX's WAM-V: `gps/fix` NavSatFix and
`imu/data` Imu; u-blox receivers: `fix` and `fix_velocity`). One `odom` per fix, stamped
with the fix: position in the local ENU frame `odom` anchored at the datum (the first fix
by default; pymap3d's geodetic2enu), orientation from the IMU sample nearest the fix,
twist in `base_link`: the world velocity (velocity topic, else the least-squares slope of
the recent fixes) turned by −ψ, r from the IMU. Covariances are carried through: the fix's
ENU position covariance, the IMU's yaw and yaw-rate variances, the velocity's covariance
rotated into the body frame.

Set the guidance's `period_s` to the fix period (it checks it from the stamps) and declare
the receiver's noise (`position_std`, `velocity_std`).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.geodesy import (
    Datum,
    body_velocity,
    enu_of_fix,
    fix_out_of_range,
    rotated_covariance,
)
from heol_usv_ros.contract.messages import (
    quaternion_problem,
    stamp_to_ns,
    yaw_of_quaternion,
)
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_PUB,
    declare_all,
    run_node,
    stream_subscription,
)

PARAMS = parameters.GNSS_ODOMETRY


def slope(samples: deque) -> complex | None:
    """Least-squares slope [m/s] of (t [s], position complex [m]) samples; None if < 3."""
    if len(samples) < 3:
        return None
    t = np.array([s[0] for s in samples])
    z = np.array([s[1] for s in samples])
    t = t - t.mean()
    return complex(np.dot(t, z - z.mean()) / np.dot(t, t))


class GnssOdometryNode(Node):
    def __init__(self) -> None:
        super().__init__("gnss_odometry", **NODE_OPTIONS)
        v = self.values = declare_all(self, PARAMS)
        self.datum = None if v["datum_from_first_fix"] else Datum(
            v["datum_latitude_deg"], v["datum_longitude_deg"], v["datum_altitude_m"])
        self._imu: deque = deque(maxlen=400)  # (ns, quaternion, r, yaw var, r var)
        self._velocity = None  # (ns, v_east, v_north, 2x2 covariance)
        self._fixes: deque = deque()  # (t s, e + i n) for the velocity slope
        self.published = self.skipped = 0
        self.problem: tuple[Status, str] | None = (WARN, "waiting for a fix and the IMU")
        self.pub = self.create_publisher(Odometry, topics.ODOM.name, QOS_PUB)
        stream_subscription(self, NavSatFix, v["fix_topic"], self._on_fix)
        stream_subscription(self, Imu, v["imu_topic"], self._on_imu)
        if v["velocity_topic"]:
            stream_subscription(self, TwistWithCovarianceStamped, v["velocity_topic"],
                                self._on_velocity)
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        where = "the first fix" if self.datum is None else str(tuple(self.datum))
        self.get_logger().info(
            f"{self.resolve_topic_name(v['fix_topic'])} + "
            f"{self.resolve_topic_name(v['imu_topic'])}"
            + (f" + {self.resolve_topic_name(v['velocity_topic'])}" if v["velocity_topic"]
               else " (velocity from the fixes)")
            + f" -> {self.pub.topic_name}, ENU datum at {where}")

    def _status(self) -> Status:
        values = {"published": str(self.published), "skipped_fixes": str(self.skipped),
                  "datum": "" if self.datum is None else str(tuple(self.datum))}
        if self.problem is not None:
            return self.problem[0], self.problem[1], values
        return OK, "publishing odometry", values

    # One call site per severity: rclpy refuses a throttled call site whose severity
    # changes between calls ("Logger severity cannot be changed between calls"), which
    # killed the node on a NO_FIX followed by a NaN fix.
    def _skip_warn(self, reason: str) -> None:
        self.skipped += 1
        self.problem = (WARN, reason)
        self.get_logger().warn(reason, throttle_duration_sec=1.0)

    def _skip_error(self, reason: str) -> None:
        self.skipped += 1
        self.problem = (ERROR, reason)
        self.get_logger().error(reason, throttle_duration_sec=1.0)

    def _on_imu(self, msg: Imu) -> None:
        q, w = msg.orientation, msg.angular_velocity
        if msg.orientation_covariance[0] == -1.0:  # REP-145: no orientation estimate
            self._skip_error("IMU gives no orientation (orientation_covariance[0] = -1): "
                             "a heading source is needed")
            return
        problem = quaternion_problem(q) or (None if math.isfinite(w.z) else
                                            "yaw rate not finite")
        if problem is not None:
            self._skip_error(f"IMU sample refused: {problem}")
            return
        self._imu.append((stamp_to_ns(msg.header.stamp), (q.x, q.y, q.z, q.w), w.z,
                          msg.orientation_covariance[8], msg.angular_velocity_covariance[8]))

    def _on_velocity(self, msg: TwistWithCovarianceStamped) -> None:
        lin = msg.twist.twist.linear
        if not (math.isfinite(lin.x) and math.isfinite(lin.y)):
            return
        c = msg.twist.covariance
        self._velocity = (stamp_to_ns(msg.header.stamp), lin.x, lin.y,
                          np.array([[c[0], c[1]], [c[6], c[7]]]))

    def _nearest_imu(self, ns: int):
        if not self._imu:
            return None
        best = min(self._imu, key=lambda s: abs(s[0] - ns))
        return best if abs(best[0] - ns) <= self.values["imu_timeout_s"] * 1e9 else None

    def _on_fix(self, msg: NavSatFix) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        if msg.status.status < NavSatStatus.STATUS_FIX:
            self._skip_warn("GNSS receiver reports no fix: no odometry")
            return
        if not all(map(math.isfinite, (msg.latitude, msg.longitude, msg.altitude))):
            self._skip_error("non-finite fix rejected")
            return
        bad = fix_out_of_range(msg.latitude, msg.longitude)
        if bad:
            self._skip_error(f"fix rejected: {bad}")
            return
        imu = self._nearest_imu(ns)
        if imu is None:
            self._skip_error(f"no IMU sample within {self.values['imu_timeout_s']} s of the "
                       f"fix stamped {ns * 1e-9:.3f} s: no odometry")
            return
        if self.datum is None:
            self.datum = Datum(msg.latitude, msg.longitude, msg.altitude)
            self.get_logger().info(f"ENU datum: first fix {tuple(self.datum)}")
        e, n, u = enu_of_fix(msg.latitude, msg.longitude, msg.altitude, self.datum)
        t = ns * 1e-9
        fixes = self._fixes
        if fixes and t <= fixes[-1][0]:
            fixes.clear()  # time went back (a replay restarted): start over
        fixes.append((t, complex(e, n)))
        while fixes and fixes[0][0] < t - self.values["velocity_window_s"]:
            fixes.popleft()
        _, quat, r, yaw_var, r_var = imu
        psi = yaw_of_quaternion(*quat)
        vel = self._velocity
        if vel is not None and abs(vel[0] - ns) <= self.values["imu_timeout_s"] * 1e9:
            v_e, v_n, cov_v = vel[1], vel[2], vel[3]
        else:
            s = slope(fixes)
            if s is None:
                self._skip_warn("velocity: waiting for three fixes")
                return
            v_e, v_n = s.real, s.imag
            cov_v = np.full((2, 2), np.nan)  # unknown
        u_b, v_b = body_velocity(v_e, v_n, psi)
        out = Odometry()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.values["frame_id"]
        out.child_frame_id = self.values["child_frame_id"]
        pose = out.pose.pose
        pose.position.x, pose.position.y, pose.position.z = e, n, u
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = quat
        pc = np.zeros((6, 6))
        pc[:3, :3] = np.reshape(msg.position_covariance, (3, 3))
        pc[5, 5] = yaw_var
        out.pose.covariance = pc.ravel().tolist()
        out.twist.twist.linear.x, out.twist.twist.linear.y = u_b, v_b
        out.twist.twist.angular.z = r
        tc = np.zeros((6, 6))
        tc[:2, :2] = rotated_covariance(cov_v, -psi)
        tc[5, 5] = r_var
        out.twist.covariance = tc.ravel().tolist()
        self.pub.publish(out)
        self.published += 1
        self.problem = None


def main(args: list[str] | None = None) -> int:
    return run_node(GnssOdometryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
