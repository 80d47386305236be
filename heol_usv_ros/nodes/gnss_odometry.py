"""`gnss_odometry` adapter: GNSS fix + IMU (+ optional velocity) -> `odom` of the contract.

For drivers that publish no nav_msgs/Odometry (VRX's WAM-V: `gps/fix` NavSatFix and
`imu/data` Imu; u-blox receivers: `fix` and `fix_velocity`). One `odom` per fix, stamped
with the fix (`publish_on: imu`: one per IMU sample, the last fix's position carried by
the velocity to the sample's stamp, the velocity turned with the boat by the IMU's yaw
rate since the fix, so that the heading loop runs at the IMU's rate):
position in the local ENU frame `odom` anchored at the datum (the first fix
by default; pymap3d's geodetic2enu), orientation from the IMU sample nearest the fix,
twist in `base_link`: the world velocity (velocity topic, else the least-squares slope of
the recent fixes) turned by −ψ, r from the IMU. A fix and its epoch's velocity (stamped
within EPOCH_S) arrive on two topics in either order: a velocity that comes after its fix
replaces the older one the fix was given (`publish_on: fix` then waits for it, at most
until the next IMU sample). The velocity topic's type is
`velocity_type` (TwistWithCovarianceStamped, TwistStamped or Vector3Stamped, as drivers
publish it); when it gives nothing for 3 s, /diagnostics says so and names the type the
topic carries. Covariances are carried through: the fix's ENU position covariance, the
IMU's yaw and yaw-rate variances, the velocity's covariance rotated into the body frame
(the slope's from the fixes' covariance); where a source gives none, the declared noise
(`fix_std_m`, `heading_std_rad`, `velocity_std_mps`, `yaw_rate_std_rps`); zero, unknown,
where nothing is declared either.

Set the guidance's `period_s` to the fix period (it checks it from the stamps) and declare
the receiver's noise (`position_std`, `velocity_std`).
"""

from __future__ import annotations

import math
import time
from collections import deque

import numpy as np
from geometry_msgs.msg import TwistStamped, TwistWithCovarianceStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.geodesy import (
    Datum,
    base_of_antenna,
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
from heol_usv_ros.contract.position_gate import (
    JUMP,
    REACQUIRED,
    GateParams,
    PositionGate,
    gate_radius_m,
    horizontal_variance,
)
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_LATCHED,
    QOS_PUB,
    declare_all,
    keep_current,
    run_node,
    stream_subscription,
)
from heol_usv_ros.nodes.tf import OdometryTransform, frame_prefix, static_transform
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.GNSS_ODOMETRY
#: velocity_type: (message type, its ROS type name)
VELOCITY_TYPES = {
    "twist_with_covariance": (TwistWithCovarianceStamped,
                              "geometry_msgs/msg/TwistWithCovarianceStamped"),
    "twist": (TwistStamped, "geometry_msgs/msg/TwistStamped"),
    "vector3": (Vector3Stamped, "geometry_msgs/msg/Vector3Stamped"),
}
#: [s] with a velocity_topic and no velocity for this long, /diagnostics says so
VELOCITY_SILENCE_S = 3.0
#: [s] a velocity stamped this close to a fix is of the fix's epoch (a receiver stamps
#: both from one solution; they arrive on two topics, in either order)
EPOCH_S = 0.005


def slope(samples: deque) -> complex | None:
    """Least-squares slope [m/s] of (t [s], position complex [m]) samples; None if < 3."""
    if len(samples) < 3:
        return None
    t = np.array([s[0] for s in samples])
    z = np.array([s[1] for s in samples])
    t = t - t.mean()
    return complex(np.dot(t, z - z.mean()) / np.dot(t, t))


def slope_covariance(samples: deque, position_covariance, covariance_type: int
                     ) -> np.ndarray:
    """Covariance [m²/s²] of the least-squares slope of `samples` for white fix noise of
    the fix's east/north covariance: P / Σ(t − t̄)². Zero (unknown, as REP-145 has it)
    when the receiver gives none."""
    if covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN:
        return np.zeros((2, 2))
    t = np.array([s[0] for s in samples])
    s_tt = float(np.sum((t - t.mean()) ** 2))
    p = np.reshape(np.asarray(position_covariance, dtype=float), (3, 3))[:2, :2]
    return p / s_tt if s_tt > 0.0 else np.zeros((2, 2))


class GnssOdometryNode(Node):
    def __init__(self) -> None:
        super().__init__("gnss_odometry", **NODE_OPTIONS)
        v = self.values = declare_all(self, PARAMS)
        self.datum = None if v["datum_from_first_fix"] else Datum(
            v["datum_latitude_deg"], v["datum_longitude_deg"], v["datum_altitude_m"])
        self._imu: deque = deque(maxlen=400)  # (ns, quaternion, r, yaw var, r var)
        self._velocity = None  # (ns, v_east, v_north, 2x2 covariance)
        self._fixes: deque = deque()  # (t s, e + i n) for the velocity slope
        #: the last fix: (ns, east, north, up, v_east, v_north, 2x2 velocity covariance,
        #: 3x3 position covariance, (turn epoch, ∫ r dt at its stamp)), the antenna's
        self._fix_state: tuple | None = None
        #: ∫ r dt of the IMU's yaw rate [rad] at the latest IMU sample: (ns, value, r); the
        #: boat's turn since a fix is its value now less its value at the fix
        self._turned: tuple[int, float, float] | None = None
        self._turn_epoch = 0  # counts the restarts of that integral
        #: whether the last fix's velocity is of its own epoch (else the previous
        #: velocity or the slope, until the epoch's velocity arrives)
        self._fix_paired = False
        #: publish_on fix: the fix waiting for its epoch's velocity (stamp, fix's IMU),
        #: once a velocity has come after its fix
        self._pending: tuple | None = None
        self._late_velocity = False
        self._fix_stamps: deque = deque(maxlen=21)  # ns of the last accepted fixes
        self._period_said = False  # the velocity_period_s hint, logged once
        self.gate = PositionGate(self._gate_params(v))
        self._jump_since: float | None = None  # stamp [s] of the first fix of a jump
        keep_current(self, v, lambda values: setattr(self.gate, "params",
                                                     self._gate_params(values)))
        self.published = self.skipped = 0
        self.problem: tuple[Status, str] | None = (WARN, "waiting for a fix and the IMU")
        self.pub = self.create_publisher(Odometry, topics.ODOM.name, QOS_PUB)
        # The origin of odom, for missions in WGS-84 and viewers (latched: once known).
        self.pub_datum = self.create_publisher(NavSatFix, topics.DATUM.name, QOS_LATCHED)
        if self.datum is not None:
            self._publish_datum()
        stream_subscription(self, NavSatFix, v["fix_topic"], self._on_fix)
        stream_subscription(self, Imu, v["imu_topic"], self._on_imu)
        if v["publish_on"] not in ("fix", "imu"):
            raise ConfigError(f"publish_on: {v['publish_on']!r} is not fix or imu")
        if len(v["antenna_offset_m"]) != 2:
            raise ConfigError("antenna_offset_m: expected [x, y] in base_link [m]")
        if v["velocity_type"] not in VELOCITY_TYPES:
            raise ConfigError(f"velocity_type: {v['velocity_type']!r} is not one of "
                              f"{', '.join(VELOCITY_TYPES)}")
        self._velocity_since = time.monotonic()  # since the start or the last velocity
        if v["velocity_topic"]:
            stream_subscription(self, VELOCITY_TYPES[v["velocity_type"]][0],
                                v["velocity_topic"], self._on_velocity)
        # The antenna's lever arm as a static transform (REP-105): what a viewer or an
        # EKF needs to put the fixes where the antenna is.
        prefix = frame_prefix(self.get_namespace(), v["frame_prefix"])
        #: the odometry's body frame, as /tf and the viewer name it (REP-105)
        self.child_frame_id = prefix + v["child_frame_id"]
        self.tf = OdometryTransform(self, self.child_frame_id, v["publish_tf"])
        self.pub_static = (static_transform(
            self, self.child_frame_id, prefix + v["antenna_frame_id"],
            (*map(float, v["antenna_offset_m"]), 0.0)) if v["antenna_frame_id"] else None)
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        where = "the first fix" if self.datum is None else str(tuple(self.datum))
        self.get_logger().info(
            f"{self.resolve_topic_name(v['fix_topic'])} + "
            f"{self.resolve_topic_name(v['imu_topic'])}"
            + (f" + {self.resolve_topic_name(v['velocity_topic'])}" if v["velocity_topic"]
               else " (velocity from the fixes)")
            + f" -> {self.pub.topic_name}, ENU datum at {where}")

    @staticmethod
    def _gate_params(v: dict) -> GateParams:
        return GateParams(**{f: v[f] for f in GateParams.__dataclass_fields__})

    def _publish_datum(self) -> None:
        fix = NavSatFix()
        fix.header.stamp = self.get_clock().now().to_msg()
        fix.header.frame_id = self.values["frame_id"]
        fix.latitude, fix.longitude, fix.altitude = self.datum
        fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        self.pub_datum.publish(fix)

    def _periods(self) -> tuple[float, float] | None:
        """The median fix and IMU periods [s] seen, once there are ten of each."""
        fixes, imu = self._fix_stamps, [s[0] for s in self._imu][-21:]
        if len(fixes) < 11 or len(imu) < 11:
            return None
        return (float(np.median(np.diff(np.asarray(fixes)))) * 1e-9,
                float(np.median(np.diff(np.asarray(imu)))) * 1e-9)

    def _status(self) -> Status:
        values = {"published": str(self.published), "skipped_fixes": str(self.skipped),
                  "jumps_not_forwarded": str(self.gate.jumps),
                  "reacquisitions": str(self.gate.reacquisitions),
                  "datum": "" if self.datum is None else str(tuple(self.datum))}
        periods = self._periods()
        if periods is not None:
            values["fix_period_s"], values["imu_period_s"] = (f"{x:.3f}" for x in periods)
            fix_s, imu_s = periods
            if (self.values["publish_on"] == "imu" and fix_s > 1.5 * imu_s
                    and not self._period_said):
                # What the guidance must be told: its odometry comes at the IMU's rate,
                # but a new velocity only with each fix (doc/tuning.md).
                self._period_said = True
                self.get_logger().info(
                    f"fixes every {fix_s:.3f} s, odometry at the IMU's {imu_s:.3f} s: "
                    f"declare velocity_period_s: {fix_s:.3g} to the guidance (its "
                    f"estimator window counts one velocity per fix)")
        if self.problem is not None:
            return self.problem[0], self.problem[1], values
        silent = self._velocity_silence()
        if silent is not None:
            throttled(self.get_logger(), "warn", silent, 10.0)
            return WARN, silent, values
        return OK, "publishing odometry", values

    def _velocity_silence(self) -> str | None:
        """Why the configured velocity topic gives nothing (its type on the graph, when it
        is not the one configured), after VELOCITY_SILENCE_S; None otherwise."""
        topic = self.values["velocity_topic"]
        if not topic or time.monotonic() - self._velocity_since < VELOCITY_SILENCE_S:
            return None
        name = self.resolve_topic_name(topic)
        want = VELOCITY_TYPES[self.values["velocity_type"]][1]
        found = sorted({i.topic_type for i in self.get_publishers_info_by_topic(name)})
        why = (f"it carries {', '.join(found)}, velocity_type is "
               f"{self.values['velocity_type']} ({want})" if found and want not in found
               else "no publisher" if not found else f"{want}, but no message")
        return (f"no velocity on {name} for {time.monotonic() - self._velocity_since:.0f} s "
                f"({why}): velocity from the slope of the fixes")

    # One call site per severity: rclpy refuses a throttled call site whose severity
    # changes between calls ("Logger severity cannot be changed between calls"), which
    # killed the node on a NO_FIX followed by a NaN fix.
    def _skip_warn(self, reason: str) -> None:
        self.skipped += 1
        self.problem = (WARN, reason)
        throttled(self.get_logger(), "warn", reason, 1.0)

    def _skip_error(self, reason: str) -> None:
        self.skipped += 1
        self.problem = (ERROR, reason)
        throttled(self.get_logger(), "error", reason, 1.0)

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
        ns = stamp_to_ns(msg.header.stamp)
        self._imu.append((ns, (q.x, q.y, q.z, q.w), w.z,
                          msg.orientation_covariance[8], msg.angular_velocity_covariance[8]))
        turned = self._turned
        if turned is None or not ns > turned[0] or ns - turned[0] > 1e9:
            self._turned = (ns, 0.0, w.z)  # the start, time going back, or a gap: anew
            self._turn_epoch += 1
        else:  # trapezoid: the yaw rate is far quieter than the heading over 0.1 s
            self._turned = (ns, turned[1] + 0.5 * (turned[2] + w.z) * (ns - turned[0]) * 1e-9,
                            w.z)
        if self._pending is not None and ns > self._fix_state[0] + EPOCH_S * 1e9:
            self._publish_pending()  # the fix's own velocity did not come in time
        if self.values["publish_on"] == "imu":
            self._carry(msg)

    def _on_velocity(self, msg) -> None:
        """A world (ENU) velocity, TwistWithCovarianceStamped, TwistStamped or
        Vector3Stamped (the last two without covariance: zero, unknown)."""
        if isinstance(msg, Vector3Stamped):
            lin, cov = msg.vector, np.zeros((2, 2))
        elif isinstance(msg, TwistStamped):
            lin, cov = msg.twist.linear, np.zeros((2, 2))
        else:
            lin, c = msg.twist.twist.linear, msg.twist.covariance
            cov = np.array([[c[0], c[1]], [c[6], c[7]]])
        if not (math.isfinite(lin.x) and math.isfinite(lin.y)):
            return
        ns = stamp_to_ns(msg.header.stamp)
        self._velocity = (ns, lin.x, lin.y, cov)
        self._velocity_since = time.monotonic()
        fs = self._fix_state
        if fs is not None and not self._fix_paired and abs(ns - fs[0]) <= EPOCH_S * 1e9:
            # The last fix's own velocity, come after it: carry the position with it.
            self._fix_state = (*fs[:4], lin.x, lin.y, cov, *fs[7:])
            self._fix_paired = self._late_velocity = True
            if self._pending is not None:
                self._publish_pending()

    def _nearest_imu(self, ns: int):
        if not self._imu:
            return None
        best = min(self._imu, key=lambda s: abs(s[0] - ns))
        return best if abs(best[0] - ns) <= self.values["imu_timeout_s"] * 1e9 else None

    def _on_fix(self, msg: NavSatFix) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        if self._pending is not None:  # the previous fix's velocity never came
            self._publish_pending()
        if msg.status.status < NavSatStatus.STATUS_FIX:
            self._skip_warn("GNSS receiver reports no fix: no odometry")
            return
        if not all(map(math.isfinite, (msg.latitude, msg.longitude, msg.altitude))):
            self._skip_error("non-finite fix rejected")
            return
        bad = fix_out_of_range(msg.latitude, msg.longitude, msg.altitude)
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
            self._publish_datum()
        e, n, u = enu_of_fix(msg.latitude, msg.longitude, msg.altitude, self.datum)
        if self._fix_stamps and ns <= self._fix_stamps[-1]:
            self._fix_stamps.clear()  # time went back
            self.gate.reset()
        self._fix_stamps.append(ns)
        t = ns * 1e-9
        fixes = self._fixes
        if fixes and t <= fixes[-1][0]:
            fixes.clear()  # time went back (a replay restarted): start over
        if not self._gated(t, e, n, msg.position_covariance):
            return
        fixes.append((t, complex(e, n)))
        while fixes and fixes[0][0] < t - self.values["velocity_window_s"]:
            fixes.popleft()
        vel = self._velocity
        if vel is not None and abs(vel[0] - ns) <= self.values["imu_timeout_s"] * 1e9:
            v_e, v_n, cov_v = vel[1], vel[2], vel[3]
            paired = abs(vel[0] - ns) <= EPOCH_S * 1e9
        else:
            paired = False
            s = slope(fixes)
            if s is None and not self.values["velocity_topic"]:
                self._skip_warn("velocity: waiting for three fixes")
                return
            # None: nothing yet but this epoch's velocity, which may come after the fix
            v_e, v_n = (math.nan, math.nan) if s is None else (s.real, s.imag)
            cov_v = np.zeros((2, 2)) if s is None else slope_covariance(
                fixes, msg.position_covariance, msg.position_covariance_type)
        self.gate.velocity(v_e, v_n, 0.5 * float(cov_v[0, 0] + cov_v[1, 1]))
        turned = self._turned  # ∫ r dt at the fix's stamp, from the nearest IMU sample on
        at_fix = 0.0 if turned is None else turned[1] + turned[2] * (ns - turned[0]) * 1e-9
        self._fix_state = (ns, e, n, u, v_e, v_n, cov_v,
                           np.reshape(np.asarray(msg.position_covariance, dtype=float), (3, 3)),
                           (self._turn_epoch, at_fix))
        self._fix_paired = paired
        if self.values["publish_on"] == "fix":
            self._pending = (msg.header.stamp, imu)
            # Where the epoch's velocity has come after its fix before, wait for it; the
            # next IMU sample or fix publishes with the older one if it does not come.
            if paired or not (self._late_velocity or math.isnan(v_e)):
                self._publish_pending()

    def _gated(self, t: float, e: float, n: float, position_covariance) -> bool:
        """Whether the fix at t [s], (e, n) [m] goes on: a jump from the track is not
        forwarded (WARN at once, ERROR once the jump has lasted fix_timeout_s); a
        re-acquisition starts the track, and the slope of the fixes, anew."""
        cov = np.reshape(np.asarray(position_covariance, dtype=float), (3, 3))[:2, :2]
        var = horizontal_variance(cov, self.values["fix_std_m"])
        track = self.gate.track
        verdict = self.gate.check(t, e, n, var)
        if verdict == JUMP:
            r = gate_radius_m(t - track.t_s, var, track, self.gate.params)
            if self._jump_since is None:
                self._jump_since = t
            why = (f"fix {self.gate.last_offset_m:.2f} m from where the last accepted fix, "
                   f"carried by its velocity, puts the boat (gate {r:.2f} m): a jump, not "
                   f"forwarded ({self.gate.streak} in a row, {self.gate.jumps} so far)")
            if t - self._jump_since > self.values["fix_timeout_s"]:
                self._skip_error(why)
            else:
                self._skip_warn(why)
            return False
        if verdict == REACQUIRED:
            self._fixes.clear()
            self.get_logger().warn(
                f"GNSS re-acquired {self.gate.last_offset_m:.2f} m off the old track after "
                f"{self.gate.params.reacquire_fixes} consistent fixes: a new start "
                "(the guidance's window restarts on the jump)")
        self._jump_since = None
        return True

    def _publish_pending(self) -> None:
        """publish_on fix: the odometry of the last fix, with the velocity it has."""
        stamp, (_, quat, r, yaw_var, r_var) = self._pending
        self._pending = None
        _, e, n, u, v_e, v_n, cov_v, pos_cov, _ = self._fix_state
        if math.isnan(v_e):
            self._skip_warn("velocity: waiting for three fixes or the velocity topic")
            return
        self._publish(stamp, e, n, u, v_e, v_n, cov_v, pos_cov, quat, r, yaw_var, r_var)

    def _carry(self, msg: Imu) -> None:
        """publish_on imu: odometry at this IMU sample, the position of the last fix
        carried by its velocity to the sample's stamp."""
        ns = stamp_to_ns(msg.header.stamp)
        if self._fix_state is None:
            return
        t_fix, e, n, u, v_e, v_n, cov_v, pos_cov, (epoch, at_fix) = self._fix_state
        if math.isnan(v_e):
            self._skip_warn("velocity: waiting for three fixes or the velocity topic")
            return
        dt = (ns - t_fix) * 1e-9
        if not abs(dt) <= self.values["fix_timeout_s"]:
            self._skip_error(f"no fix within {self.values['fix_timeout_s']} s of the IMU "
                             f"sample stamped {ns * 1e-9:.3f} s: no odometry")
            return
        q, w = msg.orientation, msg.angular_velocity
        pos_cov = pos_cov.copy()
        pos_cov[:2, :2] += cov_v * dt * dt  # the carried position is as good as v dt
        # The velocity turns with the boat since the fix (by the integrated yaw rate: a
        # boat's velocity through the water keeps its place in the body frame); the
        # position moves along the chord, the velocity at half the turn.
        turn = (self._turned[1] - at_fix if self._turned is not None
                and epoch == self._turn_epoch else 0.0)
        v = complex(v_e, v_n)
        p = complex(e, n) + v * dt * complex(math.cos(turn / 2), math.sin(turn / 2))
        v *= complex(math.cos(turn), math.sin(turn))
        self._publish(msg.header.stamp, p.real, p.imag, u, v.real, v.imag,
                      rotated_covariance(cov_v, turn) if turn else cov_v, pos_cov,
                      (q.x, q.y, q.z, q.w), w.z, msg.orientation_covariance[8],
                      msg.angular_velocity_covariance[8])

    def _publish(self, stamp, e: float, n: float, u: float, v_e: float, v_n: float,
                 cov_v: np.ndarray, pos_cov: np.ndarray, quat, r: float, yaw_var: float,
                 r_var: float) -> None:
        """`odom` of the antenna's ENU position and world velocity, for base_link."""
        psi = yaw_of_quaternion(*quat)
        off = self.values["antenna_offset_m"]
        if off[0] or off[1]:  # the antenna's position and velocity, not base_link's
            e, n, v_e, v_n = base_of_antenna(e, n, v_e, v_n, psi, r, off[0], off[1])
        u_b, v_b = body_velocity(v_e, v_n, psi)
        out = Odometry()
        out.header.stamp = stamp
        out.header.frame_id = self.values["frame_id"]
        out.child_frame_id = self.child_frame_id
        pose = out.pose.pose
        pose.position.x, pose.position.y, pose.position.z = e, n, u
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = quat
        out.pose.covariance, out.twist.covariance = odometry_covariances(
            pos_cov, yaw_var, rotated_covariance(cov_v, -psi), r_var, self.values)
        out.twist.twist.linear.x, out.twist.twist.linear.y = u_b, v_b
        out.twist.twist.angular.z = r
        self.pub.publish(out)
        self.tf.publish(out)
        self.published += 1
        self.problem = None


def odometry_covariances(pos_cov: np.ndarray, yaw_var: float, vel_cov_body: np.ndarray,
                         r_var: float, declared: dict) -> tuple[list[float], list[float]]:
    """The pose and twist covariances (6x6, row-major, REP-145) of the odometry: what the
    sources give, and where a source gives none (a zero block) the declared noise squared
    (fix_std_m for x, y; heading_std_rad; velocity_std_mps for u, v; yaw_rate_std_rps).
    Left 0 (unknown) where nothing is declared either."""
    pc = np.zeros((6, 6))
    pc[:3, :3] = pos_cov
    if not pc[:2, :2].any():
        pc[0, 0] = pc[1, 1] = declared["fix_std_m"] ** 2
    pc[5, 5] = yaw_var if yaw_var > 0.0 else declared["heading_std_rad"] ** 2
    tc = np.zeros((6, 6))
    tc[:2, :2] = vel_cov_body
    if not tc[:2, :2].any():
        tc[0, 0] = tc[1, 1] = declared["velocity_std_mps"] ** 2
    tc[5, 5] = r_var if r_var > 0.0 else declared["yaw_rate_std_rps"] ** 2
    return pc.ravel().tolist(), tc.ravel().tolist()


def main(args: list[str] | None = None) -> int:
    return run_node(GnssOdometryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
