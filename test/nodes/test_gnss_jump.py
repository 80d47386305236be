"""A GNSS position jump (issue 36, item 3): one fix 500 m off made gnss_odometry publish
x = 502-509 m and u = ±1000 m/s with diagnostics OK, and held the guidance's surge force
at its limit for 5.1 s. Now the fix is gated against the last one carried by its velocity:
not forwarded, WARN at once, ERROR if it lasts, and the guidance downstream never sees it.
In-process, on simulated time without a /clock (no stamp-age checks: the samples are fed
faster than real time)."""

from __future__ import annotations

import math

import pytest
from conftest import REPO
from published import decoded

from heol_usv_ros.contract.geodesy import Datum, fix_of_enu
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN

DATUM = Datum(-33.7228, 150.6740, 0.0)
SPEED = 1.0  # [m/s] east
FIX_S, IMU_S = 0.1, 0.02


@pytest.fixture
def nodes(ros_env):
    import rclpy

    rclpy.init(args=["--ros-args", "--params-file",
                     str(REPO / "config" / "s3_otter_figure8.params.yaml"),
                     "-p", "use_sim_time:=true"])
    from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode
    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    adapter = GnssOdometryNode()
    guidance = GuidanceNode(HEOL)
    yield adapter, guidance
    for n in (adapter, guidance):
        n.destroy_node()
    rclpy.try_shutdown()


def _stamp(header, t: float) -> None:
    ns = round(t * 1e9)
    header.stamp.sec, header.stamp.nanosec = ns // 10**9, ns % 10**9


def _fix(t: float, east: float, north: float):
    from sensor_msgs.msg import NavSatFix

    m = NavSatFix()
    _stamp(m.header, t)
    m.status.status = 0
    m.latitude, m.longitude, m.altitude = fix_of_enu(east, north, 0.0, DATUM)
    m.position_covariance[0] = m.position_covariance[4] = 0.02 ** 2
    m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    return m


def _imu(t: float):
    from sensor_msgs.msg import Imu

    m = Imu()
    _stamp(m.header, t)
    m.orientation.w = 1.0  # heading east
    return m


def _reference(t0: float, seconds: float):
    """x* = SPEED (t − t0), y* = 0 in the adapter's ENU frame (the datum is the first fix
    at the origin), one point every 0.1 s."""
    from builtin_interfaces.msg import Duration
    from geometry_msgs.msg import Transform, Twist
    from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint

    ref = MultiDOFJointTrajectory()
    ref.header.frame_id = "odom"
    _stamp(ref.header, t0)
    ref.joint_names = ["base_link"]
    for k in range(int(seconds / 0.1) + 1):
        tf, vel = Transform(), Twist()
        tf.translation.x = SPEED * 0.1 * k
        tf.rotation.w = 1.0
        vel.linear.x = SPEED
        ns = k * 100_000_000
        ref.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[tf], velocities=[vel], accelerations=[Twist()],
            time_from_start=Duration(sec=ns // 10**9, nanosec=ns % 10**9)))
    return ref


def _run(adapter, guidance, seconds: float, jump_at: dict[int, tuple[float, float]]):
    """The boat at SPEED east from the origin, fixes every FIX_S, IMU every IMU_S; fix k
    in `jump_at` is put at that (east, north) offset instead. Returns (odometry out,
    surge forces, levels of the adapter's /diagnostics after each fix)."""
    odom, surge, levels = [], [], []

    def forward(m):
        odom.append(m)
        guidance._on_odom(m)

    adapter.pub.publish = decoded(adapter.pub, forward)
    guidance.pub_surge.publish = decoded(guidance.pub_surge,
                                         lambda m: surge.append(m.wrench.force.x))
    guidance.pub_heading.publish = decoded(guidance.pub_heading, lambda m: None)
    t0 = 100.0
    guidance._on_reference(_reference(t0, seconds + 1.0))
    guidance.set_parameters([__import__("rclpy.parameter").parameter.Parameter(
        "armed", value=True)])
    n_imu = round(seconds / IMU_S)
    per_fix = round(FIX_S / IMU_S)
    for i in range(n_imu):
        t = t0 + i * IMU_S
        adapter._on_imu(_imu(t))
        if i % per_fix == 0:
            k = i // per_fix
            e, n = SPEED * (t - t0), 0.0
            if k in jump_at:
                e, n = e + jump_at[k][0], n + jump_at[k][1]
            adapter._on_fix(_fix(t, e, n))
            levels.append(adapter._status()[0])
    return odom, surge, levels


def test_a_500_m_jump_is_not_forwarded_and_the_guidance_never_sees_it(nodes):
    adapter, guidance = nodes
    odom, surge, levels = _run(adapter, guidance, 20.0, {100: (500.0, 0.0)})
    xs = [m.pose.pose.position.x for m in odom]
    us = [m.twist.twist.linear.x for m in odom]
    assert max(xs) < SPEED * 20.0 + 0.5, max(xs)  # nothing near 500 m
    assert max(abs(u - SPEED) for u in us[5:]) < 0.05, max(us)
    assert levels[100] == WARN and levels[101] == OK  # WARN at once, then on again
    assert adapter.gate.jumps == 1
    limit = guidance.get_parameter("surge_force_max").value
    assert surge and max(abs(f) for f in surge[len(surge) // 4:]) < 0.6 * limit


def test_a_lasting_jump_goes_error_and_a_real_reacquisition_is_taken(nodes):
    adapter, guidance = nodes
    # From fix 100 on the receiver puts the boat 30 m north: a real re-acquisition.
    jumps = {k: (0.0, 30.0) for k in range(100, 200)}
    core = guidance.core.guidance
    resets = []
    reset = core.reset
    core.reset = lambda: (resets.append(1), reset())
    odom, surge, levels = _run(adapter, guidance, 20.0, jumps)
    n = adapter.gate.params.reacquire_fixes
    assert levels[100:100 + n - 1] == [WARN] * (n - 1)
    assert adapter.gate.reacquisitions == 1
    ys = [m.pose.pose.position.y for m in odom]
    assert ys[-1] == pytest.approx(30.0, abs=0.01)
    # The slope of the fixes started over: no velocity from across the jump.
    assert max(abs(m.twist.twist.linear.y) for m in odom) < 0.05
    # The guidance saw the jump in its odometry and started its window afresh, once.
    assert len(resets) == 3, resets  # the reference, arming, the jump


def test_jumps_that_last_go_error(nodes):
    adapter, guidance = nodes
    # Scattered fixes for 2 s (a receiver gone mad): never consistent, never forwarded.
    jumps = {k: (300.0 * math.cos(k), 300.0 * math.sin(k)) for k in range(100, 120)}
    odom, _, levels = _run(adapter, guidance, 15.0, jumps)
    assert levels[100] == WARN and ERROR in levels[100:120]
    assert all(abs(m.pose.pose.position.y) < 0.5 for m in odom)


def test_ned_odometry_does_not_forward_a_500_m_jump(ros_env):
    import rclpy
    from nav_msgs.msg import Odometry

    from heol_usv_ros.nodes.ned_odometry import NedOdometryNode

    rclpy.init(args=["--ros-args", "-p", "use_sim_time:=true"])
    try:
        node = NedOdometryNode()
        out = []
        node.pub.publish = out.append
        for k in range(100):
            m = Odometry()
            _stamp(m.header, 10.0 + 0.1 * k)
            m.pose.pose.position.x = SPEED * 0.1 * k + (500.0 if k == 50 else 0.0)  # north
            m.pose.pose.orientation.w = 1.0  # heading north
            m.twist.twist.linear.x = SPEED
            node._on_odom(m)
        assert len(out) == 99 and max(o.pose.pose.position.y for o in out) < 10.0
        assert node.gate.jumps == 1
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
