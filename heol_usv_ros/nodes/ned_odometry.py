"""`ned_odometry` adapter: odometry of a vessel that reports NED / FRD -> `odom` (ENU / FLU).

Subscribes `ned/odom` (nav_msgs/Odometry, pose in a north-east-down world frame, twist in a
forward-right-down body frame, as Fossen's toolbox and OtterROS report) and republishes it
as the contract's `odom`: position (x, y, z) -> (y, x, −z), attitude turned into ENU/FLU
(yaw ψ -> π/2 − ψ), body twist (u, v, w) -> (u, −v, −w) and (p, q, r) -> (p, −q, −r),
covariances mapped alike. Stamps are kept.
"""

from __future__ import annotations

import math

from nav_msgs.msg import Odometry
from rclpy.node import Node

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.frames import (
    M_ENU_NED,
    M_FLU_FRD,
    covariance_in,
    enu_of_ned,
    flu_of_frd,
    orientation_enu_flu,
)
from heol_usv_ros.contract.messages import quaternion_problem, yaw_of_quaternion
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
    QOS_PUB,
    declare_all,
    run_node,
    stream_subscription,
)
from heol_usv_ros.nodes.tf import OdometryTransform, body_frame

PARAMS = parameters.NED_ODOMETRY


def enu_odometry(msg: Odometry, frame_id: str, child_frame_id: str) -> Odometry:
    """The ENU / FLU odometry of a NED / FRD one."""
    out = Odometry()
    out.header.stamp = msg.header.stamp
    out.header.frame_id, out.child_frame_id = frame_id, child_frame_id
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    o = out.pose.pose
    o.position.x, o.position.y, o.position.z = enu_of_ned(p.x, p.y, p.z)
    o.orientation.x, o.orientation.y, o.orientation.z, o.orientation.w = \
        orientation_enu_flu((q.x, q.y, q.z, q.w))
    out.pose.covariance = covariance_in(msg.pose.covariance, M_ENU_NED).ravel().tolist()
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    t = out.twist.twist
    t.linear.x, t.linear.y, t.linear.z = flu_of_frd(lin.x, lin.y, lin.z)
    t.angular.x, t.angular.y, t.angular.z = flu_of_frd(ang.x, ang.y, ang.z)
    out.twist.covariance = covariance_in(msg.twist.covariance, M_FLU_FRD).ravel().tolist()
    return out


def ned_problem(msg: Odometry) -> str | None:
    """Why a NED odometry message cannot be converted (one line), or None: non-finite
    fields, an orientation that is not a unit quaternion."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    values = (p.x, p.y, p.z, q.x, q.y, q.z, q.w, lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    if not all(map(math.isfinite, values)):
        return "non-finite pose or twist"
    return quaternion_problem(q)


class NedOdometryNode(Node):
    def __init__(self) -> None:
        super().__init__("ned_odometry", **NODE_OPTIONS)
        self.values = declare_all(self, PARAMS)
        #: the ENU odometry's body frame, as /tf and the viewer name it (REP-105)
        self.child_frame_id = body_frame(self.get_namespace(), self.values["frame_prefix"],
                                         self.values["child_frame_id"])
        self.tf = OdometryTransform(self, self.child_frame_id, self.values["publish_tf"])
        self.count = self.refused = 0
        self.gate = PositionGate(GateParams(
            **{f: self.values[f] for f in GateParams.__dataclass_fields__}))
        self.refused_reason: str | None = None
        self.pub = self.create_publisher(Odometry, topics.ODOM.name, QOS_PUB)
        stream_subscription(self, Odometry, self.values["input_topic"], self._on_odom)
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        self.get_logger().info(f"{self.resolve_topic_name(self.values['input_topic'])} "
                               f"(NED/FRD) -> {self.pub.topic_name} (ENU/FLU)")

    def _status(self) -> Status:
        values = {"converted": str(self.count), "refused": str(self.refused)}
        reason, self.refused_reason = self.refused_reason, None
        if reason is not None:
            return ERROR, f"input refused: {reason}", values
        return (OK, "converting", values) if self.count else (WARN, "waiting for odometry",
                                                               values)

    def _jump(self, out: Odometry) -> str | None:
        """Why the ENU odometry `out` is a position jump from the track (not forwarded), or
        None; a re-acquisition is logged and forwarded (the guidance restarts on it)."""
        p, c = out.pose.pose.position, out.pose.covariance
        t = out.header.stamp.sec + out.header.stamp.nanosec * 1e-9
        var = horizontal_variance([[c[0], c[1]], [c[6], c[7]]], self.values["fix_std_m"])
        track = self.gate.track
        verdict = self.gate.check(t, p.x, p.y, var)
        q = out.pose.pose.orientation
        psi = yaw_of_quaternion(q.x, q.y, q.z, q.w)
        lin = out.twist.twist.linear
        w = complex(lin.x, lin.y) * complex(math.cos(psi), math.sin(psi))
        if verdict == JUMP:
            r = gate_radius_m(t - track.t_s, var, track, self.gate.params)
            return (f"position {self.gate.last_offset_m:.2f} m from where the last one, "
                    f"carried by its velocity, puts the boat (gate {r:.2f} m): a jump, not "
                    f"forwarded ({self.gate.streak} in a row)")
        if verdict == REACQUIRED:
            self.get_logger().warn(f"position re-acquired {self.gate.last_offset_m:.2f} m off "
                                   "the old track: a new start")
        self.gate.velocity(w.real, w.imag, 0.5 * (out.twist.covariance[0]
                                                  + out.twist.covariance[7]))
        return None

    def _on_odom(self, msg: Odometry) -> None:
        problem = ned_problem(msg)
        if problem is not None:  # forwarded, it would reach the controllers as a heading
            self.refused += 1
            self.refused_reason = problem
            throttled(self.get_logger(), "error", f"{problem}: not converted", 1.0)
            return
        out = enu_odometry(msg, self.values["frame_id"], self.child_frame_id)
        jump = self._jump(out)
        if jump is not None:
            self.refused += 1
            self.refused_reason = jump
            throttled(self.get_logger(), "error", jump, 1.0)
            return
        self.pub.publish(out)
        self.tf.publish(out)
        self.count += 1


def main(args: list[str] | None = None) -> int:
    return run_node(NedOdometryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
