"""`trajectory` node: publishes a time-parametrized reference (latched).

`reference/trajectory` (MultiDOFJointTrajectory: header.stamp = start time, points every
`sample_period_s` with position, velocity, acceleration) and `reference/path` (nav_msgs/Path,
for display). The guidance evaluates it at each odometry stamp. Republished when a
parameter changes.

Missions (`mission`, nav_msgs/Path, at any time): waypoints in `frame_id` [m], or in
`wgs84` (position.x = longitude, y = latitude [deg], through the datum gnss/datum carries
or the declared one), read as survey lines, a route or a goal (`mission_shape`) and
planned by the mission layer (`heol_usv_ros/mission/`) from the boat's last odometry and
the declared limits: legs on the lines, turns beyond their ends, a join within the
declared accelerations, the hold at the end. The plan follows the boat: further than
`mission_replan_m` from its reference, the rest is planned again from where the boat is.
`~/pause` brakes and holds the boat where it comes to rest, `~/resume` goes on from
there, `~/cancel` holds and forgets the mission (std_srvs/Trigger). A new mission replaces
the old one from where the boat is; an empty path holds the boat where it comes to rest.
The same missions as the `follow_mission` action (goal, feedback, result, cancel → hold)
and their progress on the latched `mission/status` (nodes/mission_action.py).
A mission that cannot be planned is refused in one line and the one before it goes on.
`type: script` publishes a scripted mission (a scenario's, S5) planned from `script_start`.
"""

from __future__ import annotations

import math
import time

import numpy as np
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import NavSatFix
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.geodesy import Datum, enu_of_fix, fix_out_of_range
from heol_usv_ros.contract.messages import stamp_to_s, yaw_of_quaternion
from heol_usv_ros.control.reference import (
    Offset,
    SampledReference,
    reference_from_dict,
    sample_reference,
)
from heol_usv_ros.mission.inputs import checked_points
from heol_usv_ros.mission.limits import MissionLimits, limits_from
from heol_usv_ros.mission.plan import Boat, Plan
from heol_usv_ros.mission.session import MissionSession, scripted_from_dict, start_boat
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.log import clock_text, throttled
from heol_usv_ros.nodes.mission_action import MissionAction, interfaces
from heol_usv_ros.nodes.reference_msgs import path_msg, trajectory_msg
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_LATCHED,
    QOS_STREAM,
    declare_all,
    result,
    run_node,
)
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.TRAJECTORY
#: A datum on gnss/datum further than this from the declared one [deg] is a mismatch.
DATUM_TOLERANCE_DEG = 1e-7
WGS84 = "wgs84"
#: A mission is refused when the boat's last odometry is older than this on the node's
#: clock [s] (its position would be where the boat was).
MAX_ODOM_AGE_S = 1.0
PENDING_S = 1.0  # [s] wall: a first mission waits this long for an odometry sample
#: [s] wall: how often the mission is checked against the boat
FOLLOW_PERIOD_S = 1.0
#: Parameters that shape missions only: changing them does not republish the reference.
MISSION_KEYS = frozenset({*MissionLimits.__dataclass_fields__, "mission_shape",
                          "mission_max_waypoints", "mission_replan_m", "geofence",
                          "datum_from_adapter", "datum_latitude_deg", "datum_longitude_deg",
                          "datum_altitude_m"})


def geofence_of(flat: list[float]) -> list[complex]:
    """The geofence polygon from its flat parameter (none under 3 vertices)."""
    if len(flat) < 6:
        return []
    if len(flat) % 2:
        raise ConfigError(f"geofence: expected x0, y0, x1, y1, ..., got {len(flat)} values")
    pts = [complex(flat[i], flat[i + 1]) for i in range(0, len(flat), 2)]
    if not all(map(math.isfinite, flat)):
        raise ConfigError("geofence: a vertex is not finite")
    return pts if len(pts) >= 3 else []


def read_script(text: str) -> dict:
    """The `script` parameter's mapping; ConfigError (one line) for bad YAML."""
    import yaml

    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"script: not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise ConfigError("script: expected a mapping {type: mission, points, events}")
    return data


def session_of(values: dict) -> MissionSession:
    return MissionSession(limits_from(values), values["mission_shape"],
                          values["mission_replan_m"], geofence_of(list(values["geofence"])))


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
        #: t [s], position [m], world velocity [m/s], heading [rad] of the last odometry
        self._boat: tuple[float, complex, complex, float] | None = None
        self._adapter_datum: Datum | None = None
        self._mission_problem: str | None = None
        self._fence_error: str | None = None
        try:
            self.session = session_of(self.values)
            if self.values["type"] != "mission":
                self._publish(self.values)
        except (ConfigError, ValueError) as exc:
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
        for name, action in (("pause", "pause"), ("resume", "resume"), ("cancel", "cancel")):
            self.create_service(Trigger, f"~/{name}",
                                lambda req, resp, a=action: self._on_trigger(a, resp))
        self.create_timer(FOLLOW_PERIOD_S, self._follow,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        types = interfaces()
        self.action = None
        if types is None:
            self.get_logger().warn(
                "heol_usv_interfaces is not installed: no follow_mission action, no "
                f"{topics.MISSION_STATUS.name} (interfaces/build-into-venv builds it); "
                f"missions on {topics.MISSION.name} and ~/pause ~/resume ~/cancel")
        else:
            self.action = MissionAction(self, types, self._action_take, self._boat_position,
                                        self._action_cancel, lambda: self._mission_problem
                                        or self._fence_error)

    @property
    def missions(self) -> int:
        return self.session.count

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
        values.update(self.session.progress(self.get_clock().now().nanoseconds * 1e-9))
        if mismatch:
            return ERROR, mismatch, values
        if self._fence_error:
            return ERROR, self._fence_error, values
        if self._mission_problem:
            return WARN, f"last mission refused: {self._mission_problem}", values
        now = self.get_clock().now().nanoseconds * 1e-9
        if now > s.t_end and not self.missions:
            return WARN, (f"reference ended at {clock_text(s.t_end)} ({now - s.t_end:.0f} s "
                          "ago)"), values
        if self.missions:
            return OK, f"mission {self.missions} ({values.get('kind', '')}): " \
                       f"{values.get('state', '')}", values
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
        # Best effort: takes a sensor-data (best-effort) driver and a reliable one alike.
        self._odom_sub = self.create_subscription(Odometry, topics.ODOM.name,
                                                  self._on_odom_raw, QOS_STREAM, raw=True)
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
                      body * complex(math.cos(psi), math.sin(psi)), psi)

    def _waypoints(self, msg: Path) -> list[complex]:
        """The mission's waypoints in the world frame [m], or ConfigError naming why not."""
        frame = msg.header.frame_id
        limit = self.values["mission_max_waypoints"]
        if len(msg.poses) > limit:
            raise ConfigError(f"{len(msg.poses)} waypoints (more than mission_max_waypoints "
                              f"{limit})")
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
        return checked_points(out, self.values["mission_max_waypoints"],
                              parameters.MAX_MISSION_DISTANCE_M)

    def _on_mission(self, msg: Path) -> None:
        if self._odom_sub is None:
            self._subscribe_odom()
            self._pending = (msg, time.monotonic() + PENDING_S)
            return
        self._take_mission(msg)

    def _boat_now(self) -> tuple[Boat, float]:
        """The boat from its last odometry, and the clock now [s]; ConfigError when there
        is none, or it is too old to start from."""
        if self._boat_state() is None:
            raise ConfigError(f"no odometry yet on {topics.ODOM.name}: a mission starts "
                              "where the boat is")
        now = self.get_clock().now().nanoseconds * 1e-9
        t, position, velocity, psi = self._boat
        age = now - t
        if now > 0.0 and age > MAX_ODOM_AGE_S:
            raise ConfigError(f"the last odometry is {age:.1f} s old (more than "
                              f"{MAX_ODOM_AGE_S:g} s): a mission starts where the boat is")
        return Boat(position, velocity, psi), now

    def _take_mission(self, msg: Path, shape: str | None = None) -> str | None:
        """Plan the mission `msg` carries (read as `shape`, None: mission_shape) and send
        its reference; the refusal in one line (the mission before it goes on), or None."""
        log = self.get_logger()
        try:
            waypoints = self._waypoints(msg) if msg.poses else []
            boat, now = self._boat_now()
            plan = (self.session.start(waypoints, boat, now, shape) if waypoints
                    else self.session.cancel(boat, now))
            sampled = self._sampled_plan(plan, now)
        except Exception as exc:  # noqa: BLE001 - any bad mission: refused, the node lives
            self._mission_problem = str(exc).splitlines()[0] if str(exc) else repr(exc)
            log.error(f"mission refused: {self._mission_problem}")
            self._status_changed()
            return self._mission_problem
        self._mission_problem = None
        self._send(sampled, self.values["frame_id"])
        what = (f"{len(plan.spans)} survey line(s)" if plan.kind == "survey" else
                f"{len(waypoints)} waypoint(s) ({plan.kind})" if waypoints else "hold")
        log.info(f"mission {self.missions}: {what} from ({boat.position.real:.2f}, "
                 f"{boat.position.imag:.2f}) m, {plan.duration_s:.1f} s at up to "
                 f"{self.values['mission_speed_mps']:g} m/s, then holding "
                 f"({plan.goal.real:.2f}, {plan.goal.imag:.2f}) m")
        self._status_changed()
        return None

    def _action_take(self, msg: Path, shape: str) -> str | None:
        """A follow_mission goal: planned now when there is odometry (a goal is answered
        at once: no waiting for a first sample as the topic does)."""
        if self._odom_sub is None:
            self._subscribe_odom()
        if not msg.poses:
            return "a follow_mission goal needs waypoints (cancel the goal to hold)"
        return self._take_mission(msg, shape or None)

    def _action_cancel(self) -> None:
        try:
            boat, now = self._boat_now()
            self._send(self._sampled_plan(self.session.cancel(boat, now), now),
                       self.values["frame_id"])
        except Exception as exc:  # noqa: BLE001 - no odometry: the reference runs on
            self.get_logger().error(f"cancel: could not hold: {exc}")

    def _boat_position(self) -> complex | None:
        state = self._boat_state()
        return None if state is None else state[1]

    def _status_changed(self) -> None:
        if self.action is not None:
            self.action.publish_status()

    def _sampled_plan(self, plan: Plan, now: float) -> SampledReference:
        """The plan sampled every sample_period_s to its end and one more sample (the
        guidance holds a reference's last point after it: the hold costs no samples, and a
        re-plan's message stays small); ValueError when that is more than
        max_reference_points."""
        v = self.values
        period = v["sample_period_s"]
        total = plan.duration_s + period
        n = int(math.floor(total / period + 1e-9)) + 1
        if n > v["max_reference_points"]:
            raise ValueError(f"the mission's reference would have {n} points (more than "
                             f"max_reference_points {v['max_reference_points']}): raise "
                             "sample_period_s or shorten the mission")
        offsets = np.arange(n) * period
        p, vel, acc = plan.samples(now + offsets)
        return SampledReference(now, offsets.tolist(), p.tolist(), vel.tolist(), acc.tolist())

    def _follow(self) -> None:
        """The mission against the boat: re-planned when the boat is far from its
        reference; held where it is when outside the geofence."""
        if self.session.plan is None:
            return
        try:
            boat, now = self._boat_now()
        except ConfigError:
            return
        try:
            if self.session.outside_fence(boat.position):
                if self.session.plan.kind != "hold":
                    self._fence_error = (f"boat at ({boat.position.real:.1f}, "
                                         f"{boat.position.imag:.1f}) m is outside the "
                                         "geofence: holding where it is")
                    self.get_logger().error(self._fence_error)
                    self._send(self._sampled_plan(self.session.hold(boat, now), now),
                               self.values["frame_id"])
                return
            self._fence_error = None
            why = self.session.follow(boat, now)
            if why is not None:
                self._send(self._sampled_plan(self.session.plan, now),
                           self.values["frame_id"])
                throttled(self.get_logger(), "warn", why, 5.0)
        except Exception as exc:  # noqa: BLE001 - a re-plan that fails: keep the plan
            throttled(self.get_logger(), "error", f"re-plan failed: {exc}", 5.0)

    def _on_trigger(self, action: str, response: Trigger.Response) -> Trigger.Response:
        try:
            boat, now = self._boat_now()
            plan = {"pause": self.session.pause, "resume": self.session.resume,
                    "cancel": self.session.cancel}[action](boat, now)
            self._send(self._sampled_plan(plan, now), self.values["frame_id"])
        except Exception as exc:  # noqa: BLE001 - refused in one line
            response.success, response.message = False, f"{action} refused: {exc}"
            self.get_logger().error(response.message)
            return response
        response.success, response.message = True, f"{action}: {plan.kind}"
        self._status_changed()
        self.get_logger().info(f"mission {action}d: {plan.kind} from "
                               f"({boat.position.real:.2f}, {boat.position.imag:.2f}) m")
        return response

    def destroy_node(self) -> None:
        if self.action is not None:
            self.action.destroy()
        super().destroy_node()

    def _build(self, values: dict):
        if values["type"] == "script":
            if len(values["script_start"]) != 5:
                raise ConfigError("script_start: expected [x, y, psi, u, v]")
            ref = scripted_from_dict(read_script(values["script"]),
                                     start_boat(values["script_start"]), prefix="script.")
        else:
            ref = reference_from_dict(reference_spec(values), prefix="")
        off = _pair(values, "offset")
        if off != [0.0, 0.0]:
            ref = Offset(ref, complex(*off))
        if values["start_now"]:
            t0 = self.get_clock().now().nanoseconds * 1e-9
        else:
            t0 = values["start_time_s"]
        n = int(math.floor(values["duration_s"] / values["sample_period_s"] + 1e-9)) + 1
        if n > values["max_reference_points"]:
            raise ConfigError(f"duration_s / sample_period_s gives {n} points (more than "
                              f"max_reference_points {values['max_reference_points']})")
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
            session = session_of(values)
            if reference_keys and values["type"] != "mission":
                self._publish(values)
        except (ConfigError, ValueError, TypeError) as exc:
            return result(False, str(exc))
        # The running mission keeps its plan; later plans use the new limits.
        session.task, session.plan, session.paused = (self.session.task, self.session.plan,
                                                      self.session.paused)
        session.count, session.replans = self.session.count, self.session.replans
        self.session = session
        self.values = values
        return result(True)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
