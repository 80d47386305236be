"""Frozen or repeated odometry stamps (issue 22, item 1): a repeated stamp is answered again
only as the lockstep retry it is (simulated time, before the odometry timeout); past the
timeout nothing but zero leaves the guidance, the autopilot or the allocator, and their
/diagnostics say why; under simulated time "past the timeout" is simulated time, so a
lockstep pause is not staleness. In-process: the nodes' callbacks are fed directly, their
publishers captured, and the executor spun so that the watchdogs run."""

from __future__ import annotations

import math
import time

import pytest
from conftest import REPO
from published import decoded

from heol_usv_ros.contract.messages import thrust_command
from heol_usv_ros.nodes.diagnostics import ERROR, OK

PARAMS_S1 = str(REPO / "config" / "s1_hovercraft_line.params.yaml")


@pytest.fixture
def rclpy_args(ros_env):
    import rclpy

    def init(*params: str):
        args = ["--ros-args", "--params-file", PARAMS_S1]
        for p in params:
            args += ["-p", p]
        rclpy.init(args=args)

    yield init
    rclpy.try_shutdown()


def _reference():
    """x* = 2t, y* = 0 for 40 s (the S1 line), one point every 0.1 s."""
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    ref = MultiDOFJointTrajectory()
    ref.header.frame_id = "odom"
    ref.joint_names = ["base_link"]
    for k in range(401):
        tf, vel = Transform(), Twist()
        tf.translation.x = 0.2 * k
        tf.rotation.w = 1.0
        vel.linear.x = 2.0
        ns = k * 100_000_000
        ref.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tf], velocities=[vel], accelerations=[Twist()],
            time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9)))
    return ref


def _odom(ns: int, x: float, y: float):
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
    m.header.frame_id, m.child_frame_id = "odom", "base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    m.twist.twist.linear.x = 2.0
    return m


def _spin_for(node, seconds: float, each=None) -> None:
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if each is not None:
                each()
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.remove_node(node)


def _guidance_with_reference():
    """A guidance node holding the S1 reference: (the node, the surge forces it publishes;
    the wall time of each in node.published_at), ψ* dropped."""
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    node = GuidanceNode(HEOL)
    surge: list[float] = []
    node.published_at = []

    def publish(m):
        surge.append(m.wrench.force.x)
        node.published_at.append(time.monotonic())

    node.pub_surge.publish = decoded(node.pub_surge, publish)
    node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
    node._on_reference(_reference())
    return node, surge


def _guidance_3m_off_then_frozen(use_sim_time: bool, stamp0_ns: int | None,
                                 sim_clock: float | None = None):
    """Guidance on S1, the vessel 3 m off the line: 20 samples from stamp0_ns (None: the
    node's clock now), then the same odometry again every 10 ms for 1.5 s, while (unless
    `sim_clock` is None) /clock goes from the last stamp at `sim_clock` times the wall
    clock's rate (0: it stands still, a lockstep pause). Returns (the node, surge forces
    published while frozen)."""
    from rosgraph_msgs.msg import Clock

    from heol_usv_ros.nodes.runtime import ns_to_stamp

    node, surge = _guidance_with_reference()
    if stamp0_ns is None:
        stamp0_ns = node.get_clock().now().nanoseconds
    for k in range(20):
        node._on_odom(_odom(stamp0_ns + k * 10_000_000, 0.02 * k, 3.0))
    assert surge and abs(surge[-1]) > 1.0  # commanding: 3 m off track
    surge.clear()
    last_ns = stamp0_ns + 19 * 10_000_000
    frozen = _odom(last_ns, 0.38, 3.0)
    clock = node.create_publisher(Clock, "/clock", 10)
    t0 = node.frozen_at = time.monotonic()

    def each():
        if sim_clock is not None:
            now_ns = last_ns + round(sim_clock * (time.monotonic() - t0) * 1e9)
            clock.publish(Clock(clock=ns_to_stamp(now_ns)))
        node._on_odom(frozen)

    _spin_for(node, 1.5, each)
    return node, surge


def test_frozen_stamps_on_the_wall_clock_never_get_the_last_command_again(rclpy_args):
    # Reproduction: 122.9 N kept coming at 100 Hz after the ERROR.
    rclpy_args("use_sim_time:=false")
    node, surge = _guidance_3m_off_then_frozen(False, None)
    try:
        assert node.health.stale, "a frozen clock must go stale as silence does"
        assert surge and all(f == 0.0 for f in surge), surge[:5]
        level, message, values = node.health._status()
        assert level == ERROR and "frozen at" in message, message
        assert int(values["repeated_stamps"]) > 50
    finally:
        node.destroy_node()


def test_stamp_zero_on_the_wall_clock_is_refused_from_the_first_sample(rclpy_args):
    # Reproduction: stamp 0 repeated gave -133.4 N; it is 56 years old on the wall clock.
    rclpy_args("use_sim_time:=false")
    node, surge = _guidance_with_reference()
    try:
        for _ in range(20):
            node._on_odom(_odom(0, 0.0, 3.0))
        assert surge == [] and "s old" in node.health._status()[1]
    finally:
        node.destroy_node()


def test_a_lockstep_retry_is_answered_while_simulated_time_stands_still(rclpy_args):
    # A lockstep simulator waiting for another vessel re-sends the same sample: no
    # simulated time passes, so it is a pause, not stale odometry.
    rclpy_args("use_sim_time:=true")
    node, surge = _guidance_3m_off_then_frozen(True, 10**9, sim_clock=0.0)
    try:
        assert not node.health.stale
        assert len(surge) > 50 and len(set(surge)) == 1 and surge[0] != 0.0
        halt = node.health.clock_stopped_s(after_s=1.0)  # reported on /diagnostics after 2 s
        assert halt is not None and 1.0 < halt < 2.0
    finally:
        node.destroy_node()


def test_a_repeated_stamp_on_running_simulated_time_goes_stale_then_only_zero(rclpy_args):
    rclpy_args("use_sim_time:=true")
    node, surge = _guidance_3m_off_then_frozen(True, 10**9, sim_clock=1.0)
    try:
        timeout = node.health.timeout_s
        assert node.health.stale
        # Before the timeout: the same command as the retry answer; after it: zeros only.
        nonzero = [f for f in surge if f != 0.0]
        assert nonzero and len(set(nonzero)) == 1
        first_zero = surge.index(0.0)
        assert all(f == 0.0 for f in surge[first_zero:])
        # Retries answered for about the timeout (simulated time runs at the wall clock's
        # rate here), then zeros.
        answered_s = node.published_at[first_zero] - node.frozen_at
        assert 0.5 * timeout < answered_s < 1.5 * timeout, answered_s
    finally:
        node.destroy_node()


def test_autopilot_gives_only_zero_yaw_moment_once_the_stamps_freeze(rclpy_args):
    from geometry_msgs.msg import QuaternionStamped

    from heol_usv_ros.nodes.autopilot import AutopilotNode

    rclpy_args("use_sim_time:=false")
    node = AutopilotNode()
    try:
        out = []
        node.pub.publish = decoded(node.pub, lambda m: out.append(m.wrench.torque.z))
        psi_ref = 0.5
        t0 = node.get_clock().now().nanoseconds
        for k in range(20):
            heading = QuaternionStamped()
            ns = t0 + k * 10_000_000
            heading.header.stamp.sec, heading.header.stamp.nanosec = divmod(ns, 10**9)
            heading.quaternion.z, heading.quaternion.w = math.sin(psi_ref / 2), math.cos(
                psi_ref / 2)
            node._on_odom(_odom(ns, 0.0, 0.0))
            node._on_heading(heading)
        assert len(out) == 20 and abs(out[-1]) > 1.0
        out.clear()
        frozen = _odom(t0 + 19 * 10_000_000, 0.0, 0.0)
        _spin_for(node, 1.5, lambda: node._on_odom(frozen))
        assert node.health.stale and out and all(v == 0.0 for v in out), out[:5]
        assert "stamp is frozen at" in node.health._status()[1]
    finally:
        node.destroy_node()


def _captured_allocator(rclpy_args, *params: str):
    """An allocator whose publishers are captured: (node, left thrusts, stamped commands
    as `thrust_command` reads them)."""
    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args(*params)
    node = AllocatorNode()
    left, stamped = [], []
    node.pub_left.publish = decoded(node.pub_left, lambda m: left.append(m.data))
    node.pub_right.publish = decoded(node.pub_right, lambda m: None)
    node.pub_command.publish = decoded(node.pub_command,
                                       lambda m: stamped.append(thrust_command(m)))
    node.authority.allowed = lambda topic: True  # one publisher: no graph here
    return node, left, stamped


def test_allocator_zeroes_and_says_why_when_command_stamps_stop_advancing(rclpy_args):
    from geometry_msgs.msg import WrenchStamped

    node, thrust, stamped = _captured_allocator(rclpy_args)
    try:

        def command(ns: int) -> None:
            msg = WrenchStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
            node._on_command("surge", msg, 100.0)
            node._on_command("yaw", msg, 5.0)

        t0 = node.get_clock().now().nanoseconds  # commands answer fresh odometry
        for k in range(10):
            command(t0 + k * 10_000_000)
        assert len(thrust) == 10 and thrust[-1] > 10.0
        # The stamped command carries the stamp of the commands it answers.
        assert [s[0] for s in stamped] == [t0 + k * 10_000_000 for k in range(10)]
        assert stamped[-1][1] == thrust[-1]
        thrust.clear()
        stamped.clear()
        # The guidance and autopilot keep re-sending the last stamp (a frozen clock).
        last = t0 + 9 * 10_000_000
        _spin_for(node, 1.5, lambda: command(last))
        assert thrust == [0.0]
        # On the wall clock nothing is re-sent: the zero alone, stamped after every command.
        assert stamped == [(last + 1, 0.0, 0.0)]
        level, message, values = node._status()
        assert level == ERROR and f"stamps stopped at {last * 1e-9:.3f} s" in message, message
        command(node.get_clock().now().nanoseconds)  # a new stamp: allocating again
        assert thrust[-1] > 10.0 and node._status()[0] == OK
    finally:
        node.destroy_node()


def test_allocator_under_sim_time_sends_a_stamp_s_command_again_on_a_re_send(rclpy_args):
    # Lockstep (use_sim_time): the simulator sends an odometry sample again when its reply
    # is late, the guidance and the autopilot answer it again; the allocator, which
    # allocates a stamp once, sends that stamp's stamped command again, unchanged (a reply
    # lost before the simulator's reader matched is answered), and the Float64 pair once.
    from geometry_msgs.msg import WrenchStamped

    node, left, stamped = _captured_allocator(rclpy_args, "use_sim_time:=true")
    try:
        msg = WrenchStamped()
        msg.header.stamp.sec = 3
        for _ in range(5):
            node._on_command("surge", msg, 100.0)
            node._on_command("yaw", msg, 5.0)
        assert len(left) == 1 and len(stamped) == 9
        assert set(stamped) == {(3 * 10**9, stamped[0][1], stamped[0][2])}
    finally:
        node.destroy_node()


def test_the_first_lockstep_step_at_time_zero_is_a_pause_too(rclpy_args):
    # Reproduction (CI): a simulator's first step is stamped 0 with /clock at 0; its
    # autopilot came up late, the step lasted over odom_timeout_s, and a guidance that took
    # time 0 for "no clock yet" went stale on the wall clock and refused the re-sends: the
    # simulator waited for its first commands for ever.
    from rosgraph_msgs.msg import Clock

    rclpy_args("use_sim_time:=true")
    node, surge = _guidance_with_reference()
    try:
        clock = node.create_publisher(Clock, "/clock", 10)
        first = _odom(0, 0.0, 3.0)

        def resend():
            clock.publish(Clock())  # time 0
            node._on_odom(first)

        _spin_for(node, 1.5, resend)
        assert not node.health.stale
        assert len(surge) > 50 and len(set(surge)) == 1 and surge[0] != 0.0
    finally:
        node.destroy_node()
