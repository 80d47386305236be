"""Message fields <-> core quantities, on rclpy and rosbags messages alike (duck-typed).

Stamps [ns, s], yaw ψ [rad] <-> quaternion (ZYX, pure yaw), `nav_msgs/Odometry` -> the
state tuple (x, y, ψ, u, v, r) of SPEC §1: pose in `odom`, twist in `base_link`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from heol_usv_ros.contract import cdr
from heol_usv_ros.declare import Param


def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time (or Duration) as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def stamp_to_s(stamp: Any) -> float:
    """Seconds, correctly rounded from the nanoseconds (110 s stays 110.0)."""
    return (stamp.sec * 1_000_000_000 + stamp.nanosec) / 1e9


def s_to_ns(t: float) -> int:
    return round(t * 1e9)


def yaw_of_quaternion(x, y, z, w):
    """Yaw [rad] of a quaternion (ZYX convention), in (−π, π]; floats or numpy arrays.

    Floats go through math.atan2 (what the nodes always computed: lockstep runs equal
    offline ones to the last bit), arrays through np.arctan2 (bags, a topic at once)."""
    num, den = 2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)
    if isinstance(num, float):
        return math.atan2(num, den)
    return np.arctan2(num, den)


def yaw_quaternion(psi: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the quaternion of a pure yaw ψ [rad]."""
    return 0.0, 0.0, math.sin(0.5 * psi), math.cos(0.5 * psi)


def set_yaw_quaternion(q: Any, psi: float) -> None:
    """Write the quaternion of a pure yaw ψ [rad] into q (geometry_msgs/Quaternion)."""
    q.x, q.y, q.z, q.w = yaw_quaternion(psi)


def odometry_state(msg: Any) -> tuple[float, float, float, float, float, float]:
    """(x, y [m], ψ [rad] in the pose frame; u, v [m/s], r [rad/s] in the child frame)."""
    pose, tw = msg.pose.pose, msg.twist.twist
    q = pose.orientation
    return (pose.position.x, pose.position.y,
            yaw_of_quaternion(q.x, q.y, q.z, q.w),
            tw.linear.x, tw.linear.y, tw.angular.z)


def state_odometry_cdr(ns: int, frame_id: str, child_frame_id: str,
                       state: tuple[float, float, float, float, float, float]) -> bytes:
    """The inverse of `odometry_state`: nav_msgs/Odometry (raw CDR, `contract.cdr`) of the
    state (x, y, ψ, u, v, r) stamped ns [ns], pose in frame_id, twist in child_frame_id."""
    x, y, psi, u, v, r = state
    return cdr.odometry(ns, frame_id, child_frame_id, (x, y, 0.0), yaw_quaternion(psi),
                        (u, v, 0.0), (0.0, 0.0, r))


#: The joint names of `thrusters/command` (sensor_msgs/JointState), in this order.
THRUSTER_NAMES = ("left", "right")


def thrust_command_cdr(ns: int, left: float, right: float) -> bytes:
    """`thrusters/command` (sensor_msgs/JointState, raw CDR) of both thrusts [N] of the step
    stamped ns [ns]."""
    return cdr.joint_state(ns, "", THRUSTER_NAMES, (float(left), float(right)))


def thrust_command(msg: Any) -> tuple[int, float, float] | str:
    """(stamp ns, T_L, T_R [N]) of a `thrusters/command` message, or why it cannot be used
    (one line): other joint names, a missing or non-finite effort."""
    names = tuple(msg.name)
    if names != THRUSTER_NAMES:
        return f"thrust command for joints {list(names)}, not {list(THRUSTER_NAMES)}"
    effort = list(msg.effort)
    if len(effort) != 2 or not all(math.isfinite(e) for e in effort):
        return f"thrust command with effort {effort}: two finite thrusts [N] expected"
    return stamp_to_ns(msg.header.stamp), effort[0], effort[1]


#: A unit quaternion is taken within this of norm 1 (float32 drivers round to 1e-7).
QUATERNION_NORM_TOLERANCE = 0.01


def odometry_problem(msg: Any, frame_id: str) -> str | None:
    """Why an odometry message cannot be used (one line), or None: a frame other than the
    configured world frame, an orientation that is not a unit quaternion (a zero or
    scaled one reads as some heading)."""
    got = msg.header.frame_id
    if got != frame_id:
        return f"odometry in frame '{got}', not the configured '{frame_id}'"
    return quaternion_problem(msg.pose.pose.orientation)


def quaternion_problem(q: Any) -> str | None:
    """Why an orientation quaternion is not a rotation (zero, scaled, non-finite), or None."""
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if not abs(norm - 1.0) <= QUATERNION_NORM_TOLERANCE:
        return f"orientation quaternion of norm {norm:.4g}, not a rotation"
    return None


def stamp_problem(stamp_s: float, now_s: float, max_age_s: float, max_lead_s: float,
                  what: str = "odometry", age_name: str = "max_odom_age_s",
                  lead_name: str = "max_odom_lead_s") -> str | None:
    """Why a stamp [s] is too old or too far ahead of the clock now_s [s] (one line naming
    `what` and the bound's parameter), or None; no check before the clock runs (now_s = 0:
    simulated time before /clock)."""
    if now_s <= 0.0:
        return None
    age = now_s - stamp_s
    if age > max_age_s:
        return f"{what} stamp {age:.3f} s old ({age_name} {max_age_s:g})"
    if -age > max_lead_s:
        return f"{what} stamp {-age:.3f} s ahead of the clock ({lead_name} {max_lead_s:g})"
    return None


#: Commands (and the autopilot's heading setpoints) stamped further ahead of the
#: receiver's clock than this are refused: one would otherwise stand for every later one.
CMD_LEAD = Param("max_cmd_lead_s", 0.5, "a command stamped further ahead of the node's "
                 "clock than this is refused [s] (simulated time under use_sim_time; "
                 "declare the clock offset between the boat's computers if they are not "
                 "synchronised)", 0.0, 3600.0)


def command_stamp_problem(stamp_s: float, now_s: float, timeout_s: float, max_lead_s: float,
                          what: str = "command", timeout_name: str = "cmd_timeout_s"
                          ) -> str | None:
    """Why a command stamped stamp_s [s] is refused on the receiver's clock now_s [s]:
    older than its timeout, or further ahead than max_cmd_lead_s (a command from the
    future would stand for every later one, a stamp never reached); None to take it."""
    return stamp_problem(stamp_s, now_s, timeout_s, max_lead_s, what, timeout_name,
                         "max_cmd_lead_s")


#: More points than this in one reference/trajectory is refused (about 10 000 s at the
#: trajectory node's 0.01 s, before anything is built from it).
MAX_REFERENCE_POINTS = 1_000_000


def reference_problem(frame: str, points: int, start_s: float, max_abs_m: float,
                      now_s: float, frame_id: str, max_distance_m: float,
                      max_lead_s: float) -> str | None:
    """Why a reference/trajectory is refused where it enters (one line), or None: another
    frame than the configured world frame, too many points, a point further than
    `max_distance_m` from the frame's origin, a start more than `max_lead_s` ahead of the
    clock now_s (no check before the clock runs: simulated time before /clock)."""
    if frame != frame_id:
        return f"reference in frame '{frame}', not the configured '{frame_id}'"
    if points > MAX_REFERENCE_POINTS:
        return f"reference of {points} points (more than {MAX_REFERENCE_POINTS})"
    if not max_abs_m <= max_distance_m:
        return (f"reference point {max_abs_m:.4g} m from the origin of '{frame_id}' "
                f"(max_reference_distance_m {max_distance_m:g})")
    if now_s > 0.0 and start_s - now_s > max_lead_s:
        return (f"reference starts {start_s - now_s:.1f} s ahead of the clock "
                f"(max_reference_lead_s {max_lead_s:g})")
    return None
