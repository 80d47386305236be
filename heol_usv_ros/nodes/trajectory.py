"""`trajectory` node: publishes a time-parametrized reference (latched).

`reference/trajectory` (MultiDOFJointTrajectory: header.stamp = start time, points every
`sample_period_s` with position, velocity, acceleration) and `reference/path` (nav_msgs/Path,
for display). The guidance evaluates it at each odometry stamp. Republished when a
parameter changes.

Missions (`mission`, nav_msgs/Path, at any time): waypoints in `frame_id` [m], or in
`wgs84` (position.x = longitude, y = latitude [deg], through the datum gnss/datum carries
or the declared one). The reference then starts where the boat is (its last odometry) when
the mission arrives, joins the path at `mission_accel_mps2`, cruises at
`mission_speed_mps` and holds the last waypoint (`control/mission.py`); a new mission
replaces the old one from where the boat is; an empty path holds the boat where it is.
"""

from __future__ import annotations

import math
import time

from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import NavSatFix
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.geodesy import Datum, enu_of_fix, fix_out_of_range
from heol_usv_ros.contract.messages import stamp_to_s, yaw_of_quaternion
from heol_usv_ros.control.mission import Mission
from heol_usv_ros.control.reference import Offset, reference_from_dict, sample_reference
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.reference_msgs import path_msg, trajectory_msg
from heol_usv_ros.nodes.runtime import NODE_OPTIONS, QOS_LATCHED, declare_all, result, run_node
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.TRAJECTORY
#: A datum on gnss/datum further than this from the declared one [deg] is a mismatch.
DATUM_TOLERANCE_DEG = 1e-7
WGS84 = "wgs84"
#: A mission is refused when the boat's last odometry is older than this on the node's
#: clock [s] (its position would be where the boat was).
MAX_ODOM_AGE_S = 1.0
PENDING_S = 1.0  # [s] wall: a first mission waits this long for an odometry sample
#: More waypoints than this in one mission is refused (before a spline is built of them).
MAX_MISSION_WAYPOINTS = 10_000
#: Parameters that shape missions only: changing them does not republish the reference.
MISSION_KEYS = frozenset({"mission_speed_mps", "mission_accel_mps2", "datum_from_adapter",
                          "datum_latitude_deg", "datum_longitude_deg", "datum_altitude_m"})


def _pair(values, key: str) -> list[float]:
    v = list(values[key])
    if len(v) != 2:
        raise ConfigError(f"{key}: expected [x, y], got {v}")
    return v


def reference_spec(values: dict) -> dict:
    """The core's reference mapping from the node's parameter values."""
    kind = values["type"]
    if kind == "line":
        return {"type": kind, "start": _pair(values, "start"),
                "velocity": _pair(values, "velocity")}
    if kind == "circle":
        return {"type": kind, "centre": _pair(values, "centre"), "radius": values["radius"],
                "omega": values["omega"], "phase": values["phase"]}
    if kind == "figure8":
        return {"type": kind, "centre": _pair(values, "centre"), "length": values["length"],
                "width": values["width"], "speed": values["speed"]}
    if kind == "waypoints":
        pts = list(values["points"])
        if len(pts) % 2:
            raise ConfigError(f"points: expected an even number of values, got {len(pts)}")
        return {"type": kind, "points": [pts[i:i + 2] for i in range(0, len(pts), 2)],
                "speed": values["speed"]}
    raise ConfigError(f"type: {kind!r} is not one of line, circle, figure8, waypoints")


class TrajectoryNode(Node):
    def __init__(self) -> None:
        super().__init__("trajectory", **NODE_OPTIONS)
        self.values = declare_all(self, PARAMS)
        self.pub_traj = self.create_publisher(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                              QOS_LATCHED)
        self.pub_path = self.create_publisher(Path, topics.PATH.name, QOS_LATCHED)
        self._sampled = None
        self._boat: tuple[float, complex, complex] | None = None  # t, position, velocity
        self._adapter_datum: Datum | None = None
        self._mission_problem: str | None = None
        self.missions = 0
        try:
            if self.values["type"] != "mission":
                self._publish(self.values)
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        # The pose is needed only when a mission arrives: read raw, deserialised then (each
        # of 100 odometry messages a second cost this node most of its CPU), and for a
        # timed reference only from the first mission on (that one waits for a sample).
        self._odom_raw: bytes | None = None
        self._odom_sub = None
        self._pending: tuple[Path, float] | None = None  # a mission waiting for odometry
        if self.values["type"] == "mission":
            self._subscribe_odom()
        self.create_subscription(Path, topics.MISSION.name, self._on_mission, 10)
        self.create_subscription(NavSatFix, topics.DATUM.name, self._on_datum, QOS_LATCHED)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.diagnostics = DiagnosticsPublisher(self, self._status)

    def _status(self) -> Status:
        s = self._sampled
        mismatch = self._datum_mismatch()
        if s is None:
            values = {"type": self.values["type"], "missions": str(self.missions)}
            if mismatch:
                return ERROR, mismatch, values
            return OK, f"waiting for a mission on {topics.MISSION.name}", values
        values = {"type": self.values["type"], "points": str(len(s.times)),
                  "t_start_s": f"{s.times[0]:.3f}", "t_end_s": f"{s.t_end:.3f}",
                  "missions": str(self.missions)}
        if mismatch:
            return ERROR, mismatch, values
        if self._mission_problem:
            return WARN, f"last mission refused: {self._mission_problem}", values
        now = self.get_clock().now().nanoseconds * 1e-9
        if now > s.t_end:
            return WARN, f"reference ended at t={s.t_end:.1f} s (now {now:.1f} s)", values
        if self.missions:
            return OK, f"mission {self.missions}: to {len(s.times)} points, holding the " \
                       f"last one from t={s.t_end - self.values['duration_s']:.1f} s", values
        return OK, f"publishing a {self.values['type']} reference", values

    # Missions ------------------------------------------------------------------------

    def _declared_datum(self) -> Datum | None:
        v = self.values
        if v["datum_from_adapter"]:
            return None
        return Datum(v["datum_latitude_deg"], v["datum_longitude_deg"], v["datum_altitude_m"])

    def _datum(self) -> Datum | None:
        return self._declared_datum() or self._adapter_datum

    def _datum_mismatch(self) -> str | None:
        declared, adapter = self._declared_datum(), self._adapter_datum
        if declared is None or adapter is None:
            return None
        if max(abs(declared[0] - adapter[0]), abs(declared[1] - adapter[1])) <= \
                DATUM_TOLERANCE_DEG and abs(declared[2] - adapter[2]) <= 0.01:
            return None
        return (f"datum mismatch: declared {tuple(declared)}, {topics.DATUM.name} carries "
                f"{tuple(adapter)}")

    def _on_datum(self, msg: NavSatFix) -> None:
        bad = fix_out_of_range(msg.latitude, msg.longitude, msg.altitude)
        if bad:
            self.get_logger().error(f"{topics.DATUM.name} refused: {bad}")
            return
        self._adapter_datum = Datum(msg.latitude, msg.longitude, msg.altitude)
        mismatch = self._datum_mismatch()
        if mismatch:
            self.get_logger().error(mismatch)
        else:
            self.get_logger().info(f"datum {tuple(self._adapter_datum)} from {topics.DATUM.name}")

    def _subscribe_odom(self) -> None:
        self._odom_sub = self.create_subscription(Odometry, topics.ODOM.name,
                                                  self._on_odom_raw, 10, raw=True)
        self.create_timer(PENDING_S / 2, self._pending_timeout,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_odom_raw(self, data: bytes) -> None:
        self._odom_raw = data
        if self._pending is not None:
            msg, self._pending = self._pending[0], None
            self._take_mission(msg)

    def _pending_timeout(self) -> None:
        if self._pending is not None and time.monotonic() > self._pending[1]:
            msg, self._pending = self._pending[0], None
            self._take_mission(msg)  # refused: no odometry

    def _boat_state(self) -> tuple[float, complex, complex] | None:
        """(t [s], position [m], velocity [m/s], world) of the newest good odometry."""
        if self._odom_raw is not None:
            self._on_odom(deserialize_message(self._odom_raw, Odometry))
            self._odom_raw = None
        return self._boat

    def _on_odom(self, msg: Odometry) -> None:
        p, q, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist.linear
        psi = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        body = complex(tw.x, tw.y)
        values = (p.x, p.y, psi, tw.x, tw.y)
        if msg.header.frame_id != self.values["frame_id"] or not all(map(math.isfinite, values)):
            return  # the guidance reports bad odometry; a mission starts from a good one
        self._boat = (stamp_to_s(msg.header.stamp), complex(p.x, p.y),
                      body * complex(math.cos(psi), math.sin(psi)))

    def _waypoints(self, msg: Path) -> list[complex]:
        """The mission's waypoints in the world frame [m], or ConfigError naming why not."""
        frame = msg.header.frame_id
        if len(msg.poses) > MAX_MISSION_WAYPOINTS:
            raise ConfigError(f"{len(msg.poses)} waypoints (more than {MAX_MISSION_WAYPOINTS})")
        pts = [(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses]
        if not all(math.isfinite(a) and math.isfinite(b) for a, b in pts):
            raise ConfigError("a waypoint is not finite")
        if frame == self.values["frame_id"]:
            out = [complex(x, y) for x, y in pts]
        elif frame == WGS84:
            datum = self._datum()
            if datum is None:
                raise ConfigError(f"waypoints in {WGS84} but no datum yet (none declared, "
                                  f"nothing on {topics.DATUM.name})")
            mismatch = self._datum_mismatch()
            if mismatch:
                raise ConfigError(mismatch)
            out = []
            for lon, lat in pts:
                bad = fix_out_of_range(lat, lon)
                if bad:
                    raise ConfigError(f"waypoint {bad}")
                e, n, _ = enu_of_fix(lat, lon, datum[2], datum)
                out.append(complex(e, n))
        else:
            raise ConfigError(f"frame_id {frame!r} is neither {self.values['frame_id']!r} "
                              f"nor {WGS84!r}")
        limit = parameters.MAX_MISSION_DISTANCE_M
        far = [w for w in out if abs(w) > limit]
        if far:
            raise ConfigError(f"a waypoint is {abs(far[0]):.0f} m from the origin of the frame "
                              f"(more than {limit:g} m)")
        return out

    def _on_mission(self, msg: Path) -> None:
        if self._odom_sub is None:
            self._subscribe_odom()
            self._pending = (msg, time.monotonic() + PENDING_S)
            return
        self._take_mission(msg)

    def _take_mission(self, msg: Path) -> None:
        log = self.get_logger()
        try:
            waypoints = self._waypoints(msg)
            if self._boat_state() is None:
                raise ConfigError(f"no odometry yet on {topics.ODOM.name}: a mission starts "
                                  "where the boat is")
            now = self.get_clock().now().nanoseconds * 1e-9
            age = now - self._boat[0]
            if now > 0.0 and age > MAX_ODOM_AGE_S:
                raise ConfigError(f"the last odometry is {age:.1f} s old (more than "
                                  f"{MAX_ODOM_AGE_S:g} s): a mission starts where the boat is")
            _, position, velocity = self._boat
            v = self.values
            mission = Mission(waypoints, 0.0, position, velocity, v["mission_speed_mps"],
                              v["mission_accel_mps2"], v["mission_corner_m"],
                              v["mission_turn_accel_mps2"])
            sampled = sample_reference(mission, mission.duration_s + v["duration_s"],
                                       v["sample_period_s"], now)
        except (ConfigError, ValueError) as exc:  # a path the spline cannot be built of
            self._mission_problem = str(exc)
            log.error(f"mission refused: {exc}")
            return
        self._mission_problem = None
        self.missions += 1
        self._send(sampled, v["frame_id"])
        log.info(f"mission {self.missions}: {len(waypoints)} waypoint(s) from "
                 f"({position.real:.2f}, {position.imag:.2f}) m, {mission.duration_s:.1f} s "
                 f"at up to {v['mission_speed_mps']:g} m/s, then holding "
                 f"({mission.goal.real:.2f}, {mission.goal.imag:.2f}) m")

    def _build(self, values: dict):
        ref = reference_from_dict(reference_spec(values), prefix="")
        off = _pair(values, "offset")
        if off != [0.0, 0.0]:
            ref = Offset(ref, complex(*off))
        if values["start_now"]:
            t0 = self.get_clock().now().nanoseconds * 1e-9
        else:
            t0 = values["start_time_s"]
        return sample_reference(ref, values["duration_s"], values["sample_period_s"], t0)

    def _send(self, sampled, frame: str) -> None:
        self._sampled = sampled
        self.pub_traj.publish(trajectory_msg(sampled, frame))
        self.pub_path.publish(path_msg(sampled, frame))

    def _publish(self, values: dict) -> None:
        sampled = self._build(values)
        self._send(sampled, values["frame_id"])
        self.get_logger().info(
            f"published {values['type']} reference: {len(sampled.times)} points, "
            f"t = {sampled.times[0]:.3f} .. {sampled.t_end:.3f} s")

    def _on_set_parameters(self, params):
        values = dict(self.values)
        values.update({p.name: p.value for p in params})
        reference_keys = {p.name for p in params} - MISSION_KEYS
        try:
            if reference_keys and values["type"] != "mission":
                self._publish(values)
        except (ConfigError, ValueError, TypeError) as exc:
            return result(False, str(exc))
        self.values = values
        return result(True)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
