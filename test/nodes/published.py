"""What a node publishes, as a message object: the nodes publish the raw CDR of
`contract.cdr` at the control rate; a test that replaces a publisher's `publish` reads it
back with rclpy's reader (an independent check of those bytes too)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.serialization import deserialize_message


def decoded(publisher: Any, sink: Callable[[Any], Any]) -> Callable[[Any], None]:
    """A stand-in for publisher.publish that hands sink a message object."""
    msg_type = publisher.msg_type

    def publish(msg: Any) -> None:
        sink(deserialize_message(msg, msg_type) if isinstance(msg, bytes) else msg)

    return publish
