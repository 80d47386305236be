"""An OtterROS-style driver (NED/FRD odometry out, one normalised WrenchStamped in)
through `ned_odometry` and `normalised_wrench`: ENU odometry, [−1, 1] commands."""

from __future__ import annotations

import math
import subprocess
import time

from conftest import stop_nodes

from heol_usv_ros.contract.messages import yaw_of_quaternion


def test_ned_driver_through_the_adapters(ros_env, installed):
    import rclpy
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor

    procs = [subprocess.Popen([str(installed("ned_odometry"))], env=ros_env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True),
             subprocess.Popen([str(installed("normalised_wrench")), "--ros-args", "-p",
                               "frd:=true", "-p", "surge_force_max:=200.0", "-p",
                               "yaw_moment_max:=50.0"], env=ros_env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)]
    rclpy.init(args=[])
    try:
        node = rclpy.create_node("otter_stand_in")
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        enu, wrench = [], []
        node.create_subscription(Odometry, "odom", enu.append, 10)
        node.create_subscription(WrenchStamped, "cmd/wrench_normalised", wrench.append, 10)
        pub_ned = node.create_publisher(Odometry, "ned/odom", 10)
        # Stand-ins for the controllers' outputs, one node each.
        ctl_u, ctl_r = rclpy.create_node("guidance"), rclpy.create_node("autopilot")
        ex.add_node(ctl_u)
        ex.add_node(ctl_r)
        pub_u = ctl_u.create_publisher(WrenchStamped, "cmd/surge_force", 10)
        pub_r = ctl_r.create_publisher(WrenchStamped, "cmd/yaw_moment", 10)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (
                node.count_subscribers("/ned/odom") and node.count_subscribers(
                    "/cmd/yaw_moment") and node.count_publishers("/cmd/wrench_normalised")):
            ex.spin_once(timeout_sec=0.05)
        ned = Odometry()
        ned.header.stamp = Time(sec=3, nanosec=500)
        ned.pose.pose.position.x, ned.pose.pose.position.y = 100.0, 20.0  # north, east
        psi_ned = math.radians(30.0)  # 30° east of north
        ned.pose.pose.orientation.z = math.sin(psi_ned / 2)
        ned.pose.pose.orientation.w = math.cos(psi_ned / 2)
        ned.twist.twist.linear.x, ned.twist.twist.linear.y = 1.5, 0.2  # forward, right
        ned.twist.twist.angular.z = 0.1  # turning right
        ned.pose.covariance[0], ned.pose.covariance[7] = 4.0, 1.0  # var north, var east
        u, r = WrenchStamped(), WrenchStamped()
        u.wrench.force.x, r.wrench.torque.z = 100.0, -80.0  # N; N·m about z up (turn right)
        end = time.monotonic() + 10
        while time.monotonic() < end and not (enu and wrench):
            pub_ned.publish(ned)
            # Commands stamped on the clock (a receiver refuses one too old or ahead).
            u.header.stamp = r.header.stamp = node.get_clock().now().to_msg()
            pub_u.publish(u)
            pub_r.publish(r)
            for _ in range(20):
                ex.spin_once(timeout_sec=0.01)
    finally:
        rclpy.try_shutdown()
        outs = stop_nodes(procs)
    for p, out in zip(procs, outs):
        assert p.returncode == 0, out
    o = enu[-1]
    assert (o.pose.pose.position.x, o.pose.pose.position.y) == (20.0, 100.0)
    q = o.pose.pose.orientation
    assert math.isclose(yaw_of_quaternion(q.x, q.y, q.z, q.w), math.radians(60.0),
                        abs_tol=1e-12)
    t = o.twist.twist
    assert (t.linear.x, t.linear.y, t.angular.z) == (1.5, -0.2, -0.1)
    assert (o.pose.covariance[0], o.pose.covariance[7]) == (1.0, 4.0)
    assert o.header.stamp.sec == 3 and o.header.stamp.nanosec == 500
    w = wrench[-1].wrench
    # 100 / 200 N; −80 N·m about z up is +80 about z down, clipped at +1.
    assert (w.force.x, w.torque.z) == (0.5, 1.0)
