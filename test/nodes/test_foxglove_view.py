"""The vessel live in Foxglove (issue 38): `foxglove_view` under a namespace serves its
channels over the Foxglove WebSocket protocol; a client (as Foxglove connects) sees them
advertised with their schemas and receives the odometry's transform, the tracking error
and F̂ as sent, and the vessel's /diagnostics."""

from __future__ import annotations

import json
import struct
import threading
import time

import pytest

pytest.importorskip("foxglove", reason="foxglove-sdk not installed (.ci/setup installs it)")
websockets = pytest.importorskip("websockets.sync.client")


def _odometry(ns: int, x: float, y: float):
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 10**9)
    m.header.frame_id, m.child_frame_id = "odom", "usv1/base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.w = 1.0
    return m


def test_foxglove_sees_the_vessel_under_its_namespace(ros_env):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    from heol_usv_ros.control.reference import Line, sample_reference
    from heol_usv_ros.nodes.reference_msgs import trajectory_msg
    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    rclpy.init(args=["--ros-args", "-r", "__ns:=/usv1", "-p", "port:=0"])
    stop = threading.Event()
    try:
        from heol_usv_ros.nodes.foxglove_view import FoxgloveViewNode

        view = FoxgloveViewNode()
        src = rclpy.create_node("driver", namespace="/usv1")
        odom = src.create_publisher(Odometry, "odom", 10)
        error = src.create_publisher(Vector3Stamped, "heol/tracking_error", 10)
        fhat = src.create_publisher(Vector3Stamped, "heol/disturbance_estimate", 10)
        diag = src.create_publisher(DiagnosticArray, "/diagnostics", 10)
        # 4001 points, thinned to at most reference_points (2000) poses; published before
        # Foxglove connects (latched): a late client gets it too.
        ref = src.create_publisher(MultiDOFJointTrajectory, "reference/trajectory",
                                   QOS_LATCHED)
        ref.publish(trajectory_msg(sample_reference(Line(0j, 1 + 0j), 40.0, 0.01)))
        ex = SingleThreadedExecutor()
        ex.add_node(view)
        ex.add_node(src)
        spinner = threading.Thread(target=lambda: [ex.spin_once(timeout_sec=0.02)
                                                   for _ in iter(stop.is_set, True)])
        spinner.start()
        with websockets.connect(f"ws://127.0.0.1:{view.port}",
                                subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
            channels = {}
            deadline = time.monotonic() + 10
            while len(channels) < 5 and time.monotonic() < deadline:
                m = json.loads(ws.recv(timeout=5))
                if m["op"] == "advertise":
                    channels.update({c["topic"]: c for c in m["channels"]})
            assert set(channels) == {"/usv1/tf", "/usv1/pose", "/usv1/reference",
                                     "/usv1/heol", "/diagnostics"}
            assert channels["/usv1/tf"]["schemaName"] == "foxglove.FrameTransform"
            assert channels["/usv1/heol"]["encoding"] == "json"
            ids = {c["id"]: topic for topic, c in channels.items()}
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": cid, "channelId": cid} for cid in ids]}))
            got: dict[str, list[bytes]] = {}
            deadline = time.monotonic() + 20
            k = 0
            while time.monotonic() < deadline and not (
                    {"/usv1/tf", "/usv1/heol", "/diagnostics", "/usv1/reference"}
                    <= set(got)):
                k += 1
                ns = 10**9 + k * 20_000_000
                odom.publish(_odometry(ns, 1.5, -2.0))
                f, e = Vector3Stamped(), Vector3Stamped()
                f.vector.x, f.vector.y, f.vector.z = 0.1, -0.2, 1.0
                e.vector.x, e.vector.y, e.vector.z = 0.03, 0.04, 0.05
                fhat.publish(f)
                error.publish(e)
                diag.publish(DiagnosticArray(status=[
                    DiagnosticStatus(name="/usv1/guidance", level=DiagnosticStatus.OK,
                                     message="tracking"),
                    DiagnosticStatus(name="/usv2/guidance", level=DiagnosticStatus.WARN,
                                     message="another vessel's")]))
                try:
                    m = ws.recv(timeout=0.1)
                except TimeoutError:
                    continue
                while True:
                    if isinstance(m, bytes) and m[0] == 1:  # message data
                        sub, _ = struct.unpack_from("<IQ", m, 1)
                        got.setdefault(ids[sub], []).append(m[13:])
                    try:
                        m = ws.recv(timeout=0.01)
                    except TimeoutError:
                        break
        stop.set()
        spinner.join()
        heol = json.loads(got["/usv1/heol"][-1])
        assert (heol["fhat_x"], heol["fhat_y"], heol["fhat_live"]) == (0.1, -0.2, True)
        assert (heol["error_x"], heol["error_y"], heol["error_m"]) == (0.03, 0.04, 0.05)
        names = {json.loads(d)["name"] for d in got["/diagnostics"]}
        assert names == {"/usv1/guidance"}  # the other vessel's left out
        # Protobuf poses, each with its orientation w = 1.0 (field 4 of the quaternion, a
        # double): 4001 points thinned every 3rd (at most 2000): 1334 poses.
        w_one = b"!" + struct.pack("<d", 1.0)
        assert got["/usv1/reference"][-1].count(w_one) == len(range(0, 4001, 3))
        tf = got["/usv1/tf"][-1]
        assert b"usv1/base_link" in tf and b"odom" in tf  # protobuf: the frame names as sent
        view.destroy_node()
        src.destroy_node()
    finally:
        stop.set()
        rclpy.try_shutdown()
