"""The codec's two readers agree (issue 37, item 2: one CDR codec): many messages of one
layout read at once with numpy (`block_floats`, what the bags use) give the fields the
per-message reader (`decoder`, what the nodes use) gives, for messages of every frame-id
length (each CDR alignment), built by the codec's own writers. ROS-free."""

from __future__ import annotations

import random

import numpy as np
import pytest

from heol_usv_ros.contract import cdr


def _fields_per_message(msgtype: str, raw: bytes) -> tuple[int, list[float]]:
    msg = cdr.decoder(msgtype, lambda b: None)(raw)
    stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    if msgtype == "nav_msgs/msg/Odometry":
        p, q, t = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
        return stamp, [p.x, p.y, q.x, q.y, q.z, q.w, t.linear.x, t.linear.y, t.angular.z]
    if msgtype == "geometry_msgs/msg/QuaternionStamped":
        q = msg.quaternion
        return stamp, [q.x, q.y, q.z, q.w]
    w = msg.wrench
    return stamp, [w.force.x, w.torque.z]


def _message(msgtype: str, rng: random.Random, frame: str, child: str) -> bytes:
    ns = rng.randrange(0, 2**31) * 1_000_000_000 + rng.randrange(0, 10**9)
    v = [rng.uniform(-1e3, 1e3) for _ in range(13)]
    if msgtype == "nav_msgs/msg/Odometry":
        return cdr.odometry(ns, frame, child, tuple(v[:3]), tuple(v[3:7]), tuple(v[7:10]),
                            tuple(v[10:13]))
    if msgtype == "geometry_msgs/msg/QuaternionStamped":
        return cdr.quaternion_stamped(ns, frame, tuple(v[:4]))
    return cdr.wrench_stamped(ns, frame, tuple(v[:3]), tuple(v[3:6]))


@pytest.mark.parametrize("msgtype", ["nav_msgs/msg/Odometry",
                                     "geometry_msgs/msg/QuaternionStamped",
                                     "geometry_msgs/msg/WrenchStamped"])
@pytest.mark.parametrize("frame_len", range(0, 9))
def test_block_reading_gives_what_the_per_message_reader_gives(msgtype, frame_len):
    rng = random.Random(frame_len)
    for child_len in range(0, 9):
        frame, child = "f" * frame_len, "c" * child_len
        raws = [_message(msgtype, rng, frame, child) for _ in range(20)]
        assert cdr.block_layout(msgtype, raws[0]) == cdr.block_layout(msgtype, raws[-1])
        stamps, cols = cdr.block_floats(msgtype, raws)
        for k, raw in enumerate(raws):
            stamp, fields = _fields_per_message(msgtype, raw)
            assert stamps[k] == stamp
            assert [c[k] for c in cols] == fields  # bit for bit
        if msgtype != "nav_msgs/msg/Odometry":
            break  # only Odometry has a child frame id


def test_not_little_endian_cdr_has_no_block_layout():
    raw = cdr.wrench_stamped(1, "odom", (1.0, 2.0, 3.0), (4.0, 5.0, 6.0))
    assert cdr.block_layout("geometry_msgs/msg/WrenchStamped", raw[:10]) is None
    big = b"\x00\x00" + raw[2:]  # encapsulation 0x0000: big-endian CDR
    assert cdr.block_layout("geometry_msgs/msg/WrenchStamped", big) is None
    assert np.frombuffer(raw, np.uint8)[1] == 1
