"""The controllers executable serves its own nodes in-process (`nodes/in_process.py`)."""

from __future__ import annotations

from published import decoded


def test_controllers_read_odometry_once_and_hand_stages_their_inputs_in_process(ros_env):
    import rclpy
    from geometry_msgs.msg import QuaternionStamped, WrenchStamped
    from nav_msgs.msg import Odometry

    from heol_usv_ros.contract import cdr
    from heol_usv_ros.model.thrusters import allocate
    from heol_usv_ros.nodes import in_process
    from heol_usv_ros.nodes.composed import controller_nodes
    from heol_usv_ros.nodes.health import has_listener

    in_process.LOCAL_READERS.clear()
    rclpy.init(args=["--ros-args", "-p", "controllers:vessels:=['usv1', 'usv2']", "-p",
                     "controllers:allocator:=true", "-p", "use_sim_time:=true"])
    nodes = controller_nodes()
    try:
        by_name = {n.get_fully_qualified_name(): n for n in nodes}

        def readers(topic: str) -> int:
            return sum(s.topic_name == topic for n in nodes for s in n.subscriptions)

        # Each vessel's odometry: one DDS reader for guidance and autopilot; what one
        # stage publishes for another has none left here, and is still published.
        for v in ("usv1", "usv2"):
            assert readers(f"/{v}/odom") == 1
            for topic in ("cmd/heading", "cmd/surge_force"):
                assert readers(f"/{v}/{topic}") == 0, topic
            assert in_process.local_readers(f"/{v}/cmd/heading") == 1  # the autopilot
            # The allocator's yaw moment in-process; the guidance's raw reader (it only
            # notes that the autopilot is alive) stays on DDS.
            assert in_process.local_readers(f"/{v}/cmd/yaw_moment") == 1
            assert readers(f"/{v}/cmd/yaw_moment") == 1
            assert has_listener(by_name[f"/{v}/guidance"], f"/{v}/cmd/heading")
        # One /clock reader per kind for the whole process (rclpy's time source, Health's).
        assert readers("/clock") <= 2

        # The shared reader hands a sample to both stages of its vessel, not the other's.
        odom = Odometry()
        odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
        odom.header.stamp.sec = 7
        odom.pose.pose.orientation.w = 1.0
        shared = next(s for n in nodes for s in n.subscriptions if s.topic_name == "/usv1/odom")
        autopilot1, autopilot2 = by_name["/usv1/autopilot"], by_name["/usv2/autopilot"]
        autopilot1.health.odometry = lambda: True  # take the sample as if armed
        shared.callback(odom)
        assert 7 * 10**9 in autopilot1._odom and not autopilot2._odom
        # The guidance's heading reaches the autopilot through the publisher itself.
        heading = QuaternionStamped()
        heading.header.stamp.sec = 7
        heading.quaternion.w = 1.0
        by_name["/usv1/guidance"].pub_heading.publish(heading)
        assert autopilot1._psi_ref_ns == 7 * 10**9 and autopilot2._psi_ref_ns is None
        # Surge and yaw moment reach the allocator, which pairs them by stamp and allocates.
        allocator = by_name["/usv1/allocator"]
        sent = []
        allocator.pub_command.publish = decoded(allocator.pub_command, sent.append)
        surge, yaw = WrenchStamped(), WrenchStamped()
        surge.header.stamp.sec = yaw.header.stamp.sec = 7
        surge.wrench.force.x, yaw.wrench.torque.z = 10.0, 3.0
        by_name["/usv1/guidance"].pub_surge.publish(surge)
        autopilot1.pub.publish(yaw)
        assert len(sent) == 1 and sent[0].header.stamp.sec == 7
        assert list(sent[0].effort) == list(allocate(10.0, 3.0, allocator.thrusters))
        # What the nodes publish at the control rate, raw CDR (`contract.cdr`), takes the
        # same ways: the shared odometry reader reads it once, the stages get their views.
        ns = 8 * 10**9
        shared.callback(cdr.odometry(ns, "odom", "base_link", (0.0, 0.0, 0.0),
                                     (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0, 0.0, 0.25)))
        assert autopilot1._odom[ns][1] == 0.25
        by_name["/usv1/guidance"].pub_heading.publish(
            cdr.quaternion_stamped(ns, "odom", (0.0, 0.0, 0.0, 1.0)))
        assert autopilot1._psi_ref_ns == ns
        # (the next step's stamp, which no odometry had: the stages answered 8 s themselves)
        ns = 8 * 10**9 + 10_000_000
        autopilot1.pub.publish(cdr.wrench_stamped(ns, "base_link", (0.0,) * 3, (0.0, 0.0, -2.0)))
        by_name["/usv1/guidance"].pub_surge.publish(
            cdr.wrench_stamped(ns, "base_link", (20.0, 0.0, 0.0), (0.0,) * 3))
        assert (sent[-1].header.stamp.sec, sent[-1].header.stamp.nanosec) == (8, 10_000_000)
        assert list(sent[-1].effort) == list(allocate(20.0, -2.0, allocator.thrusters))
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        in_process.LOCAL_READERS.clear()
