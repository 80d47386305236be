"""contract.cdr against rclpy's own (de)serializer (a node test: the ROS-free core run has
no rclpy): what it writes rclpy reads as the same message, what rclpy writes it reads as
the same fields, for frame ids of every length (alignment) and random values; other
encapsulations and malformed bytes go to rclpy."""

from __future__ import annotations

import math
import random

import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import QuaternionStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from heol_usv_ros.contract import cdr
from heol_usv_ros.contract.messages import (
    odometry_state,
    state_odometry_cdr,
    thrust_command,
    thrust_command_cdr,
)
from heol_usv_ros.control.reference import duration_s
from heol_usv_ros.nodes.runtime import deserializer


def _decoder(msg_type):
    return cdr.decoder(cdr.type_name(msg_type), deserializer(msg_type))


FRAMES = ["", "a", "ab", "abc", "odom", "base_link", "map_ned_frame", "é_utf8"]


def _values(rng: random.Random, n: int) -> tuple[float, ...]:
    return tuple(rng.uniform(-1e3, 1e3) for _ in range(n))


def _stamp(rng: random.Random) -> int:
    return rng.randrange(0, 2**31) * 1_000_000_000 + rng.randrange(0, 1_000_000_000)


def _same_length_as_rclpy(ours: bytes, msg) -> None:
    # Fast CDR leaves its padding bytes unwritten (not zero): equal lengths, and every
    # field equal through rclpy's reader, are what can be compared.
    assert len(ours) == len(bytes(serialize_message(msg)))


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("child", FRAMES[:5])
def test_odometry_both_ways(frame, child):
    rng = random.Random(hash((frame, child)) & 0xFFFF)
    ns = _stamp(rng)
    p, q, lin, ang = _values(rng, 3), _values(rng, 4), _values(rng, 3), _values(rng, 3)
    ours = cdr.odometry(ns, frame, child, p, q, lin, ang)
    msg = deserialize_message(ours, Odometry)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == divmod(ns, 10**9)
    assert (msg.header.frame_id, msg.child_frame_id) == (frame, child)
    pose, tw = msg.pose.pose, msg.twist.twist
    assert (pose.position.x, pose.position.y, pose.position.z) == p
    assert (pose.orientation.x, pose.orientation.y, pose.orientation.z,
            pose.orientation.w) == q
    assert (tw.linear.x, tw.linear.y, tw.linear.z) == lin
    assert (tw.angular.x, tw.angular.y, tw.angular.z) == ang
    assert not any(msg.pose.covariance) and not any(msg.twist.covariance)
    _same_length_as_rclpy(ours, msg)
    # rclpy's bytes (with covariances, which the view skips), read back
    msg.pose.covariance[7] = 3.5
    msg.twist.covariance[35] = -2.0
    view = _decoder(Odometry)(bytes(serialize_message(msg)))
    assert view.header.stamp == (msg.header.stamp.sec, msg.header.stamp.nanosec)
    assert (view.header.frame_id, view.child_frame_id) == (frame, child)
    assert tuple(view.pose.pose.position) == p and tuple(view.pose.pose.orientation) == q
    assert tuple(view.twist.twist.linear) == lin and tuple(view.twist.twist.angular) == ang


@pytest.mark.parametrize("frame", FRAMES)
def test_stamped_commands_both_ways(frame):
    rng = random.Random(len(frame))
    ns = _stamp(rng)
    force, torque, quat, vec = _values(rng, 3), _values(rng, 3), _values(rng, 4), \
        _values(rng, 3)
    w = deserialize_message(cdr.wrench_stamped(ns, frame, force, torque), WrenchStamped)
    assert w.header.frame_id == frame
    assert (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z) == force
    assert (w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) == torque
    view = _decoder(WrenchStamped)(bytes(serialize_message(w)))
    assert tuple(view.wrench.force) == force and tuple(view.wrench.torque) == torque
    assert view.header.stamp == divmod(ns, 10**9) and view.header.frame_id == frame
    _same_length_as_rclpy(cdr.wrench_stamped(ns, frame, force, torque), w)

    q = deserialize_message(cdr.quaternion_stamped(ns, frame, quat), QuaternionStamped)
    assert (q.quaternion.x, q.quaternion.y, q.quaternion.z, q.quaternion.w) == quat
    view = _decoder(QuaternionStamped)(bytes(serialize_message(q)))
    assert tuple(view.quaternion) == quat and view.header.frame_id == frame

    v = deserialize_message(cdr.vector3_stamped(ns, frame, vec), Vector3Stamped)
    assert (v.vector.x, v.vector.y, v.vector.z) == vec and v.header.frame_id == frame
    assert (v.header.stamp.sec, v.header.stamp.nanosec) == divmod(ns, 10**9)


@pytest.mark.parametrize("names", [(), ("left",), ("left", "right"), ("a", "bb", "ccc")])
def test_joint_state_both_ways(names):
    effort = tuple(float(i) - 0.25 for i in range(len(names)))
    j = deserialize_message(cdr.joint_state(7, "fr", names, effort), JointState)
    assert tuple(j.name) == names and tuple(j.effort) == effort
    assert len(j.position) == 0 and len(j.velocity) == 0 and j.header.stamp.nanosec == 7
    j.position = [1.0] * len(names)
    view = _decoder(JointState)(bytes(serialize_message(j)))
    assert view.name == names and view.effort == effort
    assert view.position == (1.0,) * len(names) and view.velocity == ()


def test_thrust_command_round_trip_through_the_bytes():
    ns = 123_456_789_012
    view = _decoder(JointState)(thrust_command_cdr(ns, 119.7, -66.7))
    assert thrust_command(view) == (ns, 119.7, -66.7)


@pytest.mark.parametrize("psi", [0.0, 1.0, -2.5, math.pi - 1e-9, -math.pi + 1e-9])
def test_the_state_round_trips_through_the_odometry_bytes(psi):
    state = (12.5, -3.25, psi, 1.5, -0.125, 0.0625)
    view = _decoder(Odometry)(state_odometry_cdr(7, "odom", "base_link", state))
    back = odometry_state(view)
    assert back[:2] == state[:2] and back[3:] == state[3:]  # exact: doubles carried as is
    assert abs(math.remainder(back[2] - psi, 2 * math.pi)) < 1e-12  # through the quaternion
    assert odometry_state(deserialize_message(
        state_odometry_cdr(7, "odom", "base_link", state), Odometry)) == back


@pytest.mark.parametrize("level", [b"\x00", b"\x01", b"\x02", b"\x03"])
@pytest.mark.parametrize("size", [0, 1, 2, 7])
def test_diagnostic_array_reads_back_as_the_report(level, size):
    """What rclpy reads from the bytes is the report, for strings of every length modulo
    4 (alignment) and utf-8, and equals what rclpy writes from the same message object."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

    rng = random.Random(size * 10 + level[0])
    word = lambda: "".join(rng.choice("abcé_ ") for _ in range(rng.randrange(9)))  # noqa: E731
    values = {f"{word()}{k}": word() for k in range(size)}
    name, message = "/usv1/" + word(), word()
    ns = rng.randrange(0, 2**40)
    msg = deserialize_message(cdr.diagnostic_array(ns, level, name, message, "heol_usv_ros",
                                                   values), DiagnosticArray)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == divmod(ns, 1_000_000_000)
    assert msg.header.frame_id == ""
    (status,) = msg.status
    assert (status.level, status.name, status.message, status.hardware_id) == (
        level, name, message, "heol_usv_ros")
    assert {kv.key: kv.value for kv in status.values} == values
    assert [kv.key for kv in status.values] == list(values)
    built = DiagnosticArray(status=[DiagnosticStatus(
        level=level, name=name, message=message, hardware_id="heol_usv_ros",
        values=[KeyValue(key=k, value=v) for k, v in values.items()])])
    built.header.stamp = Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
    assert deserialize_message(serialize_message(built), DiagnosticArray) == msg


def test_clock_and_float64():
    c = deserialize_message(cdr.clock(5_000_000_007), Clock)
    assert c.clock == Time(sec=5, nanosec=7)
    assert deserialize_message(cdr.float64(-2.5), Float64).data == -2.5
    assert cdr.float64(math.pi) == bytes(serialize_message(Float64(data=math.pi)))


def test_a_decoder_passes_objects_through_and_knows_its_types():
    w = WrenchStamped()
    assert _decoder(WrenchStamped)(w) is w
    assert _decoder(Float64) is None  # not read at the control rate: rclpy's


def test_other_encapsulations_and_malformed_bytes_go_to_rclpy():
    decode = _decoder(Odometry)
    good = cdr.odometry(1, "odom", "base_link", (1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0),
                        (0.0,) * 3, (0.0,) * 3)
    assert decode(good[:40]) is None  # truncated: neither reads it
    # A string length beyond the message: not read here, and rclpy refuses it too.
    bad = good[:12] + (10**6).to_bytes(4, "little") + good[16:]
    assert decode(bad) is None
    # Big-endian CDR (encapsulation 0x0000) is rclpy's to read.
    msg = Odometry()
    msg.header.frame_id = "odom"
    be = b"\x00\x00" + bytes(serialize_message(msg))[2:]
    out = decode(be)
    assert out is None or isinstance(out, Odometry)


def _trajectory(rng: random.Random, frame: str, joints: list[str], n: int,
                per_point: tuple[int, int, int] = (1, 1, 1)):
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    msg = MultiDOFJointTrajectory()
    msg.header.stamp.sec, msg.header.stamp.nanosec = rng.randrange(2**31), rng.randrange(10**9)
    msg.header.frame_id, msg.joint_names = frame, joints
    for k in range(n):
        pt = MultiDOFJointTrajectoryPoint()
        for _ in range(per_point[0]):
            tf = Transform()
            tf.translation.x, tf.translation.y, tf.translation.z = _values(rng, 3)
            tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w = _values(rng, 4)
            pt.transforms.append(tf)
        for seq, count in ((pt.velocities, per_point[1]), (pt.accelerations, per_point[2])):
            for _ in range(count):
                tw = Twist()
                tw.linear.x, tw.linear.y, tw.linear.z = _values(rng, 3)
                tw.angular.x, tw.angular.y, tw.angular.z = _values(rng, 3)
                seq.append(tw)
        pt.time_from_start.sec, pt.time_from_start.nanosec = k, rng.randrange(10**9)
        msg.points.append(pt)
    return msg


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("joints", [[], ["base_link"], ["a", "usv1/base_link"]])
def test_a_trajectory_reads_as_rclpy_reads_it(frame, joints):
    rng = random.Random(len(frame) * 7 + len(joints))
    for n in (1, 2, 37):
        msg = _trajectory(rng, frame, joints, n)
        data = serialize_message(msg)
        got = cdr.trajectory_arrays(data)
        back = deserialize_message(data, type(msg))  # rclpy's reading of the same bytes
        assert got.frame_id == back.header.frame_id
        assert got.stamp_s == duration_s(back.header.stamp)
        for i, pt in enumerate(back.points):
            tr, v, a = pt.transforms[0].translation, pt.velocities[0].linear, \
                pt.accelerations[0].linear
            assert got.p[i] == complex(tr.x, tr.y) and got.v[i] == complex(v.x, v.y)
            assert got.a[i] == complex(a.x, a.y)
            assert got.offsets[i] == duration_s(pt.time_from_start)


@pytest.mark.parametrize("per_point", [(2, 1, 1), (1, 0, 1), (1, 1, 0), (1, 2, 1)])
def test_a_trajectory_of_another_shape_is_left_to_rclpy(per_point):
    data = serialize_message(_trajectory(random.Random(1), "odom", ["base_link"], 5,
                                         per_point))
    with pytest.raises(ValueError, match="exactly one"):
        cdr.trajectory_arrays(data)


def test_an_empty_or_cut_trajectory_is_refused():
    rng = random.Random(2)
    with pytest.raises(ValueError, match="no points"):
        cdr.trajectory_arrays(serialize_message(_trajectory(rng, "odom", [], 0)))
    data = serialize_message(_trajectory(rng, "odom", ["base_link"], 10))
    with pytest.raises(ValueError):
        cdr.trajectory_arrays(data[:-40])
    with pytest.raises(ValueError):
        cdr.trajectory_arrays(b"\x01\x00" + data[2:])  # big-endian flag
