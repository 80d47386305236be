"""gnss_odometry takes the velocity as drivers publish it (issue 21, item 3):
TwistWithCovarianceStamped, TwistStamped or Vector3Stamped (`velocity_type`); a velocity
topic that gives nothing is a WARN within 5 s naming the type it carries; the slope's
covariance comes from the fixes'. In-process."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from test_gnss_events import DATUM, _fix, _imu

from heol_usv_ros.nodes.diagnostics import OK, WARN


@pytest.fixture
def make_node(ros_env):
    import rclpy

    made = []

    def make(*params: str):
        args = ["--ros-args", "-p", "datum_from_first_fix:=false",
                "-p", f"datum_latitude_deg:={DATUM[0]}",
                "-p", f"datum_longitude_deg:={DATUM[1]}"]
        for p in params:
            args += ["-p", p]
        rclpy.init(args=args)
        from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

        n = GnssOdometryNode()
        n.out = []
        n.pub.publish = n.out.append
        made.append(n)
        return n

    yield make
    for n in made:
        n.destroy_node()
    rclpy.try_shutdown()


def _stamped(msg, t: float):
    ns = round(t * 1e9)
    msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
    return msg


@pytest.mark.parametrize("kind", ["twist_with_covariance", "twist", "vector3"])
def test_each_velocity_type_gives_the_body_velocity(make_node, kind):
    from geometry_msgs.msg import TwistStamped, TwistWithCovarianceStamped, Vector3Stamped

    node = make_node("velocity_topic:=gps/fix_velocity", f"velocity_type:={kind}")
    v_e, v_n = 1.5, -0.5  # world ENU velocity; the bow points east (ψ = 0)
    msg = {"twist_with_covariance": TwistWithCovarianceStamped, "twist": TwistStamped,
           "vector3": Vector3Stamped}[kind]()
    lin = (msg.vector if kind == "vector3" else msg.twist.linear if kind == "twist"
           else msg.twist.twist.linear)
    lin.x, lin.y = v_e, v_n
    node._on_imu(_imu(1.0))
    node._on_velocity(_stamped(msg, 1.0))
    node._on_fix(_fix(1.0))
    assert len(node.out) == 1
    tw = node.out[0].twist.twist.linear
    assert (tw.x, tw.y) == pytest.approx((v_e, v_n))  # ψ = 0: body = world
    assert node._status()[0] == OK


def test_a_velocity_topic_of_another_type_is_a_warn_naming_it(make_node):
    # Reproduction: VRX's gps/fix_velocity is a Vector3Stamped; configured for
    # TwistWithCovarianceStamped it never matched and nothing said so.
    import subprocess
    import sys

    from rclpy.executors import SingleThreadedExecutor

    node = make_node("velocity_topic:=gps/fix_velocity")
    # Another process: one participant cannot have a topic under two types.
    driver = subprocess.Popen([sys.executable, "-c", (
        "import rclpy, time\n"
        "from geometry_msgs.msg import Vector3Stamped\n"
        "rclpy.init(); n = rclpy.create_node('vrx_driver')\n"
        "n.create_publisher(Vector3Stamped, '/gps/fix_velocity', 10)\n"
        "time.sleep(30)\n")])
    try:
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        for k in range(3):
            node._on_imu(_imu(k * 0.1))
            node._on_fix(_fix(k * 0.1))
        assert node._status()[0] == OK  # within the first seconds: not yet
        end = time.monotonic() + 15.0
        while time.monotonic() < end and not node.get_publishers_info_by_topic(
                "/gps/fix_velocity"):
            executor.spin_once(timeout_sec=0.05)
        node._velocity_since = min(node._velocity_since, time.monotonic() - 3.5)
        level, message, _ = node._status()
        assert level == WARN and "no velocity on /gps/fix_velocity" in message, message
        assert "it carries geometry_msgs/msg/Vector3Stamped" in message
        assert "velocity_type is twist_with_covariance" in message
    finally:
        driver.kill()
        driver.wait()


def test_without_a_publisher_the_warn_says_so(make_node):
    node = make_node("velocity_topic:=gps/fix_velocity", "velocity_type:=vector3")
    for k in range(3):
        node._on_imu(_imu(k * 0.1))
        node._on_fix(_fix(k * 0.1))
    node._velocity_since -= 4.0  # as if started 4 s ago
    level, message, _ = node._status()
    assert level == WARN and "(no publisher)" in message, message


def test_an_unknown_velocity_type_is_one_line(make_node):
    from heol_usv_ros.validation import ConfigError

    with pytest.raises(ConfigError, match="velocity_type: 'odometry' is not one of"):
        make_node("velocity_type:=odometry")


def test_the_slope_covariance_is_the_fix_covariance_over_the_spread_of_times(make_node):
    from heol_usv_ros.nodes.gnss_odometry import slope_covariance

    sigma = 0.02
    times = [0.0, 0.1, 0.2, 0.3, 0.4]
    cov = slope_covariance([(t, 0j) for t in times],
                           [sigma**2, 0, 0, 0, sigma**2, 0, 0, 0, 1.0], 2)
    s_tt = sum((t - 0.2) ** 2 for t in times)  # 0.1
    np.testing.assert_allclose(cov, np.eye(2) * sigma**2 / s_tt)
    # Independent check: the slope of noisy fixes has that variance (Monte Carlo).
    rng = np.random.default_rng(1)
    slopes = [np.polyfit(times, rng.normal(0.0, sigma, len(times)), 1)[0]
              for _ in range(20000)]
    assert math.isclose(np.var(slopes), sigma**2 / s_tt, rel_tol=0.05)
    assert not slope_covariance([(t, 0j) for t in times], [0.0] * 9, 0).any()  # unknown


def test_base_of_antenna_inverts_the_rigid_body_motion():
    import cmath

    from heol_usv_ros.contract.geodesy import base_of_antenna

    rng = np.random.default_rng(3)
    for _ in range(100):
        p, v = complex(*rng.normal(0, 50, 2)), complex(*rng.normal(0, 2, 2))
        psi, r, d = rng.uniform(-4, 4), rng.normal(0, 0.5), complex(*rng.normal(0, 1, 2))
        # Independent: the antenna at p + e^{jψ} d moves at v + j r e^{jψ} d.
        p_a = p + cmath.exp(1j * psi) * d
        v_a = v + 1j * r * cmath.exp(1j * psi) * d
        got = base_of_antenna(p_a.real, p_a.imag, v_a.real, v_a.imag, psi, r, d.real, d.imag)
        assert got == pytest.approx((p.real, p.imag, v.real, v.imag), abs=1e-9)


def test_the_odometry_is_base_links_with_the_antenna_ahead(make_node):
    # Reproduction: a WAM-V's antenna 0.3 m ahead was taken for base_link (ignored).
    import cmath

    from geometry_msgs.msg import TwistWithCovarianceStamped

    from heol_usv_ros.contract.geodesy import Datum, fix_of_enu

    node = make_node("velocity_topic:=gps/fix_velocity", "antenna_offset_m:=[0.3, 0.1]")
    datum = Datum(DATUM[0], DATUM[1], 0.0)
    d = complex(0.3, 0.1)
    for k in range(20):  # turning on a circle: yaw rate 0.2 rad/s, 1 m/s
        t = 0.1 * k
        psi, r = 0.2 * t, 0.2
        p = 5.0 * cmath.exp(1j * (psi - math.pi / 2))  # base_link on a 5 m circle
        v = 1.0 * cmath.exp(1j * psi)
        p_a, v_a = p + cmath.exp(1j * psi) * d, v + 1j * r * cmath.exp(1j * psi) * d
        imu = _imu(t)
        imu.orientation.z, imu.orientation.w = math.sin(psi / 2), math.cos(psi / 2)
        imu.angular_velocity.z = r
        node._on_imu(imu)
        vel = TwistWithCovarianceStamped()
        vel.twist.twist.linear.x, vel.twist.twist.linear.y = v_a.real, v_a.imag
        node._on_velocity(_stamped(vel, t))
        lat, lon, alt = fix_of_enu(p_a.real, p_a.imag, 0.0, datum)
        node._on_fix(_fix(t, lat, lon))
        out = node.out[-1]
        pos = out.pose.pose.position
        assert (pos.x, pos.y) == pytest.approx((p.real, p.imag), abs=1e-6)
        tw = out.twist.twist.linear
        assert (tw.x, tw.y) == pytest.approx((1.0, 0.0), abs=1e-9)  # u = 1, v = 0


def test_publish_on_imu_gives_odometry_at_the_imus_rate_carried_between_fixes(make_node):
    # Reproduction: one odometry per fix, so the heading loop ran at 10 Hz though the IMU
    # gave 50 Hz.
    from geometry_msgs.msg import TwistWithCovarianceStamped

    from heol_usv_ros.contract.geodesy import Datum, fix_of_enu

    node = make_node("velocity_topic:=gps/fix_velocity", "publish_on:=imu")
    datum = Datum(DATUM[0], DATUM[1], 0.0)
    v = complex(1.2, -0.4)  # constant world velocity: carrying it is exact
    stamps = []
    for k in range(100):  # IMU at 50 Hz, fix and velocity at 10 Hz
        t = 0.02 * k
        if k % 5 == 0:
            vel = TwistWithCovarianceStamped()
            vel.twist.twist.linear.x, vel.twist.twist.linear.y = v.real, v.imag
            node._on_velocity(_stamped(vel, t))
            lat, lon, _ = fix_of_enu((v * t).real, (v * t).imag, 0.0, datum)
            node._on_imu(_imu(t))
            node._on_fix(_fix(t, lat, lon))
        else:
            node._on_imu(_imu(t))
        if node.out:
            m = node.out[-1]
            stamps.append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)
            p = m.pose.pose.position
            assert (p.x, p.y) == pytest.approx(((v * stamps[-1]).real, (v * stamps[-1]).imag),
                                               abs=1e-6)
    assert len(node.out) >= 95  # one per IMU sample once the first fix is in
    assert np.allclose(np.diff(sorted(set(stamps))), 0.02)
    # No fix for longer than fix_timeout_s: no odometry, ERROR.
    n = len(node.out)
    node._on_imu(_imu(2.0 + 1.5))
    assert len(node.out) == n and "no fix within 1" in node._status()[1]


@pytest.mark.parametrize("publish_on", ["fix", "imu"])
def test_a_velocity_after_its_fix_is_the_one_the_fix_is_carried_with(make_node, publish_on):
    # Reproduction: a driver that publishes the fix, then the velocity of the same epoch
    # (two topics: either order reaches the adapter). The fix took the previous epoch's
    # velocity, one fix period old: in a turn, that velocity points the old way.
    from geometry_msgs.msg import Vector3Stamped

    from heol_usv_ros.contract.geodesy import Datum, fix_of_enu

    node = make_node("velocity_topic:=gps/fix_velocity", "velocity_type:=vector3",
                     f"publish_on:={publish_on}")
    datum = Datum(DATUM[0], DATUM[1], 0.0)

    def v_at(t: float) -> complex:  # a velocity that turns: each epoch's differs
        return complex(math.cos(0.5 * t), math.sin(0.5 * t))

    for k in range(30):  # IMU at 50 Hz; fix, then its velocity, at 10 Hz
        t = 0.02 * k
        node._on_imu(_imu(t))
        if k % 5 == 0:
            lat, lon, _ = fix_of_enu(t, 0.0, 0.0, datum)
            node._on_fix(_fix(t, lat, lon))
            vel = Vector3Stamped()
            vel.vector.x, vel.vector.y = v_at(t).real, v_at(t).imag
            node._on_velocity(_stamped(vel, t))
    fix_t = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}
    seen = 0
    for m in node.out:
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        # The IMU sample at a fix's epoch came before that fix: carried from the one before.
        t_fix = max(f for f in fix_t if f <= t + 1e-9 - (0.01 if publish_on == "imu" else 0))
        tw = m.twist.twist.linear  # ψ = 0: body = world
        assert complex(tw.x, tw.y) == pytest.approx(v_at(t_fix), abs=1e-9), (t, t_fix)
        if publish_on == "imu":
            p = m.pose.pose.position  # the fix's position carried by its own velocity
            assert p.x == pytest.approx(t_fix + v_at(t_fix).real * (t - t_fix), abs=1e-6)
        seen += 1
    assert seen >= (5 if publish_on == "fix" else 25)


def test_a_velocity_that_never_matches_its_fix_delays_nothing_beyond_an_imu_sample(
        make_node):
    # A driver stamping the velocity on receipt (never the fix's epoch): after a velocity
    # has once come after its fix, a fix waits for its own at most until the next IMU
    # sample, then goes out with the latest velocity; no fix is lost.
    from geometry_msgs.msg import Vector3Stamped

    node = make_node("velocity_topic:=gps/fix_velocity", "velocity_type:=vector3")
    vel = Vector3Stamped()
    vel.vector.x = 1.0
    node._on_imu(_imu(0.0))
    node._on_fix(_fix(0.0))
    node._on_velocity(_stamped(vel, 0.0))  # once, the fix's own
    assert len(node.out) == 1
    for k in range(1, 10):
        t = 0.1 * k
        node._on_velocity(_stamped(vel, t - 0.03))
        node._on_imu(_imu(t))
        node._on_fix(_fix(t))
        node._on_imu(_imu(t + 0.02))
        assert len(node.out) == k + 1
        stamp = node.out[-1].header.stamp
        assert stamp.sec + stamp.nanosec * 1e-9 == pytest.approx(t)


def test_between_fixes_the_velocity_turns_with_the_boat(make_node):
    # A boat in a steady turn (r constant, body velocity (u, 0)): between 10 Hz fixes the
    # world velocity is the fix's turned by ∫ r dt of the IMU, the body twist stays (u, 0),
    # and the position follows the circle within the chord's error |v| dt (r dt)² / 24;
    # the velocity's covariance turns with it (constant in the body frame).
    from geometry_msgs.msg import TwistWithCovarianceStamped

    from heol_usv_ros.contract.geodesy import Datum, fix_of_enu

    node = make_node("velocity_topic:=gps/fix_velocity", "publish_on:=imu")
    datum = Datum(DATUM[0], DATUM[1], 0.0)
    u, r, R = 1.5, 0.5, 3.0  # [m/s], [rad/s], u / r [m]

    def pose(t: float) -> tuple[complex, complex, float]:  # centre at (0, R), from 0
        psi = r * t
        return complex(R * math.sin(psi), R * (1 - math.cos(psi))), u * complex(
            math.cos(psi), math.sin(psi)), psi

    for k in range(50):
        t = 0.02 * k
        p, v, psi = pose(t)
        imu = _imu(t)
        imu.orientation.z, imu.orientation.w = math.sin(psi / 2), math.cos(psi / 2)
        imu.angular_velocity.z = r
        node._on_imu(imu)
        if k % 5 == 0:
            vel = TwistWithCovarianceStamped()
            vel.twist.twist.linear.x, vel.twist.twist.linear.y = v.real, v.imag
            # 0.04 m²/s² along the track, 0.01 across it, in the world frame
            c, sn = math.cos(psi), math.sin(psi)
            rot = np.array([[c, -sn], [sn, c]])
            cov = rot @ np.diag([0.04, 0.01]) @ rot.T
            vel.twist.covariance[0], vel.twist.covariance[1] = cov[0, 0], cov[0, 1]
            vel.twist.covariance[6], vel.twist.covariance[7] = cov[1, 0], cov[1, 1]
            node._on_velocity(_stamped(vel, t))
            lat, lon, _ = fix_of_enu(p.real, p.imag, 0.0, datum)
            node._on_fix(_fix(t, lat, lon))
    assert len(node.out) >= 40
    for m in node.out:
        t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
        tw = m.twist.twist.linear
        assert (tw.x, tw.y) == pytest.approx((u, 0.0), abs=1e-9)
        tc = m.twist.covariance
        assert (tc[0], tc[1], tc[7]) == pytest.approx((0.04, 0.0, 0.01), abs=1e-12)
        p_true = pose(t)[0]
        pos = m.pose.pose.position
        dt = 0.1  # at most a fix period carried
        assert abs(complex(pos.x, pos.y) - p_true) < 1e-6 + u * dt * (r * dt) ** 2 / 24


class _Said:
    """A logger stand-in that keeps what the node says."""

    def __init__(self):
        self.lines: list[tuple[str, str]] = []

    def __getattr__(self, level):
        return lambda text, **_: self.lines.append((level, text))


@pytest.mark.parametrize("publish_on", ["imu", "fix"])
def test_the_receivers_fix_period_is_reported_and_named_for_the_guidance(make_node,
                                                                        publish_on):
    # A 10 Hz receiver behind a 50 Hz IMU: /diagnostics carries both periods, and with
    # publish_on imu the adapter says once what the guidance must be told.
    node = make_node(f"publish_on:={publish_on}")
    said = _Said()
    node.get_logger = lambda: said
    for k in range(150):
        t = 1.0 + 0.02 * k
        node._on_imu(_imu(t))
        if k % 5 == 0:
            node._on_fix(_fix(t))
    for _ in range(3):
        values = node._status()[2]
    assert (values["fix_period_s"], values["imu_period_s"]) == ("0.100", "0.020")
    hints = [text for level, text in said.lines if "velocity_period_s" in text]
    if publish_on == "imu":
        assert len(hints) == 1 and "velocity_period_s: 0.1 " in hints[0], said.lines
    else:
        assert hints == []
