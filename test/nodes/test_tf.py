"""TF as REP-105 has it (issue 38): gnss_odometry's static base_link → antenna from its
declared lever arm on /tf_static, under the namespace's frame prefix, read back over DDS by
a listener with tf2_ros' static QoS. tf2_msgs comes from .ci/setup (interfaces/tf2_msgs)
or a full install's ros-jazzy-tf2-msgs."""

from __future__ import annotations

import time

import pytest

pytest.importorskip("tf2_msgs.msg", reason="tf2_msgs not built (.ci/setup builds it)")


def _static_transforms(namespace: str, *params: str, wait_s: float = 10.0) -> list:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from tf2_msgs.msg import TFMessage

    from heol_usv_ros.nodes.tf import QOS_STATIC

    args = ["--ros-args", "-r", f"__ns:={namespace}"]
    for p in params:
        args += ["-p", p]
    rclpy.init(args=args)
    try:
        from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

        node = GnssOdometryNode()
        listener = rclpy.create_node("tf_listener")
        got: list = []
        # A late listener: the transform is latched, as tf2_ros' static broadcaster has it.
        listener.create_subscription(TFMessage, "/tf_static",
                                     lambda m: got.extend(m.transforms), QOS_STATIC)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.add_node(listener)
        deadline = time.monotonic() + wait_s
        while not got and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        node.destroy_node()
        listener.destroy_node()
        return got
    finally:
        rclpy.try_shutdown()


def test_the_antenna_lever_arm_is_a_static_transform_under_the_vessels_prefix(ros_env):
    (tf,) = _static_transforms("/usv1", "antenna_offset_m:=[0.3, 0.1]")
    assert tf.header.frame_id == "usv1/base_link" and tf.child_frame_id == "usv1/gnss"
    t, q = tf.transform.translation, tf.transform.rotation
    assert (t.x, t.y, t.z) == (0.3, 0.1, 0.0) and (q.x, q.y, q.z, q.w) == (0, 0, 0, 1)


def test_a_declared_prefix_and_frame_names_are_used_as_given(ros_env):
    (tf,) = _static_transforms("/", "frame_prefix:=wamv", "antenna_frame_id:=gps_wamv_link",
                               "child_frame_id:=base_link")
    assert (tf.header.frame_id, tf.child_frame_id) == ("wamv/base_link",
                                                       "wamv/gps_wamv_link")
    assert _static_transforms("/usv1", "antenna_frame_id:=''", wait_s=2.0) == []  # '' = none


@pytest.mark.parametrize("namespace,params,child", [
    ("/usv1", [], "usv1/base_link"), ("/", [], "base_link"),
    ("/", ["-p", "frame_prefix:=wamv"], "wamv/base_link")])
def test_the_odometry_names_the_body_frame_tf_names(ros_env, namespace, params, child):
    # REP-105: the odometry's child frame is /tf's odom -> <prefix>base_link, for each node
    # that makes the odometry (the adapters here, the simulator in test_nodes).
    import numpy as np
    import rclpy
    from builtin_interfaces.msg import Time
    from nav_msgs.msg import Odometry

    rclpy.init(args=["--ros-args", "-r", f"__ns:={namespace}", *params])
    try:
        from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode
        from heol_usv_ros.nodes.ned_odometry import NedOdometryNode, enu_odometry

        gnss, ned = GnssOdometryNode(), NedOdometryNode()
        sent = []
        gnss.pub.publish = sent.append
        gnss._publish(Time(sec=1), 1.0, 2.0, 0.0, 0.5, 0.0, np.eye(2) * 1e-4,
                      np.eye(3) * 1e-4, (0.0, 0.0, 0.0, 1.0), 0.0, 1e-4, 1e-4)
        assert sent[0].child_frame_id == child
        assert enu_odometry(Odometry(), "odom", ned.child_frame_id).child_frame_id == child
        gnss.destroy_node()
        ned.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.parametrize("publish_tf", [True, False])
def test_the_adapter_that_makes_the_odometry_publishes_its_transform(ros_env, publish_tf):
    # REP-105: odom -> usv1/base_link on /tf at every odometry gnss_odometry publishes, read
    # back over DDS (publish_tf false: none, where an EKF owns it); ned_odometry the same.
    import numpy as np
    import rclpy
    from builtin_interfaces.msg import Time
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from tf2_msgs.msg import TFMessage

    from heol_usv_ros.nodes.runtime import QOS_PUB

    rclpy.init(args=["--ros-args", "-r", "__ns:=/usv1", "-p", f"publish_tf:={publish_tf}"])
    try:
        from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode
        from heol_usv_ros.nodes.ned_odometry import NedOdometryNode

        gnss, ned = GnssOdometryNode(), NedOdometryNode()
        listener = rclpy.create_node("tf_listener")
        got: list = []
        listener.create_subscription(TFMessage, "/tf", lambda m: got.extend(m.transforms),
                                     QOS_PUB)
        ex = SingleThreadedExecutor()
        for n in (gnss, ned, listener):
            ex.add_node(n)
        deadline = time.monotonic() + (10.0 if publish_tf else 2.0)
        k = 0
        while time.monotonic() < deadline and not (publish_tf and len(got) >= 3):
            k += 1
            gnss._publish(Time(sec=k), 1.0 + k, 2.0, 0.0, 0.5, 0.0, np.eye(2) * 1e-4,
                          np.eye(3) * 1e-4, (0.0, 0.0, 0.0, 1.0), 0.0, 1e-4, 1e-4)
            ex.spin_once(timeout_sec=0.1)
        if not publish_tf:
            assert got == []
            return
        tf = got[-1]
        assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "usv1/base_link")
        assert tf.transform.translation.x == 1.0 + tf.header.stamp.sec
        sent = []
        ned.tf.pub.publish = sent.append
        m = Odometry()
        m.header.frame_id, m.child_frame_id = "odom_ned", "base_link_frd"
        m.pose.pose.orientation.w = 1.0
        ned._on_odom(m)
        (msg,) = sent
        assert msg.transforms[0].child_frame_id == "usv1/base_link"
        for n in (gnss, ned, listener):
            n.destroy_node()
    finally:
        rclpy.try_shutdown()
