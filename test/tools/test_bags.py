"""Bags: what the recorder writes, and analyze / replay on any rosbag2 bag."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from heol_usv_ros.tools.bags import decode, fields_of, read_run
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline

HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]


@pytest.fixture(scope="module")
def lockstep_run(tmp_path_factory):
    """One lockstep S2 run shared by the tests of this module."""
    import os

    from conftest import fresh_domain

    out = tmp_path_factory.mktemp("bags") / "s2"
    with fresh_domain() as dom:
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                   ROS_LOG_DIR=str(out.parent / "log"))
        proc = subprocess.run(HEOL_USV + ["run", "s2_otter_circle", "--out", str(out),
                                          "--no-figures"], env=env, capture_output=True,
                              text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out


def _cli(args, **kw):
    return subprocess.run(HEOL_USV + args, capture_output=True, text=True, timeout=300, **kw)


def test_bag_opens_with_rosbags_and_mcap_and_counts_agree(lockstep_run):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader

    bag = lockstep_run / "bag"
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    declared = {t["topic_metadata"]["name"]: t["message_count"]
                for t in meta["topics_with_message_count"]}
    stamps: dict[str, list[int]] = {}
    with AnyReader([bag]) as reader:
        counted = {c.topic: 0 for c in reader.connections}
        watched = [c for c in reader.connections
                   if c.topic in ("/odom", "/cmd/yaw_moment", "/cmd/surge_force")]
        for conn, _, raw in reader.messages():
            counted[conn.topic] += 1
            if conn in watched:
                h = reader.deserialize(raw, conn.msgtype).header.stamp
                stamps.setdefault(conn.topic, []).append(h.sec * 10**9 + h.nanosec)
        odom = next(c for c in reader.connections if c.topic == "/odom")
        first = reader.deserialize(next(reader.messages(connections=[odom]))[2], odom.msgtype)
        assert first.child_frame_id == "base_link"
    assert counted == declared
    # One odometry per step of 40 s at 100 Hz; a loaded machine may make the lockstep
    # simulator send a sample again (same stamp, counted in its resent_odometry), which
    # the recorder rightly records and the guidance answers again.
    assert len(set(stamps["/odom"])) == 12001
    resent = declared["/odom"] - 12001
    assert 0 <= resent <= 10, resent
    # One command per step, plus at most the watchdog's zero once the simulator has stopped.
    for topic in ("/cmd/yaw_moment", "/cmd/surge_force"):
        assert 12001 <= len(set(stamps[topic])) <= 12002, (topic, len(set(stamps[topic])))
        assert declared[topic] <= len(set(stamps[topic])) + resent, (topic, declared[topic])
    # Type hashes as rclpy advertises them, and the publishers' QoS.
    topic_meta = {t["topic_metadata"]["name"]: t["topic_metadata"]
                  for t in meta["topics_with_message_count"]}
    assert topic_meta["/odom"]["type_description_hash"].startswith("RIHS01_")
    qos = topic_meta["/reference/trajectory"]["offered_qos_profiles"]
    assert qos and qos[0]["durability"] == "transient_local"  # as the trajectory offers it
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        n = 0
        for _schema, channel, _message, decoded in reader.iter_decoded_messages(
                topics=["/cmd/surge_force"]):
            assert channel.topic == "/cmd/surge_force" and math.isfinite(decoded.wrench.force.x)
            n += 1
    assert n == declared["/cmd/surge_force"]


def test_analyze_gives_the_run_metrics(lockstep_run, tmp_path):
    proc = _cli(["analyze", str(lockstep_run / "bag"), "--json"])
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    run = json.loads((lockstep_run / "metrics.json").read_text())
    s = load_scenario("s2_otter_circle")
    from heol_usv_ros.tools.metrics import tracking_metrics

    offline = tracking_metrics(run_offline(s), s.settle_after_s, s.name, "heol")
    assert got["scenario"] == "s2_otter_circle" and got["settle_after_s"] == 60.0
    for key in ("rms_error_m", "max_error_m", "final_error_m"):
        assert got[key] == pytest.approx(run[key], abs=1e-6)
        assert got[key] == pytest.approx(offline[key], abs=1e-6)
    for key in ("fhat_mean_last10s", "disturbance_mean_last10s"):
        np.testing.assert_allclose(got[key], offline[key], atol=1e-6)


def test_analyze_check_limits(lockstep_run, tmp_path):
    ok = tmp_path / "ok.yaml"
    ok.write_text("rms_error_m: 0.1\nmax_error_m: {max: 0.5}\n")
    bad = tmp_path / "bad.yaml"
    bad.write_text("rms_error_m: 0.01\n")
    assert _cli(["analyze", str(lockstep_run / "bag"), "--check", str(ok)]).returncode == 0
    proc = _cli(["analyze", str(lockstep_run / "bag"), "--check", str(bad)])
    assert proc.returncode == 1 and "rms_error_m" in proc.stderr
    typo = tmp_path / "typo.yaml"
    typo.write_text("rms_err: 0.1\n")
    proc = _cli(["analyze", str(lockstep_run / "bag"), "--check", str(typo)])
    assert proc.returncode == 2 and "rms_err" in proc.stderr


def test_replay_of_the_unchanged_controller_is_exact(lockstep_run, tmp_path):
    proc = _cli(["replay", str(lockstep_run / "bag"), "--json"])
    assert proc.returncode == 0, proc.stderr
    r = json.loads(proc.stdout)["/"]
    assert r["samples"] == 12001 and r["compared"] == 12001
    for key in ("tau_u", "psi_ref", "tau_r"):
        assert r["max_rel"][key] <= 1e-9, (key, r)
    # Other gains: the commands differ, and replay says by how much.
    params = yaml.safe_load((lockstep_run / "params.yaml").read_text())
    params["/**/guidance"]["ros__parameters"]["Kp"] = 2.0
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(params))
    proc = _cli(["replay", str(lockstep_run / "bag"), "--params", str(other), "--json"])
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["/"]["max_rel"]["tau_u"] > 1e-3


def test_a_bag_written_as_ros2_bag_record_would_is_analysed(tmp_path):
    # rosbags writes the bag (sqlite3 storage, no params.yaml beside it); the samples come
    # from an offline S1 run.
    from foreign_bag import write_foreign_bag

    s = load_scenario("s1_hovercraft_line")
    log = run_offline(s)
    bag = tmp_path / "foreign"
    write_foreign_bag(bag, s, log)
    proc = _cli(["analyze", str(bag), "--json", "--settle-after", "15"])
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got["max_error_m"] == pytest.approx(0.0007427, rel=1e-3)
    assert got["max_abs_tau_u"] == pytest.approx(float(np.abs(log.tau_u).max()), rel=1e-12)
    assert got["fhat_mean_last10s"] == [None, None]  # not recorded: reported as missing
    back = read_run(bag)
    np.testing.assert_allclose(back.position, log.position, atol=1e-12)


def _chunks(data: bytes) -> list[tuple[int, int]]:
    """(start, end) of every Chunk record (opcode 0x06) of an MCAP file."""
    import struct

    out, i = [], 8
    while i + 9 <= len(data) - 8:
        op, n = data[i], struct.unpack("<Q", data[i + 1:i + 9])[0]
        if op == 0x06:
            out.append((i, i + 9 + n))
        i += 9 + n
    return out


def test_the_recorder_writes_every_chunk_with_its_crc(lockstep_run):
    import struct
    from binascii import crc32

    data = next((lockstep_run / "bag").glob("*.mcap")).read_bytes()
    chunks = _chunks(data)
    assert len(chunks) > 1
    for start, _end in chunks:
        # Chunk: start, end time, uncompressed size, crc, compression, records.
        size, crc = struct.unpack("<QI", data[start + 25:start + 37])
        (n,) = struct.unpack("<I", data[start + 37:start + 41])
        compression = data[start + 41:start + 41 + n]
        assert compression == b""  # uncompressed: the CRC is over the stored records
        records = data[start + 41 + n + 8:start + 41 + n + 8 + size]
        assert crc != 0 and crc == crc32(records)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "payload", "no_metadata_no_mcap",
                                    "missing"])
def test_corrupt_bag_is_one_line_and_exit_2(lockstep_run, tmp_path, damage):
    import shutil

    bag = tmp_path / "bag"
    shutil.copytree(lockstep_run / "bag", bag)
    mcap = next(bag.glob("*.mcap"))
    if damage == "truncate":
        data = mcap.read_bytes()
        mcap.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        # Over the records after the magic (header, schemas, the first chunk's framing).
        data = bytearray(mcap.read_bytes())
        data[8: 8 + 4096] = b"\xff" * 4096
        mcap.write_bytes(bytes(data))
    elif damage == "payload":
        # Inside the messages of the middle chunk, where only its CRC can tell (rosbags'
        # own writer leaves it 0: a CI run once analysed such a bag to 1.66 m, exit 0).
        data = bytearray(mcap.read_bytes())
        start, end = _chunks(bytes(data))[len(_chunks(bytes(data))) // 2]
        middle = (start + end) // 2
        data[middle:middle + 64] = b"\xff" * 64
        mcap.write_bytes(bytes(data))
    elif damage == "no_metadata_no_mcap":
        shutil.rmtree(bag)
        bag.mkdir()
    else:
        (bag / "metadata.yaml").write_text(
            (bag / "metadata.yaml").read_text().replace("/reference/trajectory", "/ref/other"))
    proc = _cli(["analyze", str(bag)])
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = [x for x in proc.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("heol-usv: error:"), proc.stderr


def test_reference_positions_vectorized_equal_sample():
    from heol_usv_ros.control.reference import Circle, sample_reference

    ref = sample_reference(Circle(0j, 20.0, 0.1), 30.0, 0.1)
    t = np.linspace(-1, 31, 3001)
    np.testing.assert_allclose(ref.positions(t), [ref.sample(x)[0] for x in t], atol=1e-12)


def test_cdr_fast_path_equals_deserialization():
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    T = ts.types
    rng = np.random.default_rng(5)
    G = "geometry_msgs/msg/"
    mixed: dict[str, list] = {}
    for frame in ("", "o", "odom", "a_much_longer_frame_name", "x" * 7):
        for child in ("", "b", "base_link"):
            v = rng.normal(size=20)
            psi = float(rng.uniform(-3, 3))
            hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](
                sec=int(rng.integers(0, 2**31)), nanosec=int(rng.integers(0, 10**9))),
                frame_id=frame)
            vec = lambda a, b, c: T[G + "Vector3"](x=float(a), y=float(b), z=float(c))  # noqa
            q = T[G + "Quaternion"](x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2))
            msgs = [
                T["nav_msgs/msg/Odometry"](
                    header=hdr, child_frame_id=child,
                    pose=T[G + "PoseWithCovariance"](pose=T[G + "Pose"](
                        position=T[G + "Point"](x=v[0], y=v[1], z=v[2]), orientation=q),
                        covariance=rng.normal(size=36)),
                    twist=T[G + "TwistWithCovariance"](twist=T[G + "Twist"](
                        linear=vec(*v[3:6]), angular=vec(*v[6:9])),
                        covariance=rng.normal(size=36))),
                T[G + "Vector3Stamped"](header=hdr, vector=vec(*v[9:12])),
                T[G + "QuaternionStamped"](header=hdr, quaternion=q),
                T[G + "WrenchStamped"](header=hdr, wrench=T[G + "Wrench"](
                    force=vec(*v[12:15]), torque=vec(*v[15:18]))),
            ]
            for m in msgs:
                raw = ts.serialize_cdr(m, m.__msgtype__)
                got = decode(m.__msgtype__, [raw])
                stamp, values = fields_of(m)
                assert got.stamps.tolist() == [stamp]
                assert got.values[0].tolist() == list(values)
                mixed.setdefault(m.__msgtype__, []).append((raw, stamp, values))
    # Several frame-id lengths on one topic: grouped by layout, order kept.
    for msgtype, items in mixed.items():
        got = decode(msgtype, [raw for raw, _, _ in items])
        assert got.stamps.tolist() == [s for _, s, _ in items]
        np.testing.assert_array_equal(got.values, np.array([v for _, _, v in items]))


def _odom_publisher_script(count: int, rate: float, hold: float) -> str:
    return f"""
import time, rclpy
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile, ReliabilityPolicy
rclpy.init()
n = rclpy.create_node('odom_source')
pub = n.create_publisher(Odometry, 'odom', QoSProfile(depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE))
t0 = time.monotonic()
while n.count_subscribers('odom') < 1 and time.monotonic() - t0 < 30:
    time.sleep(0.05)
time.sleep(0.5)
for k in range({count}):
    m = Odometry()
    m.header.stamp.sec = k
    pub.publish(m)
    time.sleep({1.0 / rate})
print('sent', {count}, flush=True)
time.sleep({hold})
for k in range({count}, {count} + 100000):
    m = Odometry()
    m.header.stamp.sec = k
    pub.publish(m)
    time.sleep({1.0 / rate})
"""


def _bag_counts(path: Path) -> tuple[int, int]:
    """(messages in metadata.yaml, messages in the files) over all parts."""
    from rosbags.highlevel import AnyReader

    from heol_usv_ros.tools.bags import bag_parts

    parts = bag_parts(path)
    declared = sum(yaml.safe_load((p / "metadata.yaml").read_text())
                   ["rosbag2_bagfile_information"]["message_count"] for p in parts)
    with AnyReader(parts) as r:
        stamps = [r.deserialize(raw, c.msgtype).header.stamp.sec for c, _, raw in r.messages()]
    assert stamps == list(range(len(stamps)))  # in order, none lost
    return declared, len(stamps)


@pytest.mark.parametrize("split", [0.0, 0.5])
def test_sigterm_to_the_recorder_keeps_every_message_it_received(ros_env, installed, tmp_path,
                                                                 split):
    bag = tmp_path / "rec"
    src = subprocess.Popen([sys.executable, "-c", _odom_publisher_script(300, 200.0, 0.5)],
                           env=ros_env, stdout=subprocess.PIPE, text=True)
    rec = subprocess.Popen([str(installed("recorder")), "--ros-args", "-p", "topics:=['odom']",
                            "-p", f"output:={bag}", "-p", f"split_duration_s:={split}"],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    try:
        assert src.stdout.readline().startswith("sent")
        time.sleep(1.0)  # mid-stream: the source goes on publishing
        rec.send_signal(signal.SIGTERM)
        out, _ = rec.communicate(timeout=30)
    finally:
        src.kill()
        src.wait()
    assert rec.returncode == 0, out
    received = int(out.split("closed")[1].split(":")[1].split("messages")[0])
    declared, in_files = _bag_counts(bag)
    assert declared == in_files == received >= 300
    if split:
        assert len(list(bag.iterdir())) >= 2  # several complete bags


def test_sigkill_loses_at_most_the_last_second_and_analyze_rebuilds_the_bag(
        ros_env, installed, tmp_path):
    # A power cut or the OOM killer: no metadata.yaml, an MCAP without its summary. The
    # recorder flushes each second; the tools rebuild the bag (as ros2 bag reindex).
    bag = tmp_path / "rec"
    src = subprocess.Popen([sys.executable, "-c", _odom_publisher_script(400, 200.0, 0.0)],
                           env=ros_env, stdout=subprocess.PIPE, text=True)
    rec = subprocess.Popen([str(installed("recorder")), "--ros-args", "-p", "topics:=['odom']",
                            "-p", f"output:={bag}"],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert src.stdout.readline().startswith("sent")
        time.sleep(1.5)  # the first 400 were received over a second before the kill
        rec.send_signal(signal.SIGKILL)
        rec.wait(timeout=10)
    finally:
        src.kill()
        src.wait()
    assert not (bag / "metadata.yaml").exists()
    from heol_usv_ros.tools.bags import bag_parts

    assert bag_parts(bag) == [bag] and (bag / "metadata.yaml").exists()
    declared, in_files = _bag_counts(bag)
    assert declared == in_files >= 400
    assert list(bag.glob("*.mcap.truncated"))  # the file as found is kept


def test_sigkill_loses_at_most_the_open_split(ros_env, installed, tmp_path):
    bag = tmp_path / "rec"
    src = subprocess.Popen([sys.executable, "-c", _odom_publisher_script(400, 200.0, 0.0)],
                           env=ros_env, stdout=subprocess.PIPE, text=True)
    rec = subprocess.Popen([str(installed("recorder")), "--ros-args", "-p", "topics:=['odom']",
                            "-p", f"output:={bag}", "-p", "split_duration_s:=0.5"],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert src.stdout.readline().startswith("sent")
        rec.send_signal(signal.SIGKILL)
        rec.wait(timeout=10)
    finally:
        src.kill()
        src.wait()
    declared, in_files = _bag_counts(bag)  # the closed splits are complete bags
    assert declared == in_files >= 200


def test_the_recorder_reads_a_header_stamp_off_raw_cdr():
    """What the recorder reports as written (recorded_until) is the stamp in the raw bytes."""
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message

    from heol_usv_ros.nodes.recorder import stamp_of

    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 123, 456_789
    msg.header.frame_id = "odom"
    assert stamp_of(serialize_message(msg)) == 123_000_456_789
    msg.header.stamp.sec = -2  # builtin_interfaces/Time.sec is signed
    assert stamp_of(serialize_message(msg)) == -2 * 10**9 + 456_789
    assert stamp_of(b"\x00\x01\x00\x00") is None


def test_each_sample_is_scored_against_the_reference_in_force_then():
    # Two missions: the second replaces the first from its start (a bag of two missions
    # scored against the last reference alone read 17.5 m RMS).
    from heol_usv_ros.control.reference import SampledReference
    from heol_usv_ros.tools.bags import reference_in_force

    first = SampledReference(0.0, [0.0, 10.0, 20.0], [0j, 10 + 0j, 20 + 0j], [1 + 0j] * 3,
                             [0j] * 3)
    second = SampledReference(12.0, [0.0, 10.0], [50j, 50j + 10], [1 + 0j] * 2, [0j] * 2)
    t = np.array([0.0, 5.0, 11.9, 12.0, 17.0, 30.0])
    z = reference_in_force([first, second], t)
    assert np.allclose(z, [0, 5, 11.9, 50j, 50j + 5, 50j + 10])
