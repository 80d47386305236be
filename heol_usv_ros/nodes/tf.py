"""/tf and /tf_static as REP-105 has them, from the nodes that know a frame: odom →
<prefix>base_link at every odometry sample from the node that makes the odometry
(gnss_odometry, ned_odometry; the viewer where the driver makes it), gnss_odometry's static
base_link → antenna from its declared lever arm. tf2_msgs is not in the PyPI wheels (`.ci/setup`
builds it from interfaces/tf2_msgs; a full install has ros-jazzy-tf2-msgs): without it
`TFMessage` is None and the nodes say so once. tf2_ros (its broadcasters) is not in the
wheels either: the messages are published directly, with tf2_ros' QoS."""

from __future__ import annotations

from geometry_msgs.msg import TransformStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from heol_usv_ros.nodes.runtime import QOS_PUB

try:  # not in the PyPI wheels; on a full Jazzy install with ros-jazzy-tf2-msgs
    from tf2_msgs.msg import TFMessage
except ImportError:  # pragma: no cover - depends on the install
    TFMessage = None

#: tf2_ros' StaticTransformBroadcaster: reliable, transient local, the one message kept
QOS_STATIC = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)


def frame_prefix(namespace: str, given: str) -> str:
    """The body frame prefix: `given`, or the namespace ('/usv1' -> 'usv1/', '/' -> '')."""
    if given:
        return given if given.endswith("/") else given + "/"
    ns = namespace.strip("/")
    return f"{ns}/" if ns else ""


def body_frame(namespace: str, prefix: str, child: str) -> str:
    """The body frame as /tf, the odometry and the viewers name it: `child` under
    `frame_prefix(namespace, prefix)` ('/usv1', '', 'base_link' -> 'usv1/base_link')."""
    return frame_prefix(namespace, prefix) + child


def static_transform(node: Node, parent: str, child: str,
                     translation: tuple[float, float, float]):
    """Publish parent → child (translation [m] in parent, no rotation) on /tf_static,
    latched; the publisher (None without tf2_msgs), to keep alive with the node."""
    if TFMessage is None:
        node.get_logger().warn(f"tf2_msgs is not installed: no /tf_static {parent} -> "
                               f"{child} (install ros-jazzy-tf2-msgs)")
        return None
    tf = TransformStamped()
    tf.header.stamp = node.get_clock().now().to_msg()
    tf.header.frame_id, tf.child_frame_id = parent, child
    tf.transform.translation.x, tf.transform.translation.y, tf.transform.translation.z = \
        translation
    tf.transform.rotation.w = 1.0
    pub = node.create_publisher(TFMessage, "/tf_static", QOS_STATIC)
    pub.publish(TFMessage(transforms=[tf]))
    return pub


class OdometryTransform:
    """odom → child at every odometry sample, on /tf (`publish(odometry)`); does nothing
    without tf2_msgs (said once, at start) or when `enabled` is false."""

    def __init__(self, node: Node, child: str, enabled: bool = True):
        self.child = child
        self.pub = (node.create_publisher(TFMessage, "/tf", QOS_PUB)
                    if TFMessage is not None and enabled else None)
        if enabled and self.pub is None:
            node.get_logger().warn("tf2_msgs is not installed: no /tf (install "
                                   "ros-jazzy-tf2-msgs)")

    def publish(self, msg) -> None:
        """The transform of the nav_msgs/Odometry `msg` (its stamp, world frame, pose)."""
        if self.pub is None:
            return
        pose = msg.pose.pose
        tf = TransformStamped()
        tf.header.stamp, tf.header.frame_id = msg.header.stamp, msg.header.frame_id or "odom"
        tf.child_frame_id = self.child
        tf.transform.translation.x = pose.position.x
        tf.transform.translation.y = pose.position.y
        tf.transform.translation.z = pose.position.z
        tf.transform.rotation = pose.orientation
        self.pub.publish(TFMessage(transforms=[tf]))
