"""Read a run back from a rosbag2 bag (any recorder) into a RunLog, without a ROS runtime.

Needs, per vessel namespace, `odom` (or `sim/ground_truth`, preferred for the position)
and `reference/trajectory`; uses `heol/disturbance_estimate`, `sim/disturbance`,
`cmd/heading`, `cmd/surge_force`, `cmd/yaw_moment` when present (NaN otherwise).
Samples are aligned on header stamps (commands carry the stamp of their odometry).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from .metrics import RunLog
from .stamps import stamp_to_ns, yaw_of_quaternion
from .trajectory import SampledReference


class BagError(Exception):
    """The bag cannot be used: unreadable, truncated, or missing a needed topic."""


def _ns_topic(namespace: str, name: str) -> str:
    ns = namespace.strip("/")
    return f"/{ns}/{name}" if ns else f"/{name}"


def _stamp(msg) -> int:
    return stamp_to_ns(msg.header.stamp)


def vessel_namespaces(bag: Path) -> list[str]:
    """Namespaces that hold an `odom` topic, e.g. [''] or ['usv1', 'usv2']."""
    try:
        with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
            names = [c.topic for c in r.connections]
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad bag
        raise BagError(f"{bag}: cannot open bag ({_reason(exc)})") from None
    out = sorted({t[: -len("/odom")].strip("/") for t in names if t.endswith("/odom")})
    if not out:
        raise BagError(f"{bag}: no odom topic in the bag")
    return out


def _reason(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def read_run(bag: Path, namespace: str = "") -> RunLog:
    """The RunLog of one vessel of the bag; BagError with one line if it cannot be built."""
    bag = Path(bag)
    want = {k: _ns_topic(namespace, k) for k in (
        "odom", "sim/ground_truth", "reference/trajectory", "heol/disturbance_estimate",
        "sim/disturbance", "cmd/heading", "cmd/surge_force", "cmd/yaw_moment")}
    series: dict[str, dict[int, tuple]] = {k: {} for k in want}
    reference = None
    try:
        with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            conns = [c for c in reader.connections if c.topic in want.values()]
            have = {c.topic for c in conns}
            for key in ("odom", "reference/trajectory"):
                if want[key] not in have:
                    raise BagError(f"{bag}: needed topic {want[key]} is not in the bag")
            key_of = {v: k for k, v in want.items()}
            for conn, _t, raw in reader.messages(connections=conns):
                key = key_of[conn.topic]
                msg = reader.deserialize(raw, conn.msgtype)
                if key == "reference/trajectory":
                    reference = SampledReference.from_msg(msg)
                    continue
                series[key][_stamp(msg)] = _values(key, msg)
    except BagError:
        raise
    except Exception as exc:  # noqa: BLE001 - truncated or corrupt storage
        raise BagError(f"{bag}: cannot read bag ({_reason(exc)})") from None
    return _assemble(bag, series, reference)


def _values(key: str, msg) -> tuple:
    if key in ("odom", "sim/ground_truth"):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        return (p.x, p.y, yaw_of_quaternion(q.x, q.y, q.z, q.w))
    if key in ("heol/disturbance_estimate", "sim/disturbance"):
        return (msg.vector.x, msg.vector.y)
    if key == "cmd/heading":
        q = msg.quaternion
        return (yaw_of_quaternion(q.x, q.y, q.z, q.w),)
    if key == "cmd/surge_force":
        return (msg.wrench.force.x,)
    return (msg.wrench.torque.z,)


def _assemble(bag: Path, series: dict, reference: SampledReference | None) -> RunLog:
    if reference is None:
        raise BagError(f"{bag}: reference/trajectory has no message")
    source = series["sim/ground_truth"] or series["odom"]
    if not source:
        raise BagError(f"{bag}: odom has no message")
    stamps = sorted(source)
    t = np.array(stamps, dtype=np.int64)
    ts = t / 1e9  # correctly rounded: 110 s stays 110.0

    def column(key: str, i: int) -> np.ndarray:
        d = series[key]
        return np.array([d[s][i] if s in d else math.nan for s in stamps])

    position = column("odom" if not series["sim/ground_truth"] else "sim/ground_truth", 0) \
        + 1j * column("odom" if not series["sim/ground_truth"] else "sim/ground_truth", 1)
    ref = np.array([reference.sample(x)[0] for x in ts])
    psi = np.unwrap(column("sim/ground_truth" if series["sim/ground_truth"] else "odom", 2))
    return RunLog(
        t=ts, position=position, reference=ref, psi=psi,
        psi_ref=np.unwrap(np.nan_to_num(column("cmd/heading", 0))),
        tau_u=column("cmd/surge_force", 0), tau_r=column("cmd/yaw_moment", 0),
        F_hat=column("heol/disturbance_estimate", 0)
        + 1j * column("heol/disturbance_estimate", 1),
        disturbance=column("sim/disturbance", 0) + 1j * column("sim/disturbance", 1),
    )
