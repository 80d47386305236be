"""Read a run back from a rosbag2 bag (any recorder) without a ROS runtime.

Needs, per vessel namespace, `odom` and `reference/trajectory`; uses `sim/ground_truth`
(preferred for the position), `heol/disturbance_estimate`, `sim/disturbance`,
`cmd/heading`, `cmd/surge_force`, `cmd/yaw_moment` when present (NaN otherwise).
Samples are aligned on header stamps (commands carry the stamp of their odometry).

The fixed-layout messages are decoded straight from their CDR bytes with numpy (`decode`),
a whole topic at once, instead of one deserialization per message.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from struct import error as struct_error
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from heol_usv_ros.contract import topics
from heol_usv_ros.contract.cdr import block_floats, block_layout
from heol_usv_ros.contract.fleet import topic_in
from heol_usv_ros.contract.messages import odometry_state, stamp_to_ns, yaw_of_quaternion
from heol_usv_ros.control.reference import SampledReference
from heol_usv_ros.errors import BagError
from heol_usv_ros.tools.metrics import RunLog

TOPICS = tuple(t.name for t in topics.ANALYSED)
_TYPES = {t.name: t.type for t in topics.ANALYSED}


@dataclass
class Series:
    """Samples of one topic: header stamps [ns] (recorded order) and one row per sample."""

    stamps: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    values: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __len__(self) -> int:
        return int(self.stamps.size)

    def at(self, stamps: np.ndarray, column: int) -> np.ndarray:
        """values[:, column] at the given stamps, NaN where this topic has no sample.

        Of several samples with one stamp the first counts: it is the one computed from
        that odometry (later ones are lockstep re-sends or a watchdog's zero command
        stamped with the last odometry).
        """
        out = np.full(stamps.size, np.nan)
        if not len(self):
            return out
        uniq, first = np.unique(self.stamps, return_index=True)
        idx = np.searchsorted(uniq, stamps)
        idx_c = np.minimum(idx, uniq.size - 1)
        hit = uniq[idx_c] == stamps
        out[hit] = self.values[first[idx_c[hit]], column]
        return out


@dataclass
class BagSamples:
    """One vessel's topics. odom: (x, y, ψ, u, v, r) in recorded order, repeats included, as
    the guidance received them; truth: (x, y, ψ, u, v, r); fhat, disturbance: (x, y);
    heading: (ψ*,); surge, yaw, applied (what the simulator applied): (force.x, torque.z);
    references: every one recorded, in order (a mission, re-tasks, re-plans); reference:
    the last one."""

    odom: Series = field(default_factory=Series)
    truth: Series = field(default_factory=Series)
    fhat: Series = field(default_factory=Series)
    disturbance: Series = field(default_factory=Series)
    heading: Series = field(default_factory=Series)
    surge: Series = field(default_factory=Series)
    yaw: Series = field(default_factory=Series)
    applied: Series = field(default_factory=Series)
    reference: SampledReference | None = None
    references: list[SampledReference] = field(default_factory=list)
    messages: int = 0


def _decode_block(msgtype: str, raws: list, arr: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and fields of messages that share one byte layout (`cdr.block_floats`), the
    orientations as yaw."""
    stamps, cols = block_floats(msgtype, raws, arr)
    if msgtype == "nav_msgs/msg/Odometry":
        x, y, qx, qy, qz, qw, u, v, r = cols
        cols = [x, y, yaw_of_quaternion(qx, qy, qz, qw), u, v, r]
    elif msgtype == "geometry_msgs/msg/QuaternionStamped":
        cols = [yaw_of_quaternion(*cols)]
    return stamps, np.column_stack(cols)


def decode(msgtype: str, raws: list) -> Series:
    """A Series from raw CDR messages of one topic, in their order.

    Messages are grouped by byte layout (frame ids of one length give one group, the usual
    case) and each group is decoded with numpy. ValueError for bytes that are not such a
    message.
    """
    if not raws:
        return Series()
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=len(raws))
    first = block_layout(msgtype, raws[0])
    if first is not None and np.all(lengths == lengths[0]):
        arr = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), -1)
        same = all(np.all(arr[:, p:p + 4] == arr[0, p:p + 4]) for p in first[:-1])
        if same and np.all(arr[:, 1] == 1):
            return Series(*_decode_block(msgtype, raws, arr))
    groups: dict[tuple, list[int]] = {}
    for i, raw in enumerate(raws):
        key = block_layout(msgtype, raw)
        if key is None:
            raise ValueError(f"a {msgtype} message is not little-endian CDR")
        groups.setdefault((len(raw), *key), []).append(i)
    stamps = np.empty(len(raws), dtype=np.int64)
    values = None
    for idx in groups.values():
        s, v = _decode_block(msgtype, [raws[i] for i in idx])
        if values is None:
            values = np.empty((len(raws), v.shape[1]))
        stamps[idx], values[idx] = s, v
    return Series(stamps, values)


def fields_of(msg) -> tuple[int, tuple]:
    """(stamp ns, fields) from a deserialized message, as `decode` gives them."""
    msgtype = msg.__msgtype__
    stamp = stamp_to_ns(msg.header.stamp)
    if msgtype == "nav_msgs/msg/Odometry":
        return stamp, odometry_state(msg)
    if msgtype == "geometry_msgs/msg/Vector3Stamped":
        return stamp, (msg.vector.x, msg.vector.y)
    if msgtype == "geometry_msgs/msg/QuaternionStamped":
        q = msg.quaternion
        return stamp, (float(yaw_of_quaternion(q.x, q.y, q.z, q.w)),)
    return stamp, (msg.wrench.force.x, msg.wrench.torque.z)


# -- reading ----------------------------------------------------------------------------
def _reason(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def reindex(bag: Path, mcap_file: Path) -> int:
    """Rebuild a bag whose recorder died before closing it (SIGKILL, power cut): the
    messages of the MCAP up to its last complete chunk are written as a complete bag in
    place (metadata.yaml and a closed MCAP), as `ros2 bag reindex` would; the truncated
    file is kept beside it as `<name>.truncated`. Returns the number of messages kept."""
    import shutil

    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader
    from rosbags.rosbag2 import StoragePlugin, Writer

    typestore = get_typestore(Stores.ROS2_JAZZY)
    # The writer names its MCAP after its folder: the metadata then names the file as the
    # bag has it.
    scratch = bag / ".reindex"
    if scratch.exists():
        shutil.rmtree(scratch)
    scratch.mkdir()
    tmp = scratch / mcap_file.stem
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    writer = Writer(tmp, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conns: dict[int, Any] = {}
    count = 0
    try:
        with mcap_file.open("rb") as f:
            try:
                for record in StreamReader(f).records:
                    if isinstance(record, Schema):
                        schemas[record.id] = record.name
                    elif isinstance(record, Channel):
                        channels[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                    elif isinstance(record, Message) and record.channel_id in channels:
                        conn = conns.get(record.channel_id)
                        if conn is None:
                            topic, msgtype = channels[record.channel_id]
                            conn = conns[record.channel_id] = writer.add_connection(
                                topic, msgtype, typestore=typestore)
                        writer.write(conn, record.log_time, record.data)
                        count += 1
            except (McapError, EOFError, ValueError, struct_error):
                pass  # the end of what the killed recorder wrote
    finally:
        writer.close()
    mcap_file.rename(mcap_file.with_name(mcap_file.name + ".truncated"))
    (tmp / mcap_file.name).rename(mcap_file)
    (tmp / "metadata.yaml").rename(bag / "metadata.yaml")
    shutil.rmtree(scratch)
    return count


def _rebuilt_if_killed(bag: Path) -> None:
    """A bag folder with an MCAP and no metadata.yaml: `reindex` it, and say so."""
    files = sorted(bag.glob("*.mcap"))
    if len(files) != 1:
        return
    try:
        n = reindex(bag, files[0])
    except OSError as exc:
        raise BagError(f"{bag}: no metadata.yaml, and it cannot be rebuilt here "
                       f"({exc.strerror})") from None
    print(f"heol-usv: {bag}: no metadata.yaml (the recorder did not close the bag): rebuilt "
          f"from {files[0].name}, {n} messages kept; the file as found is "
          f"{files[0].name}.truncated", file=sys.stderr)


def bag_parts(bag: Path) -> list[Path]:
    """The bag itself, or the complete split bags inside it (the recorder's
    `split_duration_s`), in order. A bag its recorder never closed is rebuilt first."""
    bag = Path(bag)
    if not bag.exists():
        raise BagError(f"{bag}: no such bag")
    if bag.is_dir() and not (bag / "metadata.yaml").exists():
        _rebuilt_if_killed(bag)
    if bag.is_dir() and not (bag / "metadata.yaml").exists():
        for split in bag.iterdir():  # the split open when the recorder died
            if split.is_dir() and not (split / "metadata.yaml").exists():
                _rebuilt_if_killed(split)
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


def read_samples(bag: Path, namespace: str = "", progress: bool | None = None,
                 odometry: bool = True) -> BagSamples:
    """Everything one vessel's topics hold; BagError (one line) if the bag is unusable.
    `odometry=False` skips `odom` when `sim/ground_truth` gives the positions."""
    bag = Path(bag)
    want = {topic_in(namespace, k): k for k in TOPICS}
    out = BagSamples()
    reader = _open(bag)
    try:
        conns = [c for c in reader.connections if c.topic in want]
        have = {want[c.topic] for c in conns}
        for key in ("odom", "reference/trajectory"):
            if key not in have:
                raise BagError(f"{bag}: needed topic {topic_in(namespace, key)} is not in "
                               "the bag")
        for c in conns:
            if c.msgtype != _TYPES[want[c.topic]]:
                raise BagError(f"{bag}: {c.topic} is {c.msgtype}, expected "
                               f"{_TYPES[want[c.topic]]}")
        if not odometry and "sim/ground_truth" in have:
            conns = [c for c in conns if want[c.topic] != "odom"]
        raws: dict[str, list] = {want[c.topic]: [] for c in conns}
        total = sum(c.msgcount for c in conns)
        tick = _progress(bag, total, progress)
        n = 0
        for conn, _t, raw in reader.messages(connections=conns):
            key = want[conn.topic]
            if key == "reference/trajectory":
                out.reference = SampledReference.from_msg(reader.deserialize(raw, conn.msgtype))
                out.references.append(out.reference)
            else:
                raws[key].append(raw)
            n += 1
            if n & 0xFFFF == 0:
                tick(n)
        tick(n, done=True)
        out.messages = n
        attr = {"odom": "odom", "sim/ground_truth": "truth", "heol/disturbance_estimate":
                "fhat", "sim/disturbance": "disturbance", "cmd/heading": "heading",
                "cmd/surge_force": "surge", "cmd/yaw_moment": "yaw",
                "sim/applied_wrench": "applied"}
        for key, items in raws.items():
            if key in attr:
                setattr(out, attr[key], decode(_TYPES[key], items))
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
    state = {"n": 0}

    def tick(n: int, done: bool = False) -> None:
        bar.update(n - state["n"])
        state["n"] = n
        if done:
            bar.close()

    return tick


def read_run(bag: Path, namespace: str = "", progress: bool | None = None) -> RunLog:
    """The RunLog of one vessel of the bag; BagError with one line if it cannot be built."""
    return run_log(read_samples(bag, namespace, progress, odometry=False), bag)


def unwrap_gappy(angle: np.ndarray) -> np.ndarray:
    """np.unwrap over the finite samples only; NaN (no message at that stamp) stays NaN."""
    out = np.full(angle.shape, np.nan)
    ok = np.isfinite(angle)
    out[ok] = np.unwrap(angle[ok])
    return out


def reference_in_force(refs: list[SampledReference], t: np.ndarray) -> np.ndarray:
    """ζ*(t) [m] from the reference the guidance held at each time: the last one recorded
    that starts at or before it (a mission replaces the one before it from its start; a
    run scored against its last reference alone read 17.5 m RMS for two missions)."""
    out = refs[0].positions(t)
    for ref in refs[1:]:
        after = t >= ref.times[0]
        out[after] = ref.positions(t[after])
    return out


def run_log(s: BagSamples, bag: Path | str = "bag") -> RunLog:
    if s.reference is None:
        raise BagError(f"{bag}: reference/trajectory has no message")
    pose = s.truth if len(s.truth) else s.odom
    if not len(pose):
        raise BagError(f"{bag}: odom has no message")
    stamps = np.unique(pose.stamps)
    ts = stamps / 1e9  # correctly rounded: 110 s stays 110.0
    return RunLog(
        t=ts, position=pose.at(stamps, 0) + 1j * pose.at(stamps, 1),
        reference=reference_in_force(s.references or [s.reference], ts),
        psi=unwrap_gappy(pose.at(stamps, 2)),
        psi_ref=unwrap_gappy(s.heading.at(stamps, 0)),
        tau_u=s.surge.at(stamps, 0), tau_r=s.yaw.at(stamps, 1),
        F_hat=s.fhat.at(stamps, 0) + 1j * s.fhat.at(stamps, 1),
        disturbance=s.disturbance.at(stamps, 0) + 1j * s.disturbance.at(stamps, 1),
    )
