"""`viewer` node: what RViz and Foxglove need to see a vessel against its reference.

Subscribes `odom`, `heol/tracking_error` (e = ζ* − ζ, so the reference point is ζ + e) and
`heol/disturbance_estimate` (F̂). Publishes
- `/tf`: odom → <prefix>base_link at every odometry sample (tf2_msgs/TFMessage; when
  tf2_msgs is not installed, as with the PyPI wheels, it says so once and publishes the rest),
- `viewer/track` (nav_msgs/Path): the travelled track, one pose per `track_period_s`,
- `viewer/markers` (visualization_msgs/MarkerArray): the vessel (arrow along the bow), the
  reference point (sphere) and F̂ (arrow from the vessel, `fhat_scale` metres per m/s²),
- `viewer/fix` (sensor_msgs/NavSatFix, one per `track_period_s`): the vessel in WGS-84,
  from the one datum `gnss/datum` the GNSS adapter publishes (what Foxglove's Map panel
  shows; nothing before a datum has come).
In a fleet each vessel's viewer runs in its namespace and prefixes its body frame with it
(`usv1/base_link`); the world frame (`odom`) is shared, as the simulator's vessels share it.
"""

from __future__ import annotations

from collections import deque

from geometry_msgs.msg import Point, PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from sensor_msgs.msg import NavSatFix, NavSatStatus
from visualization_msgs.msg import Marker, MarkerArray

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.geodesy import Datum, fix_of_enu, fix_out_of_range
from heol_usv_ros.contract.messages import stamp_to_ns
from heol_usv_ros.nodes.diagnostics import OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_LATCHED,
    QOS_PUB,
    declare_all,
    keep_current,
    run_node,
    stream_subscription,
)
from heol_usv_ros.nodes.tf import OdometryTransform, frame_prefix

PARAMS = parameters.VIEWER
TRACK, MARKERS, FIX = "viewer/track", "viewer/markers", "viewer/fix"


class ViewerNode(Node):
    def __init__(self) -> None:
        super().__init__("viewer", **NODE_OPTIONS)
        v = self.values = declare_all(self, PARAMS)
        keep_current(self, self.values)  # the periods and fhat_scale are read as they go
        self.prefix = frame_prefix(self.get_namespace(), v["frame_prefix"])
        self.child = self.prefix + v["child_frame_id"]
        self.track = Path()
        self._poses: deque[PoseStamped] = deque(maxlen=int(v["track_length"]))
        self._last_track_ns: int | None = None
        self._last_markers_ns: int | None = None
        self._error = self._fhat = None
        self.count = 0
        self.tf = OdometryTransform(self, self.child, v["publish_tf"])
        self.pub_tf = self.tf.pub
        self.pub_track = self.create_publisher(Path, TRACK, QOS_LATCHED)
        self.pub_markers = self.create_publisher(MarkerArray, MARKERS, QOS_PUB)
        self.pub_fix = self.create_publisher(NavSatFix, FIX, QOS_PUB)
        self.datum: Datum | None = None
        self.create_subscription(NavSatFix, topics.DATUM.name, self._on_datum, QOS_LATCHED)
        stream_subscription(self, Odometry, topics.ODOM.name, self._on_odom)
        stream_subscription(self, Vector3Stamped, topics.TRACKING_ERROR.name,
                            lambda m: setattr(self, "_error", m.vector))
        stream_subscription(self, Vector3Stamped, topics.F_HAT.name,
                            lambda m: setattr(self, "_fhat", m.vector))
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        self.get_logger().info(f"{self.resolve_topic_name(topics.ODOM.name)} -> "
                               f"{'/tf (' + self.child + '), ' if self.pub_tf else ''}"
                               f"{self.pub_track.topic_name}, {self.pub_markers.topic_name}")

    def _on_datum(self, msg: NavSatFix) -> None:
        bad = fix_out_of_range(msg.latitude, msg.longitude, msg.altitude)
        if bad is not None:
            throttled(self.get_logger(), "error", f"{topics.DATUM.name} refused: {bad}", 5.0)
            return
        self.datum = Datum(msg.latitude, msg.longitude, msg.altitude)

    def _fix(self, msg: Odometry) -> NavSatFix:
        """The odometry's position in WGS-84 at the datum."""
        p = msg.pose.pose.position
        fix = NavSatFix()
        fix.header.stamp, fix.header.frame_id = msg.header.stamp, self.child
        fix.status.status = NavSatStatus.STATUS_FIX
        fix.latitude, fix.longitude, fix.altitude = fix_of_enu(p.x, p.y, p.z, self.datum)
        fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        return fix

    def _status(self) -> Status:
        values = {"odometry": str(self.count), "tf": str(self.pub_tf is not None),
                  "datum": "" if self.datum is None else str(tuple(self.datum))}
        if self.count == 0:
            return WARN, "waiting for odometry", values
        return OK, "publishing", values

    def _on_odom(self, msg: Odometry) -> None:
        self.count += 1
        ns = stamp_to_ns(msg.header.stamp)
        pose = msg.pose.pose
        self.tf.publish(msg)
        v = self.values
        if self._last_track_ns is None or ns - self._last_track_ns >= v["track_period_s"] * 1e9 \
                or ns < self._last_track_ns:
            self._last_track_ns = ns
            ps = PoseStamped()
            ps.header, ps.pose = msg.header, pose
            self._poses.append(ps)
            self.track.header = msg.header
            self.track.poses = list(self._poses)
            self.pub_track.publish(self.track)
            if self.datum is not None:
                self.pub_fix.publish(self._fix(msg))
        if self._last_markers_ns is None or ns - self._last_markers_ns >= \
                v["markers_period_s"] * 1e9 or ns < self._last_markers_ns:
            self._last_markers_ns = ns
            self.pub_markers.publish(self._markers(msg))

    def _markers(self, msg: Odometry) -> MarkerArray:
        pose = msg.pose.pose
        ns = self.prefix.rstrip("/") or "vessel"
        vessel = Marker(header=msg.header, ns=ns, id=0, type=Marker.ARROW,
                        action=Marker.ADD)
        vessel.pose = pose
        vessel.scale.x, vessel.scale.y, vessel.scale.z = 2.0, 0.6, 0.4
        vessel.color.r, vessel.color.g, vessel.color.b, vessel.color.a = 0.1, 0.4, 0.9, 1.0
        out = [vessel]
        p = pose.position
        if self._error is not None:
            ref = Marker(header=msg.header, ns=ns, id=1, type=Marker.SPHERE, action=Marker.ADD)
            ref.pose.position.x, ref.pose.position.y = p.x + self._error.x, p.y + self._error.y
            ref.pose.orientation.w = 1.0
            ref.scale.x = ref.scale.y = ref.scale.z = 0.4
            ref.color.r, ref.color.g, ref.color.b, ref.color.a = 0.9, 0.2, 0.1, 1.0
            out.append(ref)
        if self._fhat is not None:
            k = self.values["fhat_scale"]
            arrow = Marker(header=msg.header, ns=ns, id=2, type=Marker.ARROW,
                           action=Marker.ADD)
            arrow.points = [Point(x=p.x, y=p.y, z=0.5),
                            Point(x=p.x + k * self._fhat.x, y=p.y + k * self._fhat.y, z=0.5)]
            arrow.pose.orientation.w = 1.0
            arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.1, 0.25, 0.3
            arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 1.0, 0.8, 0.0, 1.0
            out.append(arrow)
        return MarkerArray(markers=out)


def main(args: list[str] | None = None) -> int:
    return run_node(ViewerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
