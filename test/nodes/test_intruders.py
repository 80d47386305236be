"""A second writer on a command topic is dropped from its first message (issue 22, item 4):
rclpy's MessageInfo numbers each writer's messages from 1, so a message not after the
commanding writer's, while that one is alive, is another writer's. In-process (the
allocator's callbacks fed with the message info rclpy hands them), then with real
publishers."""

from __future__ import annotations

import time

from published import decoded
from test_frozen_stamps import _spin_for, rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.nodes.diagnostics import ERROR, OK


def _allocator():
    from heol_usv_ros.nodes.allocator import AllocatorNode

    node = AllocatorNode()
    left = []
    node.pub_left.publish = decoded(node.pub_left, lambda m: left.append(m.data))
    node.pub_right.publish = decoded(node.pub_right, lambda m: None)
    node.authority.allowed = lambda topic: True  # the graph check aside
    return node, left


def _command(node, k: int, surge: float, seq: int, ns: int | None = None) -> None:
    from geometry_msgs.msg import WrenchStamped

    msg = WrenchStamped()
    # Stamped now, as the commands answering fresh odometry are (k keeps them increasing).
    ns = node.get_clock().now().nanoseconds + k if ns is None else ns
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    info = {"publication_sequence_number": seq}
    node._on_command("surge", msg, surge, info)
    node._on_command("yaw", msg, 0.0, info)


def test_a_second_writer_is_dropped_from_its_first_message(rclpy_args):  # noqa: F811
    rclpy_args()
    node, left = _allocator()
    try:
        for k in range(1, 21):
            _command(node, k, 40.0, seq=k)  # the guidance (and autopilot): 1 .. 20
        trusted = left[-1]
        # An intruder's writer starts at 1: 300 N from it never reaches a propeller.
        for j in range(1, 11):
            _command(node, 20 + j, 300.0, seq=j)
        assert left[-1] == trusted and len(left) == 20
        level, message, _ = node._status()
        assert level == ERROR and "second writer dropped (sequence 10 after 20" in message
        _command(node, 31, 40.0, seq=21)  # the commanding writer goes on
        assert len(left) == 21
    finally:
        node.destroy_node()


def test_a_restarted_writer_is_taken_once_its_predecessor_is_silent(rclpy_args):  # noqa: F811
    rclpy_args()
    node, left = _allocator()
    try:
        for k in range(1, 11):
            _command(node, k, 40.0, seq=k)
        time.sleep(1.1 * node.authority.silence_s)  # the old guidance died
        _command(node, 11, 50.0, seq=1)  # its restart numbers from 1
        assert len(left) == 11 and left[-1] != left[-2]
        time.sleep(node.authority.REPORT_S)
        assert node._status()[0] == OK
    finally:
        node.destroy_node()


def test_ten_short_lived_publishers_never_reach_the_propellers(rclpy_args):  # noqa: F811
    # Reproduction: 4 of 10 publishers living 0.15 s each were never detected, and one
    # pushed the applied surge to 237.5 N.
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.executors import SingleThreadedExecutor

    from heol_usv_ros.nodes.runtime import QOS_PUB

    rclpy_args("use_sim_time:=false")
    node, left = _allocator()
    del node.authority.allowed  # the graph check too, as it runs
    guidance = rclpy.create_node("guidance")
    executor = SingleThreadedExecutor()
    for n in (node, guidance):
        executor.add_node(n)
    surge = guidance.create_publisher(WrenchStamped, "/cmd/surge_force", QOS_PUB)
    yaw = guidance.create_publisher(WrenchStamped, "/cmd/yaw_moment", QOS_PUB)
    k = 0

    def command(pubs, value):
        nonlocal k
        k += 1
        msg = WrenchStamped()
        msg.header.stamp = guidance.get_clock().now().to_msg()
        msg.wrench.force.x = value
        for p in pubs:
            p.publish(msg)

    try:
        deadline = time.monotonic() + 10.0
        while not left:
            assert time.monotonic() < deadline, "the allocator never got a command"
            command((surge, yaw), 40.0)
            executor.spin_once(timeout_sec=0.01)
        trusted = left[-1]
        for _ in range(10):
            intruder = rclpy.create_node("guidance")  # named like the commanding one
            pub = intruder.create_publisher(WrenchStamped, "/cmd/surge_force", QOS_PUB)
            executor.add_node(intruder)
            end = time.monotonic() + 0.15
            while time.monotonic() < end:
                command((surge, yaw), 40.0)
                command((pub,), 300.0)
                executor.spin_once(timeout_sec=0.005)
            executor.remove_node(intruder)
            intruder.destroy_node()
        assert set(left) == {trusted}, sorted(set(left))
        assert node.authority.refused > 0
        assert node._status()[0] == ERROR
    finally:
        guidance.destroy_node()
        node.destroy_node()


def _surge(node, ns: int, surge: float, seq: int) -> None:
    """A surge command alone, stamped ns (an intruder's, stamped as the guidance's step)."""
    from geometry_msgs.msg import WrenchStamped

    msg = WrenchStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    node._on_command("surge", msg, surge, {"publication_sequence_number": seq})


def _twins(node, rclpy):
    """Two writers on cmd/surge_force from nodes named `guidance`, discovered."""
    from geometry_msgs.msg import WrenchStamped

    from heol_usv_ros.nodes.runtime import QOS_PUB

    twins = [rclpy.create_node("guidance") for _ in range(2)]
    writers = [n.create_publisher(WrenchStamped, "/cmd/surge_force", QOS_PUB) for n in twins]
    deadline = time.monotonic() + 5.0
    topic = node.authority.topics[0]
    while len(node.get_publishers_info_by_topic(topic)) < 2:
        assert time.monotonic() < deadline, "the two writers were not discovered"
        time.sleep(0.05)
    node.authority.check()
    assert node.authority.allowed(topic)  # one node name: a restart, not yet an intruder
    return twins, writers, topic


def test_a_writer_named_like_the_commanding_one_numbering_ahead_never_drives(
        rclpy_args):  # noqa: F811
    # Issue 36, item 2: a second process with a node named guidance sends 1000 N, a burst
    # then 300 Hz, numbering ahead of the guidance: 287 allocator outputs at the limit, for
    # as long as it sent (the alarm lapsed after 2 s). Now none of it is taken, however
    # long it lasts, and the guidance's commands go on being allocated.
    import rclpy

    rclpy_args()
    node, left = _allocator()
    del node.authority.allowed  # the graph check as it runs
    twins, _writers, topic = _twins(node, rclpy)
    try:
        for k in range(1, 11):
            _command(node, k, 40.0, seq=k)
        trusted = left[-1]
        seq, k, own = 500, 11, 11
        ns = node.get_clock().now().nanoseconds
        for _ in range(50):  # the burst
            _surge(node, ns, 1000.0, seq)
            seq += 1
        end = time.monotonic() + 3.0  # beyond the 2 s the alarm once lasted
        while time.monotonic() < end:
            ns = node.get_clock().now().nanoseconds  # the step's odometry stamp
            for _ in range(3):  # 300 Hz against the guidance's 100 Hz, stamped as its step
                _surge(node, ns, 1000.0, seq)
                seq += 1
            _command(node, k, 40.0, seq=own, ns=ns)  # the guidance and the autopilot
            own, k = own + 1, k + 1
            node.authority.check()
            time.sleep(0.01)
        assert set(left[10:]) == {trusted}, sorted(set(left))  # only the guidance's 40 N
        assert len(left) == 10 + (own - 11)
        level, message, _ = node._status()
        assert level == ERROR and "second writer dropped" in message, message
    finally:
        for n in twins:
            n.destroy_node()
        node.destroy_node()


def test_a_writer_numbered_just_ahead_stops_the_axis_while_it_is_there(
        rclpy_args):  # noqa: F811
    # An intruder numbered within the window is taken once; the commanding writer's next
    # is then out of sequence: nobody drives that axis while there are two writers (not
    # for the 2 s of a report), and the guidance drives again once the intruder is gone.
    import rclpy

    rclpy_args()
    node, left = _allocator()
    del node.authority.allowed
    twins, _writers, topic = _twins(node, rclpy)
    try:
        for k in range(1, 11):
            _command(node, k, 40.0, seq=k)
        _command(node, 11, 300.0, seq=12)  # just ahead: taken ...
        _command(node, 12, 40.0, seq=11)  # ... the commanding one's is out of sequence
        assert not node.authority.allowed(topic)
        end, k, own, seq = time.monotonic() + 3.0, 13, 12, 13
        while time.monotonic() < end:
            _command(node, k, 300.0, seq=seq)
            _command(node, k + 1, 40.0, seq=own)
            k, own, seq = k + 2, own + 1, seq + 1
            node.authority.check()
            time.sleep(0.01)
        assert not node.authority.allowed(topic) and left[-1] == 0.0
        assert sum(x > left[9] for x in left) <= 1, left  # its one sample, then zero
        level, message, _ = node._status()
        assert level == ERROR and "/guidance (2 writers)" in message, message
        twins[1].destroy_node()  # the intruder leaves
        deadline = time.monotonic() + 5.0
        while node.count_publishers(topic) > 1:
            assert time.monotonic() < deadline, "the intruder's writer never left the graph"
            time.sleep(0.05)
        node.authority.check()
        assert node.authority.allowed(topic)
        time.sleep(1.1 * node.authority.silence_s)  # its last message older than silence_s
        _command(node, k, 40.0, seq=own)
        assert left[-1] == left[9]
    finally:
        twins[0].destroy_node()
        node.destroy_node()


def test_a_writer_not_yet_named_is_no_second_node():
    from types import SimpleNamespace

    from heol_usv_ros.nodes.authority import UNKNOWN_NODE, _node_names

    infos = [SimpleNamespace(node_namespace="/", node_name="guidance"),
             SimpleNamespace(node_namespace="/", node_name=UNKNOWN_NODE)]
    assert _node_names(infos) == ["/guidance"]
