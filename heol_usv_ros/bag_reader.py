"""Read a run back from a rosbag2 bag (any recorder) without a ROS runtime.

Needs, per vessel namespace, `odom` and `reference/trajectory`; uses `sim/ground_truth`
(preferred for the position), `heol/disturbance_estimate`, `sim/disturbance`,
`cmd/heading`, `cmd/surge_force`, `cmd/yaw_moment` when present (NaN otherwise).
Samples are aligned on header stamps (commands carry the stamp of their odometry).

The fixed-layout messages are decoded straight from their CDR bytes (`cdr_fields`), a
few struct reads instead of a full deserialization; anything unexpected falls back to
rosbags' deserializer.
"""

from __future__ import annotations

import math
import struct
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from .metrics import RunLog
from .stamps import stamp_to_ns, yaw_of_quaternion
from .trajectory import SampledReference


class BagError(Exception):
    """The bag cannot be used: unreadable, truncated, or missing a needed topic."""


TOPICS = ("odom", "sim/ground_truth", "reference/trajectory", "heol/disturbance_estimate",
          "sim/disturbance", "cmd/heading", "cmd/surge_force", "cmd/yaw_moment")
_TYPES = {
    "odom": "nav_msgs/msg/Odometry", "sim/ground_truth": "nav_msgs/msg/Odometry",
    "heol/disturbance_estimate": "geometry_msgs/msg/Vector3Stamped",
    "sim/disturbance": "geometry_msgs/msg/Vector3Stamped",
    "cmd/heading": "geometry_msgs/msg/QuaternionStamped",
    "cmd/surge_force": "geometry_msgs/msg/WrenchStamped",
    "cmd/yaw_moment": "geometry_msgs/msg/WrenchStamped",
    "reference/trajectory": "trajectory_msgs/msg/MultiDOFJointTrajectory",
}


@dataclass
class BagSamples:
    """What one vessel's topics hold, keyed by header stamp [ns].

    odom_sequence: (stamp, (x, y, ψ, u, v, r)) in recorded order, repeats included, as the
    guidance received them; truth: stamp -> (x, y, ψ); fhat, disturbance: stamp -> (x, y);
    heading [rad], surge [N], yaw [N·m]: stamp -> value; reference: the last one recorded.
    """

    odom_sequence: list = field(default_factory=list)
    truth: dict = field(default_factory=dict)
    fhat: dict = field(default_factory=dict)
    disturbance: dict = field(default_factory=dict)
    heading: dict = field(default_factory=dict)
    surge: dict = field(default_factory=dict)
    yaw: dict = field(default_factory=dict)
    reference: SampledReference | None = None
    messages: int = 0


# -- CDR (little endian) field extraction ------------------------------------------------
_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_D3 = struct.Struct("<3d")
_D4 = struct.Struct("<4d")
_D7 = struct.Struct("<7d")
_D6 = struct.Struct("<6d")


def _after_header(raw: bytes) -> tuple[int, int]:
    """(stamp ns, offset after header.frame_id) of a CDR message starting with a Header."""
    sec, nsec = _STAMP.unpack_from(raw, 4)
    (length,) = _U32.unpack_from(raw, 12)
    return sec * 1_000_000_000 + nsec, 16 + length


def _align(offset: int, n: int) -> int:
    # CDR aligns relative to the end of the 4-byte encapsulation header.
    return offset + (-(offset - 4) % n)


def cdr_fields(msgtype: str, raw: bytes) -> tuple[int, tuple] | None:
    """(stamp ns, fields) from the CDR bytes of the message types a run uses, or None
    when the bytes are not little-endian CDR of that layout (then deserialize instead).

    Odometry -> (x, y, ψ, u, v, r); Vector3Stamped -> (x, y); QuaternionStamped -> (ψ,);
    WrenchStamped -> (force.x, torque.z).
    """
    if raw[1] != 1:  # not CDR_LE
        return None
    stamp, off = _after_header(raw)
    if msgtype == "nav_msgs/msg/Odometry":
        off = _align(off, 4)
        (length,) = _U32.unpack_from(raw, off)
        off = _align(off + 4 + length, 8)
        x, y, _, qx, qy, qz, qw = _D7.unpack_from(raw, off)
        u, v, _, _, _, r = _D6.unpack_from(raw, off + 56 + 288)
        return stamp, (x, y, yaw_of_quaternion(qx, qy, qz, qw), u, v, r)
    off = _align(off, 8)
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        x, y, _ = _D3.unpack_from(raw, off)
        return stamp, (x, y)
    if msgtype == "geometry_msgs/msg/QuaternionStamped":
        return stamp, (yaw_of_quaternion(*_D4.unpack_from(raw, off)),)
    if msgtype == "geometry_msgs/msg/WrenchStamped":
        fx, _, _, _, _, tz = _D6.unpack_from(raw, off)
        return stamp, (fx, tz)
    return None


def _fields_from_msg(msgtype: str, msg) -> tuple[int, tuple]:
    stamp = stamp_to_ns(msg.header.stamp)
    if msgtype == "nav_msgs/msg/Odometry":
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        tw = msg.twist.twist
        return stamp, (p.x, p.y, yaw_of_quaternion(q.x, q.y, q.z, q.w), tw.linear.x,
                       tw.linear.y, tw.angular.z)
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        return stamp, (msg.vector.x, msg.vector.y)
    if msgtype == "geometry_msgs/msg/QuaternionStamped":
        q = msg.quaternion
        return stamp, (yaw_of_quaternion(q.x, q.y, q.z, q.w),)
    return stamp, (msg.wrench.force.x, msg.wrench.torque.z)


# -- reading ----------------------------------------------------------------------------
def _ns_topic(namespace: str, name: str) -> str:
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def _reason(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def bag_parts(bag: Path) -> list[Path]:
    """The bag itself, or the complete split bags inside it (the recorder's
    `split_duration_s`), in order."""
    bag = Path(bag)
    if not bag.exists():
        raise BagError(f"{bag}: no such bag")
    if bag.is_dir() and not (bag / "metadata.yaml").exists():
        parts = sorted((p for p in bag.iterdir() if (p / "metadata.yaml").exists()),
                       key=lambda p: int(p.name.rsplit("_", 1)[-1])
                       if p.name.rsplit("_", 1)[-1].isdigit() else -1)
        if parts:
            return parts
    return [bag]


def _open(bag: Path) -> AnyReader:
    parts = bag_parts(bag)
    try:
        reader = AnyReader(parts, default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad bag
        raise BagError(f"{bag}: cannot open bag ({_reason(exc)})") from None
    return reader


def vessel_namespaces(bag: Path) -> list[str]:
    """Namespaces that hold an `odom` topic, e.g. [''] or ['usv1', 'usv2']."""
    reader = _open(bag)
    try:
        names = [c.topic for c in reader.connections]
    finally:
        reader.close()
    out = sorted({t[: -len("/odom")].strip("/") for t in names if t.endswith("/odom")})
    if not out:
        raise BagError(f"{bag}: no odom topic in the bag")
    return out


def read_samples(bag: Path, namespace: str = "", progress: bool | None = None) -> BagSamples:
    """Everything one vessel's topics hold; BagError (one line) if the bag is unusable."""
    bag = Path(bag)
    want = {_ns_topic(namespace, k): k for k in TOPICS}
    out = BagSamples()
    reader = _open(bag)
    try:
        conns = [c for c in reader.connections if c.topic in want]
        have = {want[c.topic] for c in conns}
        for key in ("odom", "reference/trajectory"):
            if key not in have:
                raise BagError(f"{bag}: needed topic {_ns_topic(namespace, key)} is not in "
                               "the bag")
        for c in conns:
            if c.msgtype != _TYPES[want[c.topic]]:
                raise BagError(f"{bag}: {c.topic} is {c.msgtype}, expected "
                               f"{_TYPES[want[c.topic]]}")
        total = sum(c.msgcount for c in conns)
        tick = _progress(bag, total, progress)
        store = {"sim/ground_truth": out.truth, "heol/disturbance_estimate": out.fhat,
                 "sim/disturbance": out.disturbance}
        scalar = {"cmd/heading": (out.heading, 0), "cmd/surge_force": (out.surge, 0),
                  "cmd/yaw_moment": (out.yaw, 1)}
        key_of = {c.id: want[c.topic] for c in conns}
        n = 0
        for conn, _t, raw in reader.messages(connections=conns):
            key = key_of[conn.id]
            n += 1
            if n & 0xFFFF == 0:
                tick(n)
            if key == "reference/trajectory":
                out.reference = SampledReference.from_msg(reader.deserialize(raw, conn.msgtype))
                continue
            got = cdr_fields(conn.msgtype, raw)
            if got is None:
                got = _fields_from_msg(conn.msgtype, reader.deserialize(raw, conn.msgtype))
            stamp, values = got
            if key == "odom":
                out.odom_sequence.append((stamp, values))
            elif key in store:
                store[key][stamp] = values[:3] if key == "sim/ground_truth" else values
            else:
                target, i = scalar[key]
                target[stamp] = values[i]
        tick(n, done=True)
        out.messages = n
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - truncated or corrupt storage, bad CDR
        raise BagError(f"{bag}: cannot read bag ({_reason(exc)})") from None
    finally:
        reader.close()
    return out


def _progress(bag: Path, total: int, enabled: bool | None) -> Callable[..., None]:
    """A progress bar on stderr for long bags (tqdm), or nothing."""
    if enabled is None:
        enabled = total > 500_000 and sys.stderr.isatty()
    if not enabled:
        return lambda n, done=False: None
    from tqdm import tqdm

    bar = tqdm(total=total, unit="msg", unit_scale=True, desc=Path(bag).name, leave=False,
               mininterval=0.5)
    state = {"n": 0, "t": time.monotonic()}

    def tick(n: int, done: bool = False) -> None:
        bar.update(n - state["n"])
        state["n"] = n
        if done:
            bar.close()

    return tick


def read_run(bag: Path, namespace: str = "", progress: bool | None = None) -> RunLog:
    """The RunLog of one vessel of the bag; BagError with one line if it cannot be built."""
    return run_log(read_samples(bag, namespace, progress), bag)


def run_log(s: BagSamples, bag: Path | str = "bag") -> RunLog:
    if s.reference is None:
        raise BagError(f"{bag}: reference/trajectory has no message")
    odom = {stamp: v[:3] for stamp, v in s.odom_sequence}
    pose = s.truth or odom
    if not pose:
        raise BagError(f"{bag}: odom has no message")
    stamps = sorted(pose)
    ts = np.array(stamps, dtype=np.int64) / 1e9  # correctly rounded: 110 s stays 110.0

    def col(d: dict, i: int | None = None) -> np.ndarray:
        if i is None:
            return np.array([d.get(k, math.nan) for k in stamps], dtype=float)
        return np.array([d[k][i] if k in d else math.nan for k in stamps], dtype=float)

    ref = s.reference.sample
    heading = col(s.heading)
    return RunLog(
        t=ts, position=col(pose, 0) + 1j * col(pose, 1),
        reference=np.array([ref(t)[0] for t in ts]), psi=np.unwrap(col(pose, 2)),
        psi_ref=np.where(np.isnan(heading), np.nan, np.unwrap(np.nan_to_num(heading))),
        tau_u=col(s.surge), tau_r=col(s.yaw),
        F_hat=col(s.fhat, 0) + 1j * col(s.fhat, 1),
        disturbance=col(s.disturbance, 0) + 1j * col(s.disturbance, 1),
    )
