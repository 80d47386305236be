"""The topic table: every topic the nodes use, with its type and QoS (SPEC §7 and extras).

Names are relative: each node runs in its vessel's namespace (`-r __ns:=/usv1`).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    name: str
    type: str  # ROS 2 type name, e.g. "nav_msgs/msg/Odometry"
    latched: bool  # transient local (late joiners get the last message)
    doc: str


# The contract between a vessel (simulator or driver) and the guidance stack.
ODOM = Topic("odom", "nav_msgs/msg/Odometry", False,
             "vessel -> guidance, autopilot: pose in odom (ENU), twist in base_link (u, v, r)")
SURGE_FORCE = Topic("cmd/surge_force", "geometry_msgs/msg/WrenchStamped", False,
                    "guidance -> vessel: force.x = tau_u* [N], frame base_link")
HEADING = Topic("cmd/heading", "geometry_msgs/msg/QuaternionStamped", False,
                "guidance -> autopilot: psi* as a yaw quaternion in odom")
YAW_MOMENT = Topic("cmd/yaw_moment", "geometry_msgs/msg/WrenchStamped", False,
                   "autopilot -> vessel: torque.z = tau_r [N.m], frame base_link (guidance "
                   "listens, to report a silent autopilot)")
TRAJECTORY = Topic("reference/trajectory", "trajectory_msgs/msg/MultiDOFJointTrajectory", True,
                   "trajectory -> guidance: time-stamped position, velocity, acceleration")
PATH = Topic("reference/path", "nav_msgs/msg/Path", True,
             "trajectory -> viewers: the same reference, for display")
MISSION = Topic("mission", "nav_msgs/msg/Path", False,
                "operator -> trajectory: waypoints in odom [m], or in wgs84 (position.x = "
                "longitude, y = latitude [deg]); the reference starts where the boat is when "
                "it arrives and ends holding the last waypoint; an empty path holds the boat "
                "where it comes to rest")
DATUM = Topic("gnss/datum", "sensor_msgs/msg/NavSatFix", True,
              "gnss_odometry -> trajectory, viewers: the WGS-84 origin of odom (ENU), once "
              "known")
# Twin-thruster vessels (issue 6): the allocator between the controllers and the vessel.
THRUST_LEFT = Topic("thrusters/left/thrust", "std_msgs/msg/Float64", False,
                    "allocator -> vessel: left propeller thrust [N] (+ ahead)")
THRUST_RIGHT = Topic("thrusters/right/thrust", "std_msgs/msg/Float64", False,
                     "allocator -> vessel: right propeller thrust [N] (+ ahead)")
THRUST_COMMAND = Topic("thrusters/command", "sensor_msgs/msg/JointState", False,
                       "allocator -> vessel: both thrusts of one step, stamped with the "
                       "odometry they answer: name [left, right], effort [N] (+ ahead); the "
                       "bundled simulator reads this one (a reply is matched by its stamp), "
                       "a driver that takes one Float64 per propeller (VRX) the two above")
# Estimates and diagnostics (this project's).
F_HAT = Topic("heol/disturbance_estimate", "geometry_msgs/msg/Vector3Stamped", False,
              "guidance: F_hat (x, y) [m/s^2], world frame odom; z = 1 while it is an estimate "
              "(window full, or held across a short gap)")
TRACKING_ERROR = Topic("heol/tracking_error", "geometry_msgs/msg/Vector3Stamped", False,
                       "guidance: e = zeta* - zeta (x, y) [m], odom; z = norm of e")
GROUND_TRUTH = Topic("sim/ground_truth", "nav_msgs/msg/Odometry", False,
                     "simulator: the noise-free state, same layout as odom")
TRUE_DISTURBANCE = Topic("sim/disturbance", "geometry_msgs/msg/Vector3Stamped", False,
                         "simulator: true disturbance acceleration (x, y) [m/s^2], odom")
APPLIED_WRENCH = Topic("sim/applied_wrench", "geometry_msgs/msg/WrenchStamped", False,
                       "simulator: force.x = tau_u [N], torque.z = tau_r [N.m] applied from "
                       "the stamp on (after cmd_timeout_s and the actuator limits)")
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", False,
              "simulator: simulated time (best effort for subscribers, as rclpy does)")

RECORDED = Topic("/recorder/recorded_until", "builtin_interfaces/msg/Time", False,
                 "recorder (20 Hz): the oldest, over odometry and command topics, of the "
                 "newest stamp written to the bag; a lockstep simulator that waits for the "
                 "recorder holds simulated time on it (the recorder's queues are finite)")
DIAGNOSTICS = Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", False,
                    "every node (1 Hz): OK / WARN / ERROR, rate, latency, counters")

ESTOP = Topic("estop", "std_msgs/msg/Bool", False,
              "operator -> guidance, autopilot, allocator: true stops (zero commands, "
              "latched, activation refused), false clears (then arm again); heard from "
              "reliable and best-effort publishers")
MANUAL_WRENCH = Topic("manual/wrench", "geometry_msgs/msg/WrenchStamped", False,
                      "operator -> allocator: manual override, force.x [N] and torque.z "
                      "[N m]; takes the propellers over the guidance until ~/manual false")
JOY = Topic("joy", "sensor_msgs/msg/Joy", False,
            "joystick -> allocator: manual override while the dead-man button is held "
            "(joy_* parameters)")
#: The mission interface (heol_usv_interfaces, built by interfaces/build-into-venv): not in
#: ALL, since a bag's reader would need the package's definitions.
MISSION_STATUS = Topic("mission/status", "heol_usv_interfaces/msg/MissionStatus", True,
                       "trajectory (at every change and 1 Hz): mission, kind, state, line, "
                       "distance along it, cross-track, time to go, last refusal")
#: The action (heol_usv_interfaces/action/FollowMission) the trajectory node serves.
MISSION_ACTION = "follow_mission"

CONTRACT = (ODOM, SURGE_FORCE, HEADING, YAW_MOMENT, TRAJECTORY, PATH, THRUST_LEFT,
            THRUST_RIGHT, THRUST_COMMAND)
EXTRAS = (MISSION, ESTOP, MANUAL_WRENCH, JOY, DATUM, F_HAT, TRACKING_ERROR, GROUND_TRUTH,
          TRUE_DISTURBANCE, APPLIED_WRENCH, CLOCK, RECORDED, DIAGNOSTICS)
ALL = CONTRACT + EXTRAS
BY_NAME = {t.name: t for t in ALL}


#: What the recorder's progress (RECORDED) is taken over: a step is in the bag once its
#: odometry and the commands answering it are.
PACED = (ODOM, SURGE_FORCE, HEADING, YAW_MOMENT, THRUST_COMMAND)

#: Per vessel, what the offline tools read back from a bag (`tools/bags.py`).
ANALYSED = (ODOM, GROUND_TRUTH, TRAJECTORY, F_HAT, TRUE_DISTURBANCE, HEADING, SURGE_FORCE,
            YAW_MOMENT, APPLIED_WRENCH)


def recorded(namespaces: list[str], thrusters: bool = False) -> list[str]:
    """Every topic of the table, fully qualified, for each vessel namespace ('' = root),
    then the global ones; the thrust topics only for a vessel that has thrusters (nothing
    else publishes them). What `heol-usv run` and the launch file record."""
    table = [t for t in ALL if t is not RECORDED
             and (thrusters or t not in (THRUST_LEFT, THRUST_RIGHT, THRUST_COMMAND))]
    names = []
    for ns in namespaces:
        prefix = f"/{ns.strip('/')}/" if ns.strip("/") else "/"
        names += [prefix + t.name for t in table if not t.name.startswith("/")]
    return names + [t.name for t in table if t.name.startswith("/")]


def markdown_table() -> str:
    """The topic table of doc/parameters.md, generated from this module."""
    lines = ["| topic | type | latched | content |", "|---|---|---|---|"]
    for t in ALL:
        lines.append(f"| `{t.name}` | {t.type.replace('/msg/', '/')} | "
                     f"{'yes' if t.latched else 'no'} | {t.doc} |")
    return "\n".join(lines)
