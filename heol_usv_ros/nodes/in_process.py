"""In-process delivery between the nodes of one process (the `controllers` executable).

rclpy has no intra-process communication: three nodes in one process still hand each
other every message through the middleware (serialised, looped back, deserialised once
per subscription). `share(nodes)`, called once the nodes are built and before they join an
executor, rewires what stays inside the process:

- a topic published *and* subscribed here: each local publisher, after publishing on DDS
  as before (recorder, drivers, other processes), calls the local subscribers' callbacks
  with the same message object; their DDS subscriptions are destroyed;
- a topic only subscribed here (odometry, /clock): one DDS subscription per topic, type
  and QoS, whose callback calls every local one in turn.

Callbacks run in the order the nodes were built (guidance, autopilot, allocator), so a
stage still gets its inputs in the order a separate node would see them arrive. What a
publisher publishes (the raw CDR of `contract.cdr`, or a message object) reaches each local
reader in the form it reads: a `runtime.Decoding` callback takes either, another raw one
gets bytes, a plain one a message object (converted by rclpy where they differ). Only
volatile subscriptions on a local topic, plain or `Decoding`, are rewired; a latched topic and
a topic whose local subscribers differ in type are left on DDS. A second, foreign
publisher on a rewired topic is no longer heard message by message here; the graph check
(`authority.CommandAuthority`, publishers by node name) still reports it and stops that
axis after its grace time. Messages delivered this way are shared: callbacks read them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message

from heol_usv_ros.nodes.runtime import Decoding, takes_info

#: Topic (fully qualified) -> readers served in-process in this process: they no longer
#: show on the graph, and `health.has_listener` must still count them.
LOCAL_READERS: dict[str, int] = {}


def local_readers(topic: str) -> int:
    """How many of this process's subscriptions to `topic` are served in-process."""
    return LOCAL_READERS.get(topic, 0)


def _qos_key(qos) -> tuple:
    return (qos.history, qos.depth, qos.reliability, qos.durability)


def _fan_out(callbacks: list[Callable[[Any], None]]) -> Callable[[Any], None]:
    if len(callbacks) == 1:
        return callbacks[0]

    def deliver(msg: Any) -> None:
        for callback in callbacks:
            callback(msg)

    return deliver


def _reader(sub: Any) -> Callable[[Any], None]:
    """The callback of a local subscription, taking what a local publisher publishes."""
    callback = sub.callback
    if isinstance(callback, Decoding):
        return callback
    msg_type = sub.msg_type
    if sub.raw:
        return lambda msg: callback(msg if isinstance(msg, bytes)
                                    else bytes(serialize_message(msg)))
    return lambda msg: callback(deserialize_message(msg, msg_type)
                                if isinstance(msg, bytes) else msg)


def _publish_locally(publisher, deliver: Callable[[Any], None]) -> None:
    dds_publish = publisher.publish

    def publish(msg: Any) -> None:
        dds_publish(msg)
        deliver(msg)

    publisher.publish = publish


def share(nodes: list[Node]) -> dict[str, int]:
    """Rewire the subscriptions of `nodes` (see the module); returns, per topic, how many
    DDS subscriptions were replaced by in-process delivery."""
    subs: dict[tuple, list[tuple[Node, Any]]] = {}
    for node in nodes:
        for sub in list(node.subscriptions):
            if takes_info(sub.callback):  # wants its MessageInfo: DDS
                continue
            key = (sub.topic_name, sub.msg_type, bool(sub.raw), _qos_key(sub.qos_profile))
            subs.setdefault(key, []).append((node, sub))
    pubs: dict[str, list[Any]] = {}
    for node in nodes:
        for pub in node.publishers:
            pubs.setdefault(pub.topic_name, []).append(pub)
    replaced: dict[str, int] = {}
    local_topics: dict[str, list[tuple[tuple, list[tuple[Node, Any]]]]] = {}
    for key, group in subs.items():
        topic, msg_type, raw, _ = key
        local = [p for p in pubs.get(topic, []) if p.msg_type is msg_type]
        if local and (not raw or all(isinstance(s.callback, Decoding) for _, s in group)) \
                and all(s.qos_profile.durability == DurabilityPolicy.VOLATILE for _, s in group):
            local_topics.setdefault(topic, []).append((key, group))
        elif len(group) > 1:  # one DDS subscription for every local reader
            keep = group[0][1]
            callbacks = [s.callback for _, s in group]
            if all(type(c) is Decoding for c in callbacks):  # the message is read once
                first = callbacks[0]
                keep.callback = Decoding(first.node, first.topic, first.decode,
                                         _fan_out([c.callback for c in callbacks]))
            else:
                keep.callback = _fan_out(callbacks)
            for node, sub in group[1:]:
                node.destroy_subscription(sub)
            replaced[topic] = replaced.get(topic, 0) + len(group) - 1
    for topic, groups in local_topics.items():
        if len(groups) > 1:  # readers of one topic that disagree on QoS: left on DDS
            continue
        _, group = groups[0]
        deliver = _fan_out([_reader(s) for _, s in group])
        for pub in pubs[topic]:
            _publish_locally(pub, deliver)
        for node, sub in group:
            node.destroy_subscription(sub)
        replaced[topic] = replaced.get(topic, 0) + len(group)
        LOCAL_READERS[topic] = LOCAL_READERS.get(topic, 0) + len(group)
    return replaced
