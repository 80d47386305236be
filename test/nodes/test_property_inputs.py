"""Property test over every subscribed topic of the allocator and the adapters (issue 22,
acceptance): random, extreme and non-finite fields and stamps never give a non-finite
output, one beyond the declared limits, nor an exception (a node death). In-process: the
callbacks fed directly with what rclpy would hand them, the publishers captured.
(Guidance and autopilot: test_nodes.py, over the real processes.)"""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from published import decoded
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -0.0, 1e300, -1e300, 5e-324, 1.0, -1.0]),
                   st.floats(-2.0, 2.0))  # plausible values: outputs to check
_CLOSE = st.integers(10**9, 10**9 + 10**8)  # close together: samples pair up
STAMPS = st.one_of(st.integers(0, 2**63 - 1), st.sampled_from([0, 1, 10**9, 2**31 * 10**9]),
                   _CLOSE, _CLOSE, _CLOSE)
# No deadline and no "too slow" health check: a busy machine must not fail a property test
# (a fresh-clone CI with other work on the machine failed one of these once).
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


def _stamp(header, ns: int) -> None:
    sec = min(ns // 10**9, 2**31 - 1)
    header.stamp.sec, header.stamp.nanosec = sec, ns % 10**9


def _wrench(ns: int, value: float):
    from geometry_msgs.msg import WrenchStamped

    m = WrenchStamped()
    _stamp(m.header, ns)
    m.wrench.force.x = m.wrench.torque.z = value
    return m


# (stamp, surge force, yaw moment, which first, the other one sent at all): the pairs the
# guidance and the autopilot send, in any order, some alone, with any values.
COMMANDS = st.lists(st.tuples(STAMPS, FLOATS, FLOATS, st.booleans(), st.booleans()),
                    min_size=1, max_size=40)


def _feed(node, commands, seq: dict) -> None:
    """The commands as rclpy hands them to a consumer (one writer per topic, numbering),
    then one pair stamped on the node's clock (random stamps are nearly all refused for
    their age or lead: "something got through" must not hang on the draw)."""
    now = node.get_clock().now().nanoseconds
    for ns, surge, yaw, surge_first, both in [*commands, (now, 1.0, 1.0, True, True)]:
        order = [("surge", surge), ("yaw", yaw)]
        if not surge_first:
            order.reverse()
        for which, value in order[:2 if both else 1]:
            seq[which] = seq.get(which, 0) + 1
            node._on_command(which, _wrench(ns, value), value,
                             {"publication_sequence_number": seq[which]})


def test_allocator_thrusts_are_finite_and_within_the_limits(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args("use_sim_time:=false")
    node = AllocatorNode()
    out = []
    node.pub_left.publish = decoded(node.pub_left, lambda m: out.append(m.data))
    node.pub_right.publish = decoded(node.pub_right, lambda m: out.append(m.data))
    th = node.thrusters
    try:
        seq: dict[str, int] = {}

        @SETTINGS
        @given(COMMANDS)
        def run(commands):
            out.clear()
            _feed(node, commands, seq)
            node._watch()
            assert all(math.isfinite(x) and th.thrust_min_n <= x <= th.thrust_max_n
                       for x in out), out
            # Every drawn stamp is decades from the wall clock: refused, so the one pair
            # stamped now is all that is allocated (no command from a bad sample).
            assert len(out) <= 2, out
            seen.append(len(out))

        seen: list[int] = []
        run()
        assert sum(seen) > 0  # not vacuous: some of the thousands of messages get through
    finally:
        node.destroy_node()


def test_normalised_wrench_stays_finite_within_minus_one_one(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.normalised_wrench import NormalisedWrenchNode

    rclpy_args("use_sim_time:=false")
    node = NormalisedWrenchNode()
    out = []
    node.pub.publish = decoded(
        node.pub, lambda m: out.append((m.wrench.force.x, m.wrench.torque.z)))
    try:
        seq: dict[str, int] = {}

        @SETTINGS
        @given(COMMANDS)
        def run(commands):
            out.clear()
            _feed(node, commands, seq)
            assert all(math.isfinite(x) and -1.0 <= x <= 1.0 for pair in out for x in pair), out
            assert len(out) <= 1, out  # only the pair stamped now (see the allocator's)
            seen.append(len(out))

        seen: list[int] = []
        run()
        assert sum(seen) > 0
    finally:
        node.destroy_node()


def _quaternion_ok(q) -> bool:
    n = math.sqrt(q.x**2 + q.y**2 + q.z**2 + q.w**2)
    return math.isfinite(n) and abs(n - 1.0) < 0.011


def _odometry_ok(m) -> bool:
    p, t = m.pose.pose.position, m.twist.twist
    values = (p.x, p.y, p.z, t.linear.x, t.linear.y, t.angular.z)
    return all(math.isfinite(v) for v in values) and _quaternion_ok(m.pose.pose.orientation)


ODOMETRY = st.lists(st.tuples(STAMPS, st.lists(FLOATS, min_size=10, max_size=10)),
                    min_size=1, max_size=20)


def test_ned_odometry_forwards_only_finite_unit_quaternion_odometry(rclpy_args):  # noqa: F811
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.ned_odometry import NedOdometryNode

    rclpy_args("use_sim_time:=false")
    node = NedOdometryNode()
    out = []
    node.pub.publish = decoded(node.pub, out.append)
    try:
        @SETTINGS
        @given(ODOMETRY)
        def run(samples):
            out.clear()
            # Random floats seldom make a unit quaternion: one plausible sample each time,
            # so that "something was forwarded" does not hang on the draw (a CI run drew
            # 150 examples without one).
            for ns, f in [*samples, (10**9, [1.0, 2.0, 0.0, 0.0, 0.0, 0.6, 0.8, 0.5, 0.0,
                                            0.1])]:
                m = Odometry()
                _stamp(m.header, ns)
                m.header.frame_id, m.child_frame_id = "odom_ned", "base_link_frd"
                p, q, t = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
                p.x, p.y, p.z, q.x, q.y, q.z, q.w = f[:7]
                t.linear.x, t.linear.y, t.angular.z = f[7:]
                node._on_odom(m)
            assert all(_odometry_ok(m) for m in out)
            seen.append(len(out))

        seen: list[int] = []
        run()
        assert sum(seen) > 0
    finally:
        node.destroy_node()


GNSS = st.lists(st.tuples(st.sampled_from(["fix", "imu", "velocity"]), STAMPS,
                          st.one_of(st.lists(FLOATS, min_size=4, max_size=4),
                                    st.sampled_from([[0.0, 0.0, 0.0, 1.0],
                                                     [0.0, 0.0, 0.6, 0.8]])),
                          st.sampled_from([-1, 0, 1, 2])), min_size=1, max_size=30)


def test_gnss_odometry_publishes_only_finite_odometry(rclpy_args):  # noqa: F811
    from geometry_msgs.msg import TwistWithCovarianceStamped
    from sensor_msgs.msg import Imu, NavSatFix

    from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

    rclpy_args("use_sim_time:=false")
    node = GnssOdometryNode()
    out = []
    node.pub.publish = decoded(node.pub, out.append)
    try:
        @SETTINGS
        @given(GNSS)
        def run(events):
            out.clear()
            for kind, ns, f, status in events:
                if kind == "fix":
                    m = NavSatFix()
                    m.status.status = status
                    m.latitude, m.longitude, m.altitude = f[:3]
                    _stamp(m.header, ns)
                    node._on_fix(m)
                elif kind == "imu":
                    m = Imu()
                    _stamp(m.header, ns)
                    q = m.orientation
                    q.x, q.y, q.z, q.w = f
                    if status < 0:
                        m.orientation_covariance[0] = -1.0  # REP-145: no orientation
                    m.angular_velocity.z = f[0]
                    node._on_imu(m)
                else:
                    m = TwistWithCovarianceStamped()
                    _stamp(m.header, ns)
                    m.twist.twist.linear.x, m.twist.twist.linear.y = f[:2]
                    node._on_velocity(m)
            assert all(_odometry_ok(m) for m in out)
            seen.append(len(out))

        seen: list[int] = []
        run()
        assert sum(seen) > 0
    finally:
        node.destroy_node()


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, 1e300])
def test_allocator_never_allocates_a_non_finite_command(rclpy_args, value):  # noqa: F811
    from heol_usv_ros.nodes.allocator import AllocatorNode

    rclpy_args("use_sim_time:=false")
    node = AllocatorNode()
    out = []
    node.pub_left.publish = decoded(node.pub_left, lambda m: out.append(m.data))
    node.pub_right.publish = decoded(node.pub_right, lambda m: out.append(m.data))
    try:
        for which in ("surge", "yaw"):
            node._on_command(which, _wrench(10**9, value), value)
        assert all(math.isfinite(x) for x in out), out
    finally:
        node.destroy_node()


HEADINGS = st.lists(st.tuples(st.booleans(), STAMPS, st.lists(FLOATS, min_size=7, max_size=7)),
                    min_size=1, max_size=40)


def test_autopilot_yaw_moment_is_finite_and_within_its_limit(rclpy_args):  # noqa: F811
    # cmd/heading is the autopilot's own input (the graph test feeds it only what the
    # guidance computes): any quaternion, any stamp, beside any odometry.
    from geometry_msgs.msg import QuaternionStamped
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.autopilot import AutopilotNode

    # Simulated time before any /clock: the stamp-age check waits for a clock, so every
    # stamp reaches the law (the worst case for it).
    rclpy_args("use_sim_time:=true", "armed:=true", "yaw_moment_max:=50.0")
    node = AutopilotNode()
    # Whatever clock reaches the node, no stamp is refused for its age here: the law itself
    # gets every stamp (in CI once nothing reached it; a /clock reaching the node would
    # make every random stamp "too old", the likely cause).
    node.health.max_age_s = node.health.max_lead_s = math.inf
    out = []
    node.pub.publish = decoded(node.pub, lambda m: out.append(m.wrench.torque.z))
    try:
        @SETTINGS
        @given(HEADINGS)
        def run(events):
            out.clear()
            # Random stamps seldom pair a heading with an odometry sample: one plausible
            # pair each time, so that "yaw moments were computed" does not hang on the draw
            # (a run of the whole file drew 150 examples without a pair).
            plausible[0] += 10**6
            pair = [(False, plausible[0], [0.0, 1.0, 0.0, 0.0, 0.5, 0.0]),
                    (True, plausible[0], [0.0, 0.0, math.sin(0.15), math.cos(0.15)])]
            for is_heading, ns, f in [*events, *pair]:
                if is_heading:
                    m = QuaternionStamped()
                    _stamp(m.header, ns)
                    m.header.frame_id = "odom"
                    q = m.quaternion
                    q.x, q.y, q.z, q.w = f[:4]
                    node._on_heading(m)
                else:
                    m = Odometry()
                    _stamp(m.header, ns)
                    m.header.frame_id, m.child_frame_id = "odom", "base_link"
                    q = m.pose.pose.orientation
                    q.z, q.w = f[0], f[1]
                    m.pose.pose.position.x, m.pose.pose.position.y = f[2], f[3]
                    m.twist.twist.linear.x, m.twist.twist.angular.z = f[4], f[5]
                    node._on_odom(m)
            assert all(math.isfinite(x) and abs(x) <= 50.0 for x in out), out
            seen.append(len(out))

        seen: list[int] = []
        plausible = [3 * 10**18]  # stamps after any drawn one
        run()
        assert sum(seen) > 0  # not vacuous: yaw moments were computed
    finally:
        node.destroy_node()
