"""Property-based fuzzing node by node (issue 36), beside test_property_inputs.py (the
allocator, the adapters, the autopilot): the guidance's odometry, the trajectory node's
missions from any boat state, and parameter sets sent to the controller nodes. None may
raise out of a callback (a node death), and nothing non-finite or beyond the declared
limits may be computed from what they were given. In-process: the callbacks fed directly,
the publishers captured."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from published import decoded
from test_frozen_stamps import _odom, _reference, rclpy_args  # noqa: F401 - the fixture
from test_property_inputs import FLOATS, SETTINGS


def _set_odometry(m, f: list[float]) -> None:
    q = m.pose.pose.orientation
    m.pose.pose.position.x, m.pose.pose.position.y = f[0], f[1]
    q.x, q.y, q.z, q.w = f[2], f[3], f[4], f[5]
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.angular.z = f[6], f[7], f[8]


ODOMETRY = st.lists(st.tuples(st.integers(-10**8, 10**9), st.lists(FLOATS, min_size=9,
                                                                   max_size=9)),
                    min_size=1, max_size=25)


def test_guidance_commands_are_finite_and_within_the_limits(rclpy_args):  # noqa: F811
    # Any odometry fields, stamps around the reference's (before, inside, after it, the
    # same again, backwards), on the wall clock.
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("use_sim_time:=false", "armed:=true", "surge_force_max:=100.0",
               "surge_force_min:=-40.0")
    node = GuidanceNode(HEOL)
    # Whatever the stamps, they reach the law (the worst case for it).
    node.health.max_age_s = node.health.max_lead_s = math.inf
    surge, heading = [], []
    node.pub_surge.publish = decoded(node.pub_surge, lambda m: surge.append(m.wrench.force.x))
    node.pub_heading.publish = decoded(node.pub_heading, lambda m: heading.append(
        (m.quaternion.x, m.quaternion.y, m.quaternion.z, m.quaternion.w)))
    t0 = node.get_clock().now().nanoseconds
    ref = _reference()
    ref.header.stamp.sec, ref.header.stamp.nanosec = divmod(t0, 10**9)
    node._on_reference(ref)
    computed = []
    try:
        @SETTINGS
        @given(ODOMETRY)
        def run(samples):
            surge.clear()
            heading.clear()
            plausible[0] += 20_000_000
            for offset, f in [*samples, (None, None)]:
                if offset is None:  # one plausible sample each time: not vacuous
                    m = _odom(plausible[0], 0.1, 0.05)
                else:
                    m = _odom(max(0, plausible[0] + offset), 0.0, 0.0)
                    _set_odometry(m, f)
                node._on_odom(m)
            assert all(math.isfinite(x) and -40.0 <= x <= 100.0 for x in surge), surge
            for q in heading:
                assert all(map(math.isfinite, q)) and abs(math.hypot(*q) - 1.0) < 1e-9, q
            computed.append(sum(abs(x) > 0.0 for x in surge))

        plausible = [t0]
        run()
        assert sum(computed) > 0  # surge forces were computed, not only zeros
    finally:
        node.destroy_node()


MISSION = st.tuples(
    st.sampled_from(["odom", "wgs84", "map", ""]),
    st.lists(st.tuples(FLOATS, FLOATS), min_size=0, max_size=12),
    st.lists(st.floats(-1e5, 1e5), min_size=6, max_size=6),  # the boat: x, y, psi, u, v, r
)


def test_the_trajectory_node_plans_or_refuses_any_mission_from_any_boat(rclpy_args):  # noqa: F811
    # A datum declared, so that WGS-84 missions are planned too; any boat state, any
    # waypoints: a finite reference or a one-line refusal, never an exception.
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry, Path

    from heol_usv_ros.nodes.trajectory import TrajectoryNode

    rclpy_args("type:=mission", "datum_from_adapter:=false", "datum_latitude_deg:=48.4",
               "datum_longitude_deg:=-4.5")
    node = TrajectoryNode()
    sent = []
    node.pub_traj.publish = sent.append
    node.pub_path.publish = lambda msg: None
    outcomes = {"planned": 0, "refused": 0}
    try:
        @SETTINGS
        @given(MISSION)
        def run(mission):
            frame, points, boat = mission
            odom = Odometry()
            odom.header.frame_id = "odom"
            odom.header.stamp = node.get_clock().now().to_msg()
            x, y, psi, u, v, _ = boat
            _set_odometry(odom, [x, y, 0.0, 0.0, math.sin(psi / 2), math.cos(psi / 2),
                                 u * 1e-4, v * 1e-4, 0.0])
            node._on_odom(odom)
            path = Path()
            path.header.frame_id = frame
            for px, py in points:
                ps = PoseStamped()
                ps.pose.position.x, ps.pose.position.y = px, py
                path.poses.append(ps)
            sent.clear()
            problem = node._take_mission(path)
            if problem is None:
                outcomes["planned"] += 1
                (msg,) = sent
                assert 0 < len(msg.points) <= node.values["max_reference_points"]
                for p in msg.points:
                    t, vel = p.transforms[0].translation, p.velocities[0].linear
                    assert all(map(math.isfinite, (t.x, t.y, vel.x, vel.y)))
            else:
                outcomes["refused"] += 1
                assert sent == [] and "\n" not in problem and problem

        run()
        assert outcomes["planned"] > 0 and outcomes["refused"] > 0, outcomes
    finally:
        node.destroy_node()


def _parameter_values():
    return st.one_of(FLOATS, st.integers(-10**12, 10**12), st.booleans(),
                     st.text(max_size=8), st.lists(st.floats(-10, 10), max_size=3))


def _within_descriptors(node) -> list[str]:
    """The declared parameters whose value is outside their descriptor's range."""
    out = []
    for name in node.__dict__["heol_declared"]:
        d = node.describe_parameter(name)
        value = node.get_parameter(name).value
        for r in (*d.floating_point_range, *d.integer_range):
            if isinstance(value, (int, float)) and not isinstance(value, bool) and not (
                    r.from_value <= value <= r.to_value):
                out.append(f"{name}={value} outside [{r.from_value}, {r.to_value}]")
    return out


def _fuzz_parameters(node, after) -> None:
    """Random SetParameters calls (names the node declares, values of any type and size)
    through the node's own parameter service, `after()` checked after each; some must be
    taken (the property not vacuous), and every parameter stays within its range."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    services = node.__dict__["heol_parameter_services"]
    names = sorted(node.__dict__["heol_declared"])
    taken = [0]

    @SETTINGS
    @given(st.lists(st.tuples(st.sampled_from(names), _parameter_values()),
                    min_size=1, max_size=4))
    def run(changes):
        params = []
        for name, value in changes:
            try:
                params.append(Parameter(name, value=value).to_parameter_msg())
            except (TypeError, ValueError):  # not a parameter value rclpy can carry
                continue
        response = services._set(SetParameters.Request(parameters=params),
                                 SetParameters.Response())
        taken[0] += sum(r.successful for r in response.results)
        for name in names:
            node.get_parameter(name)  # every one still readable
        after()

    run()
    assert taken[0] > 0
    assert _within_descriptors(node) == []


def test_parameter_sets_never_break_a_controller_node(rclpy_args):  # noqa: F811
    # Each call taken or refused (armed among the names), the core still valid as the node
    # holds it, and the next good sample's command finite and within the limits as they
    # stand then.
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    rclpy_args("use_sim_time:=false", "armed:=true", "surge_force_max:=100.0",
               "surge_force_min:=-40.0")
    node = GuidanceNode(HEOL)
    surge = []
    node.pub_surge.publish = decoded(node.pub_surge, lambda m: surge.append(m.wrench.force.x))
    node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
    t0 = node.get_clock().now().nanoseconds
    ref = _reference()
    ref.header.stamp.sec, ref.header.stamp.nanosec = divmod(t0, 10**9)
    node._on_reference(ref)
    stamp = [t0]

    def after():
        node.core.guidance.params.validated()
        surge.clear()
        stamp[0] += 20_000_000
        node._on_odom(_odom(stamp[0], 0.1, 0.05))
        p = node.core.guidance.params
        assert all(math.isfinite(x) and p.surge_force_min <= x <= p.surge_force_max
                   for x in surge), surge

    try:
        _fuzz_parameters(node, after)
    finally:
        node.destroy_node()


@pytest.mark.parametrize("which", ["autopilot", "allocator"])
def test_parameter_sets_never_break_the_heading_loop_nor_the_allocator(rclpy_args, which):  # noqa: F811
    # As above for the other two controller nodes: the core valid as the node holds it.
    if which == "autopilot":
        from heol_usv_ros.nodes.autopilot import AutopilotNode

        rclpy_args("use_sim_time:=false", "armed:=true", "yaw_moment_max:=50.0")
        node = AutopilotNode()
        after = lambda: node.core.params.validated()  # noqa: E731
    else:
        from heol_usv_ros.nodes.allocator import AllocatorNode

        rclpy_args("use_sim_time:=false")
        node = AllocatorNode()
        after = lambda: node.thrusters.validated()  # noqa: E731
    try:
        _fuzz_parameters(node, after)
    finally:
        node.destroy_node()
