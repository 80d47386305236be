"""The viewer node: travelled track, markers for vessel, reference point and F̂, frame
prefix from the namespace; /tf where tf2_msgs is installed."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import time


def test_viewer_publishes_track_and_markers_with_the_vessel_prefix(ros_env, installed):
    import rclpy
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry, Path
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from visualization_msgs.msg import MarkerArray

    proc = subprocess.Popen([str(installed("viewer")), "--ros-args", "-r", "__ns:=/usv1"],
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    rclpy.init(args=[])
    try:
        node = rclpy.create_node("driver", namespace="/usv1")
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        pub_odom = node.create_publisher(Odometry, "odom", 10)
        pub_err = node.create_publisher(Vector3Stamped, "heol/tracking_error", 10)
        pub_f = node.create_publisher(Vector3Stamped, "heol/disturbance_estimate", 10)
        tracks, markers = [], []
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(Path, "viewer/track", tracks.append, latched)
        node.create_subscription(MarkerArray, "viewer/markers", markers.append, 10)
        tfs = []
        if importlib.util.find_spec("tf2_msgs") is not None:
            from tf2_msgs.msg import TFMessage

            node.create_subscription(TFMessage, "/tf", lambda m: tfs.extend(m.transforms),
                                     100)
        deadline = time.monotonic() + 30
        while ((node.count_subscribers("/usv1/odom") < 1
                or (tfs is not None and node.count_publishers("/tf") < 1))
               and time.monotonic() < deadline):
            ex.spin_once(timeout_sec=0.05)
        for k in range(200):  # 2 s of a vessel moving east at 1 m/s, heading east
            t = 0.01 * k
            stamp = Time(sec=int(t), nanosec=round((t - int(t)) * 1e9))
            err, f = Vector3Stamped(), Vector3Stamped()
            err.header.stamp = f.header.stamp = stamp
            err.vector.x, err.vector.y = 0.5, -0.2
            f.vector.x, f.vector.y = 0.0, -0.3
            pub_err.publish(err)
            pub_f.publish(f)
            o = Odometry()
            o.header.stamp, o.header.frame_id = stamp, "odom"
            o.pose.pose.position.x = t
            o.pose.pose.orientation.w = 1.0
            pub_odom.publish(o)
            ex.spin_once(timeout_sec=0.005)
        end = time.monotonic() + 3
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        rclpy.try_shutdown()
        proc.send_signal(2)
        out = proc.communicate(timeout=20)[0]
    assert proc.returncode == 0, out
    track = tracks[-1]
    assert 8 <= len(track.poses) <= 11  # one pose per 0.2 s of stamps over 2 s
    assert math.isclose(track.poses[-1].pose.position.x, 1.99, abs_tol=0.2)
    last = markers[-1].markers
    assert [m.ns for m in last] == ["usv1"] * 3
    vessel, ref, fhat = last
    assert math.isclose(ref.pose.position.x, vessel.pose.position.x + 0.5, abs_tol=1e-9)
    assert math.isclose(ref.pose.position.y, -0.2, abs_tol=1e-9)
    assert math.isclose(fhat.points[1].y - fhat.points[0].y, 2.0 * -0.3, abs_tol=1e-9)
    if importlib.util.find_spec("tf2_msgs") is None:
        assert "tf2_msgs is not installed" in out
    else:
        assert "/tf (usv1/base_link)" in out
        # odom -> usv1/base_link at the odometry rate, the last one where the last odometry
        # put the vessel.
        # One per odometry sample, each at its sample's position, in order (the first few
        # may go before the endpoints match, and odometry is best effort: a loaded machine
        # drops a few), over 90 % of the samples.
        ks = [t.transform.translation.x / 0.01 for t in tfs]
        assert all(abs(k - round(k)) < 1e-9 for k in ks) and ks == sorted(set(ks))
        assert len(ks) >= 180, len(ks)
        assert {(t.header.frame_id, t.child_frame_id) for t in tfs} == {("odom",
                                                                        "usv1/base_link")}
        assert math.isclose(tfs[-1].transform.translation.x, 1.99, abs_tol=1e-9)
        assert tfs[-1].transform.rotation.w == 1.0


def test_viewer_puts_the_vessel_on_the_map_from_the_one_datum(ros_env):
    # viewer/fix: the odometry's position in WGS-84 at the datum gnss_odometry publishes
    # (Foxglove's Map panel); nothing before a datum, a datum off the Earth refused.
    import rclpy
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import NavSatFix

    from heol_usv_ros.contract.geodesy import Datum, enu_of_fix
    from heol_usv_ros.nodes.viewer import ViewerNode

    rclpy.init(args=[])
    try:
        node = ViewerNode()
        fixes = []
        node.pub_fix.publish = fixes.append

        def odom(k: int) -> Odometry:
            m = Odometry()
            m.header.frame_id = "odom"
            m.header.stamp.sec = k
            m.pose.pose.position.x, m.pose.pose.position.y = 100.0 + k, -50.0
            m.pose.pose.orientation.w = 1.0
            return m

        node._on_odom(odom(0))
        assert fixes == []  # no datum yet
        node._on_datum(NavSatFix(latitude=123.0, longitude=0.0))
        assert node.datum is None
        datum = Datum(48.3904, -4.4861, 12.0)  # Brest
        node._on_datum(NavSatFix(latitude=datum.lat_deg, longitude=datum.lon_deg,
                                 altitude=datum.alt_m))
        for k in range(1, 4):
            node._on_odom(odom(k))
        assert len(fixes) == 3
        for k, fix in enumerate(fixes, start=1):
            e, n, u = enu_of_fix(fix.latitude, fix.longitude, fix.altitude, datum)
            assert math.hypot(e - (100.0 + k), n + 50.0) < 1e-6 and abs(u) < 1e-6
            assert fix.header.stamp.sec == k and fix.header.frame_id == "base_link"
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
