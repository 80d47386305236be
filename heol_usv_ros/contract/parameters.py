"""Every node's parameter declarations (name, default, unit, range, description), ROS-free.

The core's tunables come from its parameter dataclasses (`declare.params_of`); what only a
node has (arming, watchdog, frames, the recorder's topics) is declared here. The nodes hand
these to rclpy; `tools/docs.py` generates the tables of doc/parameters.md from them.
"""

from __future__ import annotations

from heol_usv_ros.contract import topics
from heol_usv_ros.contract.messages import CMD_LEAD
from heol_usv_ros.contract.position_gate import GateParams
from heol_usv_ros.control.autopilot import AutopilotParams
from heol_usv_ros.control.guidance import GuidanceParams
from heol_usv_ros.control.laws import LAW_NAMES, LAWS
from heol_usv_ros.control.los import LosParams
from heol_usv_ros.control.reference import SAMPLE_PERIOD_S
from heol_usv_ros.declare import Param, params_of
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.model.thrusters import TwinThrusters

AUTOSTART = Param("autostart", True, "configure at start, and activate when armed (false: "
                  "stay unconfigured, zero commands, until a lifecycle manager configures "
                  "and activates the node, as Nav2's bringup with autostart false)",
                  read_only=True)
HEALTH = (
    Param("armed", False, "command the vessel (false: publish zero commands); also the "
          "~/arm service"),
    AUTOSTART,
    Param("max_odom_age_s", 1.0, "odometry stamped longer ago than this on the node's "
          "clock is refused [s] (a driver without time sync, a replay on the wall clock)",
          0.01, 3600.0),
    Param("max_odom_lead_s", 0.5, "odometry stamped further ahead of the node's clock than "
          "this is refused [s]", 0.0, 3600.0),
    Param("odom_timeout_s", 0.5, "no odometry for this long [s; wall clock, simulated time "
          "under use_sim_time]: zero commands once, stop commanding, diagnostics ERROR",
          0.01, 60.0),
)
FRAME = Param("frame_id", "odom", "world frame of odometry, reference and estimates",
              read_only=True)
REFERENCE = (
    Param("max_reference_distance_m", 5e4, "a reference with a point further than this "
          "from the origin of frame_id is refused [m]", 1.0, 1e7),
    Param("max_reference_lead_s", 600.0, "a reference starting further ahead of the node's "
          "clock than this is refused [s]", 0.0, 1e7),
)
LAW = Param("law", "heol", f"guidance law: {', '.join(LAW_NAMES)} (pd, pid: baselines "
            "without F_hat); only its own gains are parameters", read_only=True)


def guidance(law: str | None = None) -> tuple[Param, ...]:
    """The `guidance` node's parameters running `law` (None: the node picks it with `law`)."""
    law_params = params_of(LAWS[law or "heol"][1])
    head = (LAW,) if law is None else ()
    return (*head, *params_of(GuidanceParams), *law_params, FRAME, *REFERENCE, *HEALTH)


GUIDANCE = guidance()
FLATNESS_PID_GUIDANCE = guidance("pid")
LOS_GUIDANCE = (*params_of(LosParams), FRAME, *REFERENCE, *HEALTH)
AUTOPILOT = (
    *params_of(AutopilotParams),
    Param("sync_heading", True, "compute when the heading of the same odometry stamp arrives "
          "(true) or on every odometry message with the last heading (false)"),
    CMD_LEAD,
    FRAME,
    *HEALTH,
)
#: A mission waypoint further than this from the origin of its frame is refused [m] (the
#: guidance's default max_reference_distance_m: it would refuse the reference anyway).
MAX_MISSION_DISTANCE_M = 5e4
TRAJECTORY = (
    Param("type", "circle", "reference: line, circle, figure8, waypoints, mission (nothing "
          "until a mission arrives on the mission topic), or script (a scripted mission: "
          "script, planned from script_start)"),
    Param("script", "", "type script: the mission and its events, as a scenario's "
          "reference: {type: mission, points, events} mapping, in YAML"),
    Param("script_start", [0.0, 0.0, 0.0, 0.0, 0.0], "type script: the boat it is planned "
          "from [x, y, psi, u, v] [m, rad, m/s in base_link]"),
    Param("start", [0.0, 0.0], "line: position at the start time [x, y] [m]"),
    Param("velocity", [1.0, 0.0], "line: velocity [vx, vy] [m/s]"),
    Param("centre", [0.0, 0.0], "circle, figure8: centre [x, y] [m]"),
    Param("radius", 20.0, "circle: radius [m]", 0.0, 1e6),
    Param("omega", 0.1, "circle: angular rate [rad/s] (> 0 counter-clockwise)", -10.0, 10.0),
    Param("phase", 0.0, "circle: angle at the start time [rad]", -100.0, 100.0),
    Param("length", 60.0, "figure8: extent along x [m]", 0.0, 1e6),
    Param("width", 30.0, "figure8: extent along y [m]", 0.0, 1e6),
    Param("speed", 1.5, "figure8: top speed; waypoints: speed [m/s]", 0.0, 100.0),
    Param("points", [0.0, 0.0, 10.0, 0.0], "waypoints: flat list x0, y0, x1, y1, ... [m]"),
    Param("offset", [0.0, 0.0], "translation added to the whole reference [dx, dy] [m]"),
    Param("duration_s", 600.0, "length of reference published [s]", 0.0, 1e6),
    Param("sample_period_s", SAMPLE_PERIOD_S, "spacing of the published points [s]",
          1e-3, 100.0),
    Param("start_now", True, "start the reference at the node's current time (else at "
          "start_time_s)"),
    Param("start_time_s", 0.0, "start time [s] on the node's clock when start_now is false",
          0.0, 1e10),
    Param("frame_id", "odom", "world frame of the reference"),
    *params_of(MissionLimits),
    Param("mission_shape", "auto", "missions: how the waypoints are read: survey (in pairs, "
          "each pair a line: a lawnmower's corners in order), route (through them, corners "
          "turned at mission_turn_radius_m), goto (the last one, held), line (the first two "
          "as one survey line), auto (survey for a lawnmower's corners, goto for one "
          "waypoint, else route)"),
    Param("mission_max_waypoints", 1000, "missions: more waypoints than this are refused",
          1, 100000),
    Param("mission_replan_m", 3.0, "missions: the boat further than this from its reference "
          "(paused, disarmed, inactive, held back by the weather) re-plans the rest of the "
          "mission from where it is, the unfinished line from its lead-in [m]", 0.1, 1e4),
    Param("geofence", [0.0], "polygon the missions and the boat must stay in, flat x0, y0, "
          "x1, y1, ... in frame_id [m] (fewer than 3 vertices: none); a mission leaving it "
          "is refused, a boat outside it holds where it is (ERROR)"),
    Param("max_reference_points", 200000, "a reference of more points than this "
          "(duration_s / sample_period_s, or a mission's) is refused, not built", 10,
          10_000_000),
    Param("datum_from_adapter", True, "missions in wgs84: take the datum gnss/datum carries "
          "(false: datum_latitude_deg, datum_longitude_deg, datum_altitude_m; a different "
          "one on gnss/datum is an ERROR naming both)"),
    Param("datum_latitude_deg", 0.0, "declared datum latitude [deg], WGS-84", -90.0, 90.0),
    Param("datum_longitude_deg", 0.0, "declared datum longitude [deg], WGS-84", -180.0, 180.0),
    Param("datum_altitude_m", 0.0, "declared datum ellipsoidal altitude [m]", -1e4, 1e5),
)
RECORDER = (
    Param("topics", [t.name for t in topics.ALL if t is not topics.RECORDED],
          "topics to record (relative names resolve in the node's namespace); types are "
          "discovered for topics outside the project's table", read_only=True),
    Param("output", "", "bag directory to create (must not exist; '' = heol_<date>_<time>)",
          read_only=True),
    Param("ready_topics", [""], "topics whose publishers must be discovered before the "
          "recorder logs 'publishers of N topic(s) discovered' and writes ready_file (for "
          "launchers that start the simulator once the recorder sees every publisher)",
          read_only=True),
    Param("ready_file", "", "file created once every ready_topics has a publisher ('' = none)",
          read_only=True),
    Param("split_duration_s", 0.0, "start a new complete bag every this many seconds of log "
          "time (0: one bag)", 0.0, 1e9, read_only=True),
)
_TH = TwinThrusters()
ALLOCATOR = (
    AUTOSTART,
    Param("arm_m", _TH.arm_m, "lateral distance of each propeller from the centreline [m]",
          1e-3, 100.0),
    Param("thrust_max_n", _TH.thrust_max_n, "largest thrust ahead per propeller [N], > 0",
          1e-3, 1e6),
    Param("thrust_min_n", _TH.thrust_min_n, "largest thrust astern per propeller [N], "
          "negative", -1e6, 0.0),
    Param("cmd_timeout_s", 0.5, "a command this much older than the other, or no command for "
          "this long [s; wall clock, simulated time under use_sim_time], counts as zero; a "
          "command stamped longer ago than this on the node's clock is refused",
          0.01, 60.0),
    CMD_LEAD,
    Param("manual_timeout_s", 0.5, "manual override's dead-man: no operator command "
          "(manual/wrench, joy with its dead-man button held) for this long [s, wall clock] "
          "gives zero thrust, never the guidance back", 0.05, 10.0),
    Param("joy_surge_axis", 1, "joy axis for the surge force (1: full ahead, -1: full "
          "astern)", 0, 63),
    Param("joy_yaw_axis", 3, "joy axis for the yaw moment (1: full to port)", 0, 63),
    Param("joy_deadman_button", 4, "joy button to hold for the joystick to drive", 0, 63),
)
GNSS_ODOMETRY = (
    Param("fix_topic", "gps/fix", "sensor_msgs/NavSatFix input (WGS-84)", read_only=True),
    Param("imu_topic", "imu/data", "sensor_msgs/Imu input: orientation in ENU (REP-103), "
          "angular velocity in the body frame", read_only=True),
    Param("velocity_topic", "", "optional world (ENU) velocity input, of velocity_type "
          "('' = none: the velocity is the least-squares slope of the last fixes)",
          read_only=True),
    Param("velocity_type", "twist_with_covariance", "message type of velocity_topic: "
          "twist_with_covariance (geometry_msgs/TwistWithCovarianceStamped, u-blox "
          "fix_velocity), twist (TwistStamped) or vector3 (Vector3Stamped, VRX / Gazebo "
          "gps fix_velocity)", read_only=True),
    Param("datum_from_first_fix", True, "anchor the local ENU frame at the first fix "
          "(false: at datum_latitude_deg, datum_longitude_deg, datum_altitude_m)",
          read_only=True),
    Param("datum_latitude_deg", 0.0, "datum latitude [deg], WGS-84", -90.0, 90.0,
          read_only=True),
    Param("datum_longitude_deg", 0.0, "datum longitude [deg], WGS-84", -180.0, 180.0,
          read_only=True),
    Param("datum_altitude_m", 0.0, "datum ellipsoidal altitude [m]", -1e4, 1e5,
          read_only=True),
    Param("imu_timeout_s", 0.2, "an IMU sample further than this from a fix's stamp [s]: "
          "no odometry for that fix (ERROR)", 1e-3, 10.0),
    Param("velocity_window_s", 0.5, "without velocity_topic: fixes of the last this many "
          "seconds give the velocity [s] (lags about half of it)", 0.05, 10.0),
    Param("publish_on", "fix", "fix: one odometry per fix; imu: one per IMU sample (the "
          "heading loop at the IMU's rate), the last fix's position carried by the velocity "
          "to its stamp", read_only=True),
    Param("fix_timeout_s", 1.0, "publish_on imu: no fix for this long [s] around an IMU "
          "sample: no odometry (ERROR)", 0.01, 60.0),
    Param("antenna_offset_m", [0.0, 0.0], "GNSS antenna position in base_link [x forward, y "
          "left] [m]: the odometry is base_link's (a WAM-V's antenna sits 0.3 m ahead)",
          read_only=True),
    Param("velocity_std_mps", 0.0, "declared velocity noise [m/s], per axis: the twist's "
          "covariance where the velocity source gives none (Vector3Stamped, TwistStamped, "
          "a zero covariance); 0 = undeclared (left 0, unknown, as REP-145 has it)",
          0.0, 100.0),
    Param("heading_std_rad", 0.0, "declared heading noise [rad]: the yaw variance where the "
          "IMU gives none (0 = undeclared)", 0.0, 10.0),
    Param("yaw_rate_std_rps", 0.0, "declared yaw-rate noise [rad/s]: its variance where the "
          "IMU gives none (0 = undeclared)", 0.0, 10.0),
    *params_of(GateParams),
    Param("frame_id", "odom", "world frame of the odometry (ENU at the datum)", read_only=True),
    Param("child_frame_id", "base_link", "body frame of the odometry twist (before the "
          "prefix)", read_only=True),
    Param("frame_prefix", "", "prefix of the body frames, in the odometry and /tf_static "
          "('' = the node's namespace: usv1/base_link in /usv1), as the viewer's",
          read_only=True),
    Param("publish_tf", True, "publish /tf odom -> <prefix>child_frame_id at every odometry "
          "(REP-105: the node that makes the odometry; false where another node owns it: "
          "robot_localization's ekf_node)", read_only=True),
    Param("antenna_frame_id", "gnss", "the antenna's frame (before the prefix): /tf_static "
          "<prefix>child_frame_id -> <prefix>antenna_frame_id at antenna_offset_m "
          "('' = none)", read_only=True),
)
VIEWER = (
    Param("publish_tf", True, "publish /tf odom -> <prefix>base_link from the odometry "
          "(false where another node owns it: gnss_odometry, ned_odometry, "
          "robot_localization's ekf_node, a driver; boat.launch.py sets it so)",
          read_only=True),
    Param("frame_prefix", "", "prefix of the body frame in /tf and the markers ('' = the "
          "node's namespace: usv1/base_link in /usv1)", read_only=True),
    Param("child_frame_id", "base_link", "body frame (before the prefix)", read_only=True),
    Param("track_period_s", 0.2, "one pose of the travelled track per this many seconds of "
          "odometry stamps [s]", 0.0, 60.0),
    Param("track_length", 5000, "poses kept in the travelled track", 1, 1000000,
          read_only=True),
    Param("markers_period_s", 0.1, "markers published every this many seconds of odometry "
          "stamps [s]", 0.0, 60.0),
    Param("fhat_scale", 2.0, "length of the F_hat arrow per m/s^2 of estimate [m]",
          0.0, 1e4),
)
FOXGLOVE_VIEW = (
    Param("host", "127.0.0.1", "address the Foxglove WebSocket server listens on "
          "(0.0.0.0: every interface, for a laptop on the boat's network)", read_only=True),
    Param("port", 8765, "its port (Foxglove's default 8765; 0: any free one, logged)", 0,
          65535, read_only=True),
    Param("frame_prefix", "", "prefix of the body frame ('' = the node's namespace: "
          "usv1/base_link in /usv1), as the viewer's", read_only=True),
    Param("child_frame_id", "base_link", "body frame (before the prefix)", read_only=True),
    Param("reference_points", 2000, "most poses of the reference path sent (evenly "
          "thinned)", 2, 100000, read_only=True),
)
VESSEL_STATUS = (
    Param("stale_s", 3.0, "a node of the vessel with no /diagnostics report for this long "
          "counts as ERROR [s]", 1.5, 60.0),
)
NED_ODOMETRY = (
    Param("input_topic", "ned/odom", "nav_msgs/Odometry in NED (world) / FRD (body)",
          read_only=True),
    Param("frame_id", "odom", "world frame of the ENU odometry", read_only=True),
    Param("child_frame_id", "base_link", "body frame (FLU) of the ENU odometry (before the "
          "prefix)", read_only=True),
    Param("frame_prefix", "", "prefix of the body frame ('' = the node's namespace: "
          "usv1/base_link in /usv1), as the viewer's", read_only=True),
    Param("publish_tf", True, "publish /tf odom -> <prefix>child_frame_id at every "
          "converted odometry (REP-105: the node that makes the odometry; false where the "
          "driver's own TF has it)", read_only=True),
    *params_of(GateParams),
)
NORMALISED_WRENCH = (
    Param("output_topic", "cmd/wrench_normalised", "geometry_msgs/WrenchStamped out, "
          "force.x and torque.z in [-1, 1]", read_only=True),
    Param("surge_force_max", 200.0, "the surge force that maps to 1 [N]", 1e-6, 1e7),
    Param("yaw_moment_max", 50.0, "the yaw moment that maps to 1 [N m]", 1e-6, 1e7),
    Param("frd", False, "the driver's body frame is FRD (z down): the yaw moment's sign "
          "is turned", read_only=True),
    Param("cmd_timeout_s", 0.5, "a command this much older than the other counts as zero; "
          "one stamped longer ago than this on the node's clock is refused [s]", 0.01, 60.0),
    CMD_LEAD,
)

CONTROLLERS = (
    Param("vessels", [""], "namespaces of the vessels whose guidance, autopilot and "
          "allocator run in this process ([''] : one, in the process's namespace)",
          read_only=True),
    Param("allocator", False, "also run each vessel's allocator (twin-thruster vessels)",
          read_only=True),
)
