"""What a node publishes, as a message object: the nodes publish the raw CDR of
`contract.cdr` at the control rate; a test that replaces a publisher's `publish` reads it
back with rclpy's reader (an independent check of those bytes too)."""

from __future__ import annotations

from collections.abc import Callable
from contextlib import contextmanager
from typing import Any

from rclpy.serialization import deserialize_message


def decoded(publisher: Any, sink: Callable[[Any], Any]) -> Callable[[Any], None]:
    """A stand-in for publisher.publish that hands sink a message object."""
    msg_type = publisher.msg_type

    def publish(msg: Any) -> None:
        sink(deserialize_message(msg, msg_type) if isinstance(msg, bytes) else msg)

    return publish


@contextmanager
def captured_guidance(surge: Callable[[Any], Any] | None = None, listened: bool = True):
    """A HEOL guidance node of this process (rclpy initialised by the caller), its command
    publishers captured (the surge force messages to `surge`), subscribers on its command
    topics (so that 'nobody subscribes' is not the story) when `listened`; destroyed after."""
    from geometry_msgs.msg import QuaternionStamped, WrenchStamped

    from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode

    node = GuidanceNode(HEOL)
    try:
        node.pub_surge.publish = decoded(node.pub_surge, surge or (lambda m: None))
        node.pub_heading.publish = decoded(node.pub_heading, lambda m: None)
        if listened:
            node.create_subscription(WrenchStamped, node.pub_surge.topic_name,
                                     lambda m: None, 10)
            node.create_subscription(QuaternionStamped, node.pub_heading.topic_name,
                                     lambda m: None, 10)
        yield node
    finally:
        node.destroy_node()


def ok_shares(diagnostics: list[tuple[float, str, int, str]], since_s: float
              ) -> dict[str, tuple[float, int]]:
    """Per status name, (share of its reports at level OK, how many reports) among the
    (time [s], name, level, message) reports from `since_s` on."""
    levels: dict[str, list[int]] = {}
    for t, name, level, _ in diagnostics:
        if t >= since_s:
            levels.setdefault(name, []).append(level)
    return {name: (sum(v == 0 for v in lv) / len(lv), len(lv)) for name, lv in levels.items()}


def not_ok(diagnostics: list[tuple[float, str, int, str]], since_s: float, name: str
           ) -> list[str]:
    """The distinct messages `name` reported at WARN or ERROR from `since_s` on."""
    return sorted({msg for t, n, level, msg in diagnostics
                   if n == name and t >= since_s and level != 0})
