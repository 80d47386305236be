"""References to MultiDOFJointTrajectory and nav_msgs/Path (back: SampledReference.from_msg)."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PoseStamped, Transform, Twist
from nav_msgs.msg import Path
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

from heol_usv_ros.contract.messages import s_to_ns, set_yaw_quaternion
from heol_usv_ros.control.reference import SampledReference
from heol_usv_ros.nodes.runtime import ns_to_stamp


def trajectory_msg(ref: SampledReference, frame_id: str = "odom") -> MultiDOFJointTrajectory:
    """The reference as one MultiDOFJointTrajectory: header.stamp = t0, one joint
    `base_link`, each point with translation, linear velocity and acceleration, and the
    heading of the velocity as rotation (for display)."""
    msg = MultiDOFJointTrajectory()
    msg.header.stamp = ns_to_stamp(s_to_ns(ref.t0))
    msg.header.frame_id = frame_id
    msg.joint_names = ["base_link"]
    points = []
    for t, p, v, a in zip(ref.times, ref.p, ref.v, ref.a):
        tf = Transform()
        tf.translation.x, tf.translation.y = p.real, p.imag
        set_yaw_quaternion(tf.rotation, math.atan2(v.imag, v.real) if v else 0.0)
        vel, acc = Twist(), Twist()
        vel.linear.x, vel.linear.y = v.real, v.imag
        acc.linear.x, acc.linear.y = a.real, a.imag
        off = round((t - ref.t0) * 1e9)
        points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tf], velocities=[vel], accelerations=[acc],
            time_from_start=Duration(sec=off // 1_000_000_000, nanosec=off % 1_000_000_000)))
    msg.points = points
    return msg


def path_msg(ref: SampledReference, frame_id: str = "odom", every_s: float = 1.0) -> Path:
    """nav_msgs/Path of the reference, one pose every `every_s` seconds, for viewers."""
    msg = Path()
    t0_ns = s_to_ns(ref.t0)
    msg.header.stamp = ns_to_stamp(t0_ns)
    msg.header.frame_id = frame_id
    last = -math.inf
    for k, (t, p, v) in enumerate(zip(ref.times, ref.p, ref.v)):
        if t - last < every_s - 1e-9 and k != len(ref.times) - 1:
            continue
        last = t
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        ps.header.stamp = ns_to_stamp(t0_ns + round((t - ref.t0) * 1e9))
        ps.pose.position.x, ps.pose.position.y = p.real, p.imag
        set_yaw_quaternion(ps.pose.orientation, math.atan2(v.imag, v.real) if v else 0.0)
        msg.poses.append(ps)
    return msg
