"""`foxglove_view` node: the vessel live in Foxglove, with no bridge to install.

A Foxglove WebSocket server (the foxglove-sdk package, `pip install foxglove-sdk`; on a
full ROS install foxglove_bridge serves every topic instead) carrying what an operator
looks at, for the vessel of the node's namespace:
- `<ns>/tf` (foxglove.FrameTransform): odom → <prefix>base_link at every odometry sample;
- `<ns>/pose` (foxglove.PoseInFrame): the vessel in odom;
- `<ns>/reference` (foxglove.PosesInFrame): the reference path, as each reference comes;
- `<ns>/heol` (JSON): F̂ [m/s²] and whether it is live, the tracking error e = ζ* − ζ [m];
- `/diagnostics` (JSON): each of the vessel's /diagnostics statuses (name, level, message).
Open Foxglove, "Open connection", ws://HOST:PORT (the node logs it).
"""

from __future__ import annotations

import json
import math
import struct

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heol_usv_ros.contract import cdr, parameters, topics
from heol_usv_ros.contract.messages import stamp_to_ns
from heol_usv_ros.nodes.diagnostics import level_number
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_LATCHED,
    declare_all,
    run_node,
    stream_subscription,
)
from heol_usv_ros.nodes.tf import body_frame
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.FOXGLOVE_VIEW
#: The JSON schema of the `<ns>/heol` channel.
HEOL_SCHEMA = {"type": "object", "properties": {
    "stamp_s": {"type": "number"}, "fhat_x": {"type": "number"},
    "fhat_y": {"type": "number"}, "fhat_live": {"type": "boolean"},
    "error_x": {"type": "number"}, "error_y": {"type": "number"},
    "error_m": {"type": "number"}}}
DIAGNOSTICS_SCHEMA = {"type": "object", "properties": {
    "name": {"type": "string"}, "level": {"type": "integer"}, "message": {"type": "string"},
    "values": {"type": "object"}}}


def _timestamp(ns: int):
    from foxglove.messages import Timestamp

    return Timestamp(sec=ns // 10**9, nsec=ns % 10**9)


class FoxgloveViewNode(Node):
    def __init__(self) -> None:
        super().__init__("foxglove_view", **NODE_OPTIONS)
        v = self.values = declare_all(self, PARAMS)
        try:
            import foxglove
            from foxglove.channels import (
                FrameTransformChannel,
                PoseInFrameChannel,
                PosesInFrameChannel,
            )
        except ImportError:
            raise ConfigError("foxglove_view: foxglove-sdk is not installed (pip install "
                              "foxglove-sdk; or foxglove_bridge on a full ROS install)"
                              ) from None
        ns = self.get_namespace().rstrip("/")
        self.child = body_frame(self.get_namespace(), v["frame_prefix"], v["child_frame_id"])
        #: the last reference path sent: a client subscribing later gets it (the ROS
        #: topic is latched; Foxglove sends only to clients subscribed at the time)
        self._last_reference = None
        node = self

        class LateSubscriber(foxglove.ServerListener):
            def on_subscribe(self, client, channel) -> None:
                if channel.topic == f"{ns}/reference" and node._last_reference is not None:
                    node.reference.log(node._last_reference)

        try:
            self.server = foxglove.start_server(name=f"heol_usv_ros {ns or '/'}",
                                                host=v["host"], port=v["port"],
                                                server_listener=LateSubscriber())
        except Exception as exc:  # the SDK raises its own types (address in use, ...)
            raise ConfigError(f"foxglove_view: no server on {v['host']}:{v['port']}: "
                              f"{exc}") from None
        self.port = self.server.port
        self.tf = FrameTransformChannel(f"{ns}/tf")
        self.pose = PoseInFrameChannel(f"{ns}/pose")
        self.reference = PosesInFrameChannel(f"{ns}/reference")
        self.heol = foxglove.Channel(f"{ns}/heol", schema=HEOL_SCHEMA, message_encoding="json")
        self.diag = foxglove.Channel("/diagnostics", schema=DIAGNOSTICS_SCHEMA,
                                     message_encoding="json")
        self._fhat: tuple[float, float, bool] | None = None
        stream_subscription(self, Odometry, topics.ODOM.name, self._on_odom, view=True)
        stream_subscription(self, Vector3Stamped, topics.F_HAT.name, self._on_fhat, view=True)
        stream_subscription(self, Vector3Stamped, topics.TRACKING_ERROR.name, self._on_error,
                            view=True)
        self.create_subscription(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                 self._on_reference, QOS_LATCHED, raw=True)
        self.create_subscription(DiagnosticArray, "/diagnostics", self._on_diagnostics, 50)
        self._ns = ns
        self.get_logger().info(f"Foxglove: open connection ws://{v['host']}:{self.port} "
                               f"(channels {ns}/tf, {ns}/pose, {ns}/reference, {ns}/heol, "
                               "/diagnostics)")

    def _on_odom(self, msg) -> None:
        from foxglove.messages import FrameTransform, Pose, PoseInFrame, Quaternion, Vector3

        ns = stamp_to_ns(msg.header.stamp)
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        if not all(map(math.isfinite, (p.x, p.y, p.z, q.x, q.y, q.z, q.w))):
            return
        t, rot = Vector3(x=p.x, y=p.y, z=p.z), Quaternion(x=q.x, y=q.y, z=q.z, w=q.w)
        world = msg.header.frame_id or "odom"
        self.tf.log(FrameTransform(timestamp=_timestamp(ns), parent_frame_id=world,
                                   child_frame_id=self.child, translation=t, rotation=rot))
        self.pose.log(PoseInFrame(timestamp=_timestamp(ns), frame_id=world,
                                  pose=Pose(position=t, orientation=rot)))

    def _on_fhat(self, msg) -> None:
        self._fhat = (msg.vector.x, msg.vector.y, msg.vector.z > 0.5)

    def _on_error(self, msg) -> None:
        e = msg.vector
        fx, fy, live = self._fhat or (math.nan, math.nan, False)
        values = {"stamp_s": stamp_to_ns(msg.header.stamp) * 1e-9, "fhat_x": fx,
                  "fhat_y": fy, "fhat_live": live, "error_x": e.x, "error_y": e.y,
                  "error_m": e.z}
        if all(math.isfinite(x) for x in (e.x, e.y, e.z)):
            self.heol.log(json.dumps({k: (None if isinstance(x, float) and not
                                          math.isfinite(x) else x)
                                      for k, x in values.items()}))

    def _on_reference(self, data: bytes) -> None:
        from foxglove.messages import Pose, PosesInFrame, Quaternion, Vector3

        try:
            arrays = cdr.trajectory_arrays(data)
        except (ValueError, struct.error):
            return  # a layout the fast reader does not take: the path is not shown
        n = len(arrays.p)
        step = max(1, math.ceil(n / self.values["reference_points"]))
        points = arrays.p[::step]
        ns = round(arrays.stamp_s * 1e9)
        self._last_reference = PosesInFrame(
            timestamp=_timestamp(ns), frame_id=arrays.frame_id or "odom",
            poses=[Pose(position=Vector3(x=float(z.real), y=float(z.imag), z=0.0),
                        orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
                   for z in points])
        self.reference.log(self._last_reference)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if self._ns and not st.name.startswith(self._ns + "/"):
                continue  # another vessel's
            self.diag.log(json.dumps({"name": st.name, "level": level_number(st.level),
                                      "message": st.message,
                                      "values": {kv.key: kv.value for kv in st.values}}))

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(FoxgloveViewNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
