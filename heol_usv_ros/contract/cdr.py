"""Raw CDR of the stamped messages that flow at the control rate, built and read with
`struct` instead of rclpy's message objects.

Why: rclpy converts a message object to CDR in C, field by field, in 20–50 µs (an
`Odometry` with its two covariance arrays; building the object costs as much again), and
back as slowly. At 100 Hz per vessel that conversion was most of what a fleet's simulator
and controllers spent (doc/benchmarks.md). `struct` does it in 1–3 µs; the publisher takes
the bytes as they are (`Publisher.publish(bytes)`), a `raw=True` subscription hands them
over undecoded.

The bytes are what rclpy's `serialize_message` writes for the same message (tested both
ways through rclpy's reader; Fast CDR leaves its padding unwritten, ours is zero): classic
little-endian CDR (encapsulation 0x0001), the layout every ROS 2 middleware reads. A
decoder reads any frame id; a message in another encapsulation (big-endian) or one that
does not parse goes to the fallback it was given (the nodes give rclpy's deserializer,
which reads what it can and refuses the rest). ROS-free, as the contract is. A decoder
returns a read-only view with the message's field names (`msg.header.stamp.sec`,
`msg.pose.pose.orientation.z`, ...), so that the nodes read a view and an rclpy message
alike; covariances are not read at the control rate and are not in the views.

Bags read the same layouts with numpy, many messages at once (`block_layout`,
`block_floats`): one module knows where every field sits.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Mapping
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

#: Classic CDR, little endian, no options.
CDR_LE = b"\x00\x01\x00\x00"
_STAMP = struct.Struct("<iI")
_U32 = struct.Struct("<I")
_ZERO_COVARIANCE = bytes(36 * 8)


class Time(NamedTuple):
    sec: int
    nanosec: int


class Header(NamedTuple):
    stamp: Time
    frame_id: str


class Vector3(NamedTuple):
    x: float
    y: float
    z: float


class Quaternion(NamedTuple):
    x: float
    y: float
    z: float
    w: float


class Pose(NamedTuple):
    position: Vector3
    orientation: Quaternion


class PoseWithCovariance(NamedTuple):
    pose: Pose


class Twist(NamedTuple):
    linear: Vector3
    angular: Vector3


class TwistWithCovariance(NamedTuple):
    twist: Twist


class Odometry(NamedTuple):
    header: Header
    child_frame_id: str
    pose: PoseWithCovariance
    twist: TwistWithCovariance


class Wrench(NamedTuple):
    force: Vector3
    torque: Vector3


class WrenchStamped(NamedTuple):
    header: Header
    wrench: Wrench


class QuaternionStamped(NamedTuple):
    header: Header
    quaternion: Quaternion


class JointState(NamedTuple):
    header: Header
    name: tuple[str, ...]
    position: tuple[float, ...]
    velocity: tuple[float, ...]
    effort: tuple[float, ...]


# -- encoding ------------------------------------------------------------------------------
def _string(text: str, offset: int) -> tuple[bytes, int]:
    """A CDR string (uint32 length with its NUL, the bytes, NUL) at body offset `offset`
    (aligned to 4 first); returns the bytes and the offset after them."""
    pad = -offset % 4
    data = text.encode()
    out = b"\0" * pad + _U32.pack(len(data) + 1) + data + b"\0"
    return out, offset + len(out)


@lru_cache(maxsize=256)
def _frames(frame_id: str, child_frame_id: str | None, align: int) -> bytes:
    """The bytes between a header's stamp and the next field: the frame id (and an
    Odometry's child frame id), padded so that the next field starts aligned to `align`
    (8 before doubles)."""
    out, end = _string(frame_id, 8)
    if child_frame_id is not None:
        child, end = _string(child_frame_id, end)
        out += child
    return out + b"\0" * (-end % align)


def _stamped(ns: int, frame_id: str, child_frame_id: str | None = None,
             align: int = 8) -> bytes:
    sec, nanosec = divmod(ns, 1_000_000_000)
    return CDR_LE + _STAMP.pack(sec, nanosec) + _frames(frame_id, child_frame_id, align)


_ODOM_POSE = struct.Struct("<7d")
_ODOM_TWIST = struct.Struct("<6d")
_VECTOR3 = struct.Struct("<3d")
_QUATERNION = struct.Struct("<4d")
_WRENCH = struct.Struct("<6d")


def odometry(ns: int, frame_id: str, child_frame_id: str, position: tuple[float, float, float],
             orientation: tuple[float, float, float, float],
             linear: tuple[float, float, float], angular: tuple[float, float, float]) -> bytes:
    """nav_msgs/Odometry stamped ns [ns]: pose (position [m], orientation quaternion
    x, y, z, w) in frame_id, twist (linear [m/s], angular [rad/s]) in child_frame_id;
    covariances zero (unknown)."""
    return (_stamped(ns, frame_id, child_frame_id) + _ODOM_POSE.pack(*position, *orientation)
            + _ZERO_COVARIANCE + _ODOM_TWIST.pack(*linear, *angular) + _ZERO_COVARIANCE)


def wrench_stamped(ns: int, frame_id: str, force: tuple[float, float, float],
                   torque: tuple[float, float, float]) -> bytes:
    """geometry_msgs/WrenchStamped: force [N], torque [N.m] in frame_id."""
    return _stamped(ns, frame_id) + _WRENCH.pack(*force, *torque)


def quaternion_stamped(ns: int, frame_id: str,
                       quaternion: tuple[float, float, float, float]) -> bytes:
    """geometry_msgs/QuaternionStamped (x, y, z, w)."""
    return _stamped(ns, frame_id) + _QUATERNION.pack(*quaternion)


def vector3_stamped(ns: int, frame_id: str, vector: tuple[float, float, float]) -> bytes:
    """geometry_msgs/Vector3Stamped."""
    return _stamped(ns, frame_id) + _VECTOR3.pack(*vector)


def joint_state(ns: int, frame_id: str, names: tuple[str, ...],
                effort: tuple[float, ...]) -> bytes:
    """sensor_msgs/JointState with names and efforts, no positions or velocities."""
    out = _stamped(ns, frame_id, align=4)
    offset = len(out) - 4
    out += _U32.pack(len(names))
    offset += 4
    for name in names:
        s, offset = _string(name, offset)
        out += s
    pad = -offset % 4
    out += bytes(pad + 8)  # position[] and velocity[]: empty (each a uint32 count 0)
    offset += pad + 8
    out += _U32.pack(len(effort))
    offset += 4
    return out + b"\0" * (-offset % 8) + struct.pack(f"<{len(effort)}d", *effort)


def diagnostic_array(ns: int, level: bytes, name: str, message: str, hardware_id: str,
                     values: Mapping[str, str]) -> bytes:
    """diagnostic_msgs/DiagnosticArray stamped ns [ns] (frame id empty) holding one
    DiagnosticStatus: level (one byte: OK, WARN, ERROR, STALE), name, message, hardware id
    and its key-value pairs, in order."""
    head = _stamped(ns, "", align=4)
    out = [head, _U32.pack(1), bytes(level)]  # one status; its level byte
    offset = len(head) - len(CDR_LE) + 4 + 1  # body offset after the count and the level
    for text in (name, message, hardware_id):
        s, offset = _string(text, offset)
        out.append(s)
    pad = -offset % 4
    out.append(b"\0" * pad + _U32.pack(len(values)))
    offset += pad + 4
    for key, value in values.items():
        for text in (key, value):
            s, offset = _string(text, offset)
            out.append(s)
    return b"".join(out)


def clock(ns: int) -> bytes:
    """rosgraph_msgs/Clock at ns [ns]."""
    return CDR_LE + _STAMP.pack(*divmod(ns, 1_000_000_000))


def float64(value: float) -> bytes:
    """std_msgs/Float64."""
    return CDR_LE + struct.pack("<d", value)


# -- decoding ------------------------------------------------------------------------------
class _Reader:
    """A cursor over a little-endian CDR body (offsets from the body's start)."""

    __slots__ = ("data", "pos")

    def __init__(self, data: bytes):
        self.data = data
        self.pos = 0

    def align(self, n: int) -> None:
        self.pos += -self.pos % n

    def unpack(self, fmt: struct.Struct, align: int):
        self.align(align)
        values = fmt.unpack_from(self.data, 4 + self.pos)
        self.pos += fmt.size
        return values

    def string(self) -> str:
        (n,) = self.unpack(_U32, 4)
        start = 4 + self.pos
        if n < 1 or start + n > len(self.data) or self.data[start + n - 1] != 0:
            raise ValueError("bad CDR string")
        self.pos += n
        return self.data[start:start + n - 1].decode()

    def header(self) -> Header:
        sec, nanosec = self.unpack(_STAMP, 4)
        return Header(Time(sec, nanosec), self.string())

    def doubles(self) -> tuple[float, ...]:
        (n,) = self.unpack(_U32, 4)
        if n > (len(self.data) - 4 - self.pos) // 8:
            raise ValueError("bad CDR sequence length")
        return self.unpack(struct.Struct(f"<{n}d"), 8) if n else ()


def _read_odometry(r: _Reader) -> Odometry:
    header, child = r.header(), r.string()
    p = r.unpack(_ODOM_POSE, 8)
    r.pos += 36 * 8
    t = r.unpack(_ODOM_TWIST, 8)
    return Odometry(header, child,
                    PoseWithCovariance(Pose(Vector3(*p[:3]), Quaternion(*p[3:]))),
                    TwistWithCovariance(Twist(Vector3(*t[:3]), Vector3(*t[3:]))))


def _read_wrench_stamped(r: _Reader) -> WrenchStamped:
    header = r.header()
    w = r.unpack(_WRENCH, 8)
    return WrenchStamped(header, Wrench(Vector3(*w[:3]), Vector3(*w[3:])))


def _read_quaternion_stamped(r: _Reader) -> QuaternionStamped:
    header = r.header()
    return QuaternionStamped(header, Quaternion(*r.unpack(_QUATERNION, 8)))


def _read_joint_state(r: _Reader) -> JointState:
    header = r.header()
    (n,) = r.unpack(_U32, 4)
    if n > len(r.data):
        raise ValueError("bad CDR sequence length")
    names = tuple(r.string() for _ in range(n))
    return JointState(header, names, r.doubles(), r.doubles(), r.doubles())


_READERS: dict[str, Callable[[_Reader], Any]] = {
    "nav_msgs/msg/Odometry": _read_odometry,
    "geometry_msgs/msg/WrenchStamped": _read_wrench_stamped,
    "geometry_msgs/msg/QuaternionStamped": _read_quaternion_stamped,
    "sensor_msgs/msg/JointState": _read_joint_state,
}


def type_name(msg_type: type) -> str:
    """'pkg/msg/Name' of a message class (rclpy's: the module is pkg.msg._name)."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def decoder(name: str, fallback: Callable[[bytes], Any]) -> Callable[[Any], Any] | None:
    """A function from what a `raw=True` subscription to the type `name` ('pkg/msg/Name')
    hands over (bytes) to a view of the message, or None when this module has no reader for
    the type. It returns a message object as it is (in-process delivery may hand one over),
    and hands bytes it cannot read (another encapsulation, a malformed message) to
    `fallback` (the middleware's deserializer: a message object, or None if it cannot)."""
    read = _READERS.get(name)
    if read is None:
        return None

    def decode(data: Any) -> Any:
        if not isinstance(data, bytes):
            return data
        if data[:2] == CDR_LE[:2]:
            try:
                return read(_Reader(data))
            except (struct.error, ValueError, UnicodeDecodeError):
                pass
        return fallback(data)

    return decode


# -- a reference's samples, all at once --------------------------------------------------
class TrajectoryArrays(NamedTuple):
    """The first joint of a trajectory_msgs/MultiDOFJointTrajectory as arrays: header stamp
    [s], frame id, point offsets [s] (time_from_start), position, velocity and acceleration
    (complex x + iy: [m], [m/s], [m/s²]) per point."""

    stamp_s: float
    frame_id: str
    offsets: Any
    p: Any
    v: Any
    a: Any


#: Bytes from one point's transform to the next, when each point carries exactly one
#: transform, twist of velocity and twist of acceleration (what the trajectory node sends):
#: translation and rotation (7 float64), count and padding, velocity (6), count and
#: padding, acceleration (6), time_from_start (int32, uint32), the next count and padding.
_POINT_STRIDE = 184


def trajectory_arrays(data: bytes) -> TrajectoryArrays:
    """A MultiDOFJointTrajectory's CDR read with numpy at once (about 1 ms for 4000 points,
    where rclpy's message objects take 80–230 ms on the thread that runs the control
    steps). ValueError when it is not classic little-endian CDR, has no point, or a point
    does not carry exactly one transform, velocity and acceleration (the caller then reads
    it the slow way)."""
    if data[:2] != CDR_LE[:2]:
        raise ValueError("not little-endian CDR")
    r = _Reader(data)
    header = r.header()
    (names,) = r.unpack(_U32, 4)
    if names > len(data):
        raise ValueError("bad CDR sequence length")
    for _ in range(names):
        r.string()
    (n,) = r.unpack(_U32, 4)
    if n == 0:
        raise ValueError("reference/trajectory has no points")
    r.align(4)
    first_count = r.pos
    base = first_count + 4 + (-(first_count + 4) % 8)  # the first point's translation
    body = np.frombuffer(data, dtype=np.uint8, offset=4)
    # The last point ends the message (CDR may pad it to 8 bytes): any other length is
    # another layout.
    if not 0 <= body.size - (base + (n - 1) * _POINT_STRIDE + 176) < 8:
        raise ValueError("bad CDR length for the points it counts, each with exactly one "
                         "transform, velocity and acceleration")

    def column(offset: int, dtype: str, count: int = 1):
        return np.ndarray((n, count), dtype=dtype, buffer=body, offset=base + offset,
                          strides=(_POINT_STRIDE, np.dtype(dtype).itemsize))

    counts = np.concatenate([
        column(-8, "<u4")[1:, 0], column(56, "<u4")[:, 0], column(112, "<u4")[:, 0]])
    (first,) = struct.unpack_from("<I", data, 4 + first_count)
    if first != 1 or np.any(counts != 1):
        raise ValueError("a point without exactly one transform, velocity, acceleration")
    xyz = column(0, "<f8", 7)
    vel = column(64, "<f8", 6)
    acc = column(120, "<f8", 6)
    # Correctly rounded from the nanoseconds, as control.reference.duration_s.
    ns = column(168, "<i4")[:, 0].astype(np.int64) * 1_000_000_000 + column(172, "<u4")[:, 0]
    offsets = ns.astype(float) / 1e9
    stamp = (header.stamp.sec * 1_000_000_000 + header.stamp.nanosec) / 1e9
    return TrajectoryArrays(stamp, header.frame_id, offsets, xyz[:, 0] + 1j * xyz[:, 1],
                            vel[:, 0] + 1j * vel[:, 1], acc[:, 0] + 1j * acc[:, 1])


# -- many messages of one layout at once (bags) ------------------------------------------
#: The float64 fields a bag reads, as byte offsets from the first 8-aligned offset after
#: the header's strings, from the structs above: Odometry x, y, orientation (x, y, z, w),
#: then past the pose covariance u, v and r; a Vector3Stamped's x, y; a QuaternionStamped's
#: x, y, z, w; a WrenchStamped's force.x and torque.z.
_TWIST_AT = _ODOM_POSE.size + len(_ZERO_COVARIANCE)
BLOCK_FIELDS: dict[str, tuple[int, ...]] = {
    "nav_msgs/msg/Odometry": (0, 8, 24, 32, 40, 48, _TWIST_AT, _TWIST_AT + 8,
                              _TWIST_AT + 40),
    "geometry_msgs/msg/Vector3Stamped": (0, 8),
    "geometry_msgs/msg/QuaternionStamped": (0, 8, 16, 24),
    "geometry_msgs/msg/WrenchStamped": (0, 40),
}


def _u32_at(raw, off: int) -> int:
    return int.from_bytes(raw[off:off + 4], "little")


def block_layout(msgtype: str, raw) -> tuple[int, ...] | None:
    """(the offsets of its string lengths..., the offset of its float64 block) of one
    message of a BLOCK_FIELDS type: messages with the same tuple and length share a byte
    layout. None when it is too short or not little-endian CDR."""
    if len(raw) < 16 or raw[1] != 1:
        return None
    off = 16 + _u32_at(raw, 12)
    probes = [12]
    if msgtype == "nav_msgs/msg/Odometry":  # the child frame id
        off += -(off - 4) % 4
        probes.append(off)
        off += 4 + _u32_at(raw, off)
    off += -(off - 4) % 8
    return (*probes, off)


def block_floats(msgtype: str, raws: list, arr: np.ndarray | None = None
                 ) -> tuple[np.ndarray, list[np.ndarray]]:
    """Header stamps [ns] and the BLOCK_FIELDS columns of messages that share one byte
    layout, all at once (`arr`: their bytes as an (n, length) uint8 array, when the caller
    has it already)."""
    base = block_layout(msgtype, raws[0])[-1]
    if arr is None:
        arr = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), len(raws[0]))
    stamps = (arr[:, 4:8].copy().view("<i4").ravel().astype(np.int64) * 1_000_000_000
              + arr[:, 8:12].copy().view("<u4").ravel())
    return stamps, [arr[:, base + o:base + o + 8].copy().view("<f8").ravel()
                    for o in BLOCK_FIELDS[msgtype]]
