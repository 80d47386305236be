"""`recorder` node: records topics into a rosbag2 bag (MCAP storage, metadata version 9).

Raw CDR as received (no re-serialization), with the Jazzy type hashes and the QoS the
publishers offer. Log time is the receive time on the node's clock (simulated time with
`use_sim_time`). Ctrl-C or SIGTERM closes the bag completely; with `split_duration_s` the
bag is cut into complete bags `<output>/<name>_<i>/`. The file is flushed every second, so
a SIGKILL loses at most the last second; `heol-usv analyze` and `replay` rebuild such a bag.
On Ctrl-C or SIGTERM what has arrived is written before the bag closes. It reports how far
the bag has got (`/recorder/recorded_until`), so that a lockstep simulator does not run
ahead of it further than its queues hold.
"""

from __future__ import annotations

import datetime
import struct
import time
from binascii import crc32
from pathlib import Path

from builtin_interfaces.msg import Time
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.runtime import NODE_OPTIONS, declare_all, run_node, running
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.RECORDER
FLUSH_PERIOD_S = 1.0  # [s] at most this much of a run is lost to a SIGKILL


#: Offset of a Chunk record's uncompressed_crc from the record's start (MCAP: opcode 1 B,
#: length 8 B, message_start_time, message_end_time, uncompressed_size 8 B each).
CHUNK_CRC_OFFSET = 1 + 8 + 3 * 8


def checksum_chunks(storage) -> None:
    """Make rosbags' MCAP writer (`storage`, its McapWriter) give every chunk its CRC-32.

    rosbags writes `uncompressed_crc` 0 ("not computed"), so damage inside a chunk's
    messages decodes as other numbers; with the CRC, rosbags' and mcap's readers refuse
    the chunk. Each chunk is closed by the writer as before, then its CRC field is filled
    in place (the file is written sequentially; the field lies behind the write position).
    """
    close_chunk = storage.close_chunk

    def close_chunk_with_crc() -> None:
        crc = crc32(storage.chunk.bio.getbuffer())
        start = storage.bio.tell()
        close_chunk()
        end = storage.bio.tell()
        storage.bio.seek(start + CHUNK_CRC_OFFSET)
        storage.bio.write(struct.pack("<I", crc))
        storage.bio.seek(end)

    storage.close_chunk = close_chunk_with_crc


#: Samples a recorded stream may queue while this node is busy: samples beyond it are
#: replaced in the reader's history, unseen and unreported (a lockstep S4 run on two loaded
#: cores lost 120 ground-truth samples at 1000). 10 000 is 16 s of lockstep at 600 Hz.
READER_DEPTH = 10_000
PROGRESS_PERIOD_S = 0.05  # [s] wall clock, between two /recorder/recorded_until
SILENT_NS = 5_000_000_000  # [ns] of stamps: see _publish_progress
DRAIN_S = 5.0  # [s] at most spent writing what has arrived, once asked to stop


def stamp_of(data: bytes) -> int | None:
    """The header stamp [ns] of a raw CDR message whose first field is a std_msgs/Header
    (4-byte encapsulation, then sec int32 and nanosec uint32), or None if it is too short."""
    if len(data) < 12:
        return None
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def _qos_time(duration) -> QosTime:
    ns = duration.nanoseconds
    return QosTime(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def bag_qos(profile) -> Qos:
    """rosbags' Qos from an rclpy QoSProfile (rmw enum values are the same)."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


class RecorderNode(Node):
    def __init__(self) -> None:
        super().__init__("recorder", **NODE_OPTIONS)
        v = declare_all(self, PARAMS)
        out = v["output"] or datetime.datetime.now().strftime("heol_%Y%m%d_%H%M%S")
        self.output = Path(out)
        if self.output.exists():
            raise ConfigError(f"{self.get_fully_qualified_name()}: output: {self.output} "
                              "already exists")
        self.split_ns = round(v["split_duration_s"] * 1e9)
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.counts: dict[str, int] = {}
        self.written = 0  # messages written, every topic
        self._types: dict[str, str] = {}
        self._writer: Writer | None = None
        self._conns: dict[str, object] = {}
        self._split = 0
        self._split_start: int | None = None
        self._subscribed: set[str] = set()
        self._pending: list[str] = []
        self._paced: set[str] = set()
        self._newest: dict[str, int] = {}
        for name in v["topics"]:
            resolved = self.resolve_topic_name(name)
            table = topics.BY_NAME.get(name) or topics.BY_NAME.get(resolved)
            if table is None:
                base = resolved.rsplit("/", 2)
                table = topics.BY_NAME.get("/".join(base[-2:])) or topics.BY_NAME.get(base[-1])
            if table is not None:
                self._subscribe(resolved, table.type, table.latched)
                if table in topics.PACED:
                    self._paced.add(resolved)
            else:
                self._pending.append(resolved)
        # Wall-clock timers: with use_sim_time, ROS-time timers wait for /clock.
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self._pending:
            self.create_timer(0.2, self._discover, clock=steady)
        self._ready_topics = [self.resolve_topic_name(t) for t in v["ready_topics"] if t]
        self._ready_file = v["ready_file"]
        # The "discovered" line is what the launch file waits for; the file, `heol-usv run`.
        if self._ready_topics:
            self._ready_timer = self.create_timer(0.05, self._check_ready, clock=steady)
        self._open()
        self.create_timer(FLUSH_PERIOD_S, self._flush, clock=steady)
        self.pub_progress = self.create_publisher(Time, topics.RECORDED.name, 10)
        self._progress = Time()
        self.create_timer(PROGRESS_PERIOD_S, self._publish_progress, clock=steady)
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        self.get_logger().info(f"recording {len(self._subscribed)} topic(s) into {self.output}"
                               + (f"; waiting to discover {self._pending}" if self._pending
                                  else ""))

    def _status(self) -> Status:
        silent = [t for t, n in self.counts.items() if n == 0]
        values = {"messages": str(self.written), "topics": str(len(self.counts)),
                  "topics_without_messages": str(len(silent)), "split": str(self._split),
                  "output": str(self.output)}
        if self._writer is None:
            return ERROR, "bag closed: not recording", values
        if self._pending:
            return WARN, f"waiting to discover {', '.join(self._pending)}", values
        return OK, f"recording {len(self.counts)} topic(s)", values

    # -- subscriptions ----------------------------------------------------------------
    def _subscribe(self, topic: str, msgtype: str, latched: bool) -> None:
        if msgtype not in self.typestore.types:
            self.get_logger().error(f"{topic}: type {msgtype} unknown to the Jazzy typestore; "
                                    "not recorded")
            return
        module, _, name = msgtype.partition("/msg/")
        cls = getattr(__import__(f"{module}.msg", fromlist=[name]), name)
        if topic == topics.CLOCK.name or topic.endswith("/clock"):
            qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        elif latched:
            qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        else:
            qos = QoSProfile(depth=READER_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        self._types[topic] = msgtype
        self.counts[topic] = 0
        self._subscribed.add(topic)
        self.create_subscription(cls, topic, lambda data, t=topic: self._on_message(t, data),
                                 qos, raw=True)

    def _discover(self) -> None:
        if not self._pending:
            return
        known = dict(self.get_topic_names_and_types())
        for topic in list(self._pending):
            if topic in known and known[topic]:
                self._pending.remove(topic)
                self._subscribe(topic, known[topic][0], latched=False)
                self.get_logger().info(f"discovered {topic} ({known[topic][0]})")

    def _check_ready(self) -> None:
        missing = [t for t in self._ready_topics if self.count_publishers(t) < 1]
        if missing:
            return
        if self._ready_file:
            Path(self._ready_file).touch()
        self._ready_timer.cancel()
        self.get_logger().info(f"publishers of {len(self._ready_topics)} topic(s) discovered")

    # -- writing ------------------------------------------------------------------------
    def _bag_path(self) -> Path:
        if not self.split_ns:
            return self.output
        return self.output / f"{self.output.name}_{self._split}"

    def _open(self) -> None:
        path = self._bag_path()
        path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = Writer(path, version=Writer.VERSION_LATEST,
                              storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        checksum_chunks(self._writer.storage)
        self._conns = {}

    def _connection(self, topic: str):
        conn = self._conns.get(topic)
        if conn is None:
            offered = [bag_qos(i.qos_profile) for i in self.get_publishers_info_by_topic(topic)]
            conn = self._writer.add_connection(topic, self._types[topic],
                                               typestore=self.typestore,
                                               offered_qos_profiles=offered)
            self._conns[topic] = conn
        return conn

    def _on_message(self, topic: str, data: bytes) -> None:
        if self._writer is None:
            return
        now = self.get_clock().now().nanoseconds
        if self.split_ns:
            if self._split_start is None:
                self._split_start = now
            elif now - self._split_start >= self.split_ns:
                self._writer.close()
                self._split += 1
                self._split_start = now
                self._open()
        self._writer.write(self._connection(topic), now, data)
        self.counts[topic] += 1
        self.written += 1
        if topic in self._paced:
            ns = stamp_of(data)
            if ns is not None and ns > self._newest.get(topic, -1):
                self._newest[topic] = ns

    def _publish_progress(self) -> None:
        """The oldest newest stamp over the paced topics that have had a message, leaving
        out a topic more than SILENT_S behind the newest: its publisher has stopped (a dead
        guidance), this node's queues are taken in turn and do not lag that far apart."""
        if not self._newest:
            return
        top = max(self._newest.values())
        ns = min(t for t in self._newest.values() if t >= top - SILENT_NS)
        self._progress.sec, self._progress.nanosec = divmod(ns, 1_000_000_000)
        self.pub_progress.publish(self._progress)

    def main_loop(self, executor) -> int:
        """Spin until asked to stop, then write what has already arrived (bounded): the
        publishers may be gone by then, their samples in this node's queues are not."""
        while running():
            executor.spin_once(timeout_sec=0.1)
        before = self.written
        deadline = time.monotonic() + DRAIN_S
        idle = 0  # spins in a row that wrote nothing: the queues are empty
        while time.monotonic() < deadline and idle < 5:
            seen = self.written
            executor.spin_once(timeout_sec=0.02)
            idle = idle + 1 if self.written == seen else 0
        drained = self.written - before
        if drained:
            print(f"[recorder] wrote {drained} message(s) that had arrived before the stop",
                  flush=True)
        return 0

    def _flush(self) -> None:
        """Write what is buffered to the file: rosbags' MCAP writer keeps up to 1 MiB of
        messages in its open chunk (seconds of a run); closed and flushed each second, a
        SIGKILL loses at most that second, and `heol-usv analyze` rebuilds the rest
        (`tools.bags.reindex`). Uses the writer's storage (rosbags 0.11's McapWriter)."""
        storage = None if self._writer is None else self._writer.storage
        if storage is None:
            return
        if storage.chunk.msgs:  # messages in the open chunk
            storage.close_chunk()
        storage.bio.flush()

    def close(self) -> None:
        """Close the bag (metadata.yaml written); safe to call twice."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
            print(f"[recorder] closed {self.output}: {self.written} messages", flush=True)


def main(args: list[str] | None = None) -> int:
    return run_node(RecorderNode, args, loop=RecorderNode.main_loop, close=RecorderNode.close)


if __name__ == "__main__":
    raise SystemExit(main())
