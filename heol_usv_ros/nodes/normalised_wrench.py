"""`normalised_wrench` adapter: cmd/surge_force + cmd/yaw_moment -> one normalised wrench.

For drivers that take a single geometry_msgs/WrenchStamped with components in [−1, 1]
(OtterROS, many ESC bridges): force.x = τ_u / `surge_force_max`, torque.z = τ_r /
`yaw_moment_max`, clipped, with the yaw moment's sign turned for an FRD body (`frd: true`,
z down). Published once per odometry stamp, when both commands of that stamp are in (a
command older than `cmd_timeout_s` than the other counts as zero), stamped with it.
"""

from __future__ import annotations

import math
import time

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.contract.frames import normalised
from heol_usv_ros.contract.messages import stamp_to_ns
from heol_usv_ros.nodes.authority import CommandAuthority
from heol_usv_ros.nodes.command_pair import CommandPair
from heol_usv_ros.nodes.command_stamps import CommandStampGate
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_PUB,
    declare_all,
    keep_current,
    result,
    run_node,
    safety_refusal,
    stream_subscription,
)

PARAMS = parameters.NORMALISED_WRENCH
#: [s] a command out within this long: the adapter is commanding (its safety parameters
#: locked, as the armed nodes' are)
COMMANDING_S = 2.0


def normalised_wrench(tau_u: float, tau_r: float, surge_max: float, yaw_max: float,
                      frd: bool) -> tuple[float, float]:
    """(force.x, torque.z) in [−1, 1] for τ_u [N], τ_r [N·m] (τ_r about z up)."""
    return normalised(tau_u, surge_max), normalised(-tau_r if frd else tau_r, yaw_max)


class NormalisedWrenchNode(Node):
    #: its command callbacks read the MessageInfo (authority.CommandAuthority.in_sequence)

    def __init__(self) -> None:
        super().__init__("normalised_wrench", **NODE_OPTIONS)
        v = self.values = declare_all(self, PARAMS)
        self.pair = CommandPair(v["cmd_timeout_s"])
        self.stamps = CommandStampGate(self, v["cmd_timeout_s"], v["max_cmd_lead_s"])
        self._published_at = -math.inf  # monotonic time of the last command out
        # The scale and the timeout bound what reaches the driver: locked while commanding.
        self.add_on_set_parameters_callback(
            lambda params: safety_refusal(params, self.commanding()) or result(True))
        keep_current(self, self.values, self._follow_values)
        self.count = 0
        self.pub = self.create_publisher(WrenchStamped, v["output_topic"], QOS_PUB)
        self.authority = CommandAuthority(self, [topics.SURGE_FORCE.name,
                                                 topics.YAW_MOMENT.name])
        self._resolved = dict(zip(("surge", "yaw"), self.authority.topics))
        stream_subscription(self, WrenchStamped, topics.SURGE_FORCE.name,
                            lambda m, info: self._on_command("surge", m, m.wrench.force.x,
                                                             info))
        stream_subscription(self, WrenchStamped, topics.YAW_MOMENT.name,
                            lambda m, info: self._on_command("yaw", m, m.wrench.torque.z,
                                                             info))
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        self.get_logger().info(
            f"{self._resolved['surge']} / {v['surge_force_max']} N, {self._resolved['yaw']} / "
            f"{v['yaw_moment_max']} N.m -> {self.pub.topic_name} in [-1, 1]"
            + (" (FRD: yaw sign turned)" if v["frd"] else ""))

    def commanding(self) -> bool:
        """Whether a command went out within COMMANDING_S (the driver is being driven)."""
        return time.monotonic() - self._published_at < COMMANDING_S

    def _follow_values(self, values: dict) -> None:
        self.pair.timeout_s = self.stamps.timeout_s = values["cmd_timeout_s"]
        self.stamps.max_lead_s = values["max_cmd_lead_s"]

    def _status(self) -> Status:
        values = {"published": str(self.count),
                  "refused_command_stamps": str(self.stamps.refused)}
        problems = self.authority.problems() + self.stamps.problems()
        if problems:
            return ERROR, "; ".join(problems), values
        if not self.count:
            return WARN, "waiting for cmd/surge_force and cmd/yaw_moment", values
        return OK, "publishing", values

    def _on_command(self, which: str, msg: WrenchStamped, value: float,
                    info: dict | None = None) -> None:
        ns = stamp_to_ns(msg.header.stamp)
        if self.stamps.refusal(self._resolved[which], ns) is not None:
            return  # too far ahead or too old: it changes nothing
        if not self.authority.in_sequence(self._resolved[which], info):
            return  # a second writer: what the commanding one sent stands
        if not self.authority.allowed(self._resolved[which]):
            value = 0.0
        done = self.pair.offer(which, ns, value)
        if done is None:
            return  # the other command of this stamp is on its way
        v = self.values
        out = WrenchStamped()
        out.header = msg.header
        out.wrench.force.x, out.wrench.torque.z = normalised_wrench(
            *done[1:], v["surge_force_max"], v["yaw_moment_max"], v["frd"])
        self.pub.publish(out)
        self.count += 1
        self._published_at = time.monotonic()


def main(args: list[str] | None = None) -> int:
    return run_node(NormalisedWrenchNode, args, message_info=True)


if __name__ == "__main__":
    raise SystemExit(main())
