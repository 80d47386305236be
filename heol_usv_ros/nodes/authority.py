"""Command authority: one commanding node per command topic.

Any process on the DDS domain can publish `cmd/*` or a thruster topic. Without DDS
security (SROS2) a message does not say who sent it (rclpy's MessageInfo carries no
publisher id), so the check is on the graph: the fully qualified names of the nodes that
publish each command topic, read every `period_s` of wall time. While a topic has more
than one, its commands are not applied (the consumer applies zero, the vessel stops
being driven on that axis) and the node reports ERROR; it resumes once one is left. A
restarted node keeps its name, so a crashed predecessor still in discovery is not taken
for an intruder.
"""

from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.node import Node


class CommandAuthority:
    """Watches the publishers of `topic_names` (resolved against `node`)."""

    def __init__(self, node: Node, topic_names: list[str], period_s: float = 0.2):
        self._node = node
        self.topics = [node.resolve_topic_name(t) for t in topic_names]
        self.contested: dict[str, list[str]] = {}
        node.create_timer(period_s, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publishers(self, topic: str) -> list[str]:
        """Fully qualified names of the nodes publishing `topic`."""
        names = set()
        for info in self._node.get_publishers_info_by_topic(topic):
            ns = info.node_namespace.rstrip("/")
            names.add(f"{ns}/{info.node_name}")
        return sorted(names)

    def check(self) -> None:
        log = self._node.get_logger()
        for topic in self.topics:
            names = self.publishers(topic)
            if len(names) > 1:
                if self.contested.get(topic) != names:
                    log.error(f"{topic} has {len(names)} publishing nodes ({', '.join(names)}):"
                              " its commands are not applied until one is left")
                self.contested[topic] = names
            elif topic in self.contested:
                del self.contested[topic]
                log.info(f"{topic}: one publishing node again ({', '.join(names) or 'none'}), "
                         "commands applied")

    def allowed(self, topic: str) -> bool:
        """True unless `topic` (resolved) has more than one publishing node."""
        return topic not in self.contested

    def problems(self) -> list[str]:
        """ERROR lines for /diagnostics."""
        return [f"{t}: {len(n)} publishing nodes ({', '.join(n)}), commands not applied"
                for t, n in self.contested.items()]
