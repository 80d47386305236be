"""Command authority: one commanding node per command topic.

Any process on the DDS domain can publish `cmd/*` or a thruster topic. Without DDS
security (SROS2) a message does not say who sent it (rclpy's MessageInfo on Jazzy carries
timestamps and sequence numbers, no publisher gid), so two checks:

- per message (`in_sequence`): each writer numbers its messages from 1. A message whose
  publication sequence number is not after the last one taken, while that writer is
  alive (a message within `silence_s`), comes from a second writer: it is dropped (the
  propellers keep what the trusted writer sent) and reported, from its first message. A
  restarted node's new writer is taken once its predecessor has been silent `silence_s`.
- on the graph: the fully qualified names of the nodes that publish each command topic,
  read every `period_s` of wall time. A topic with more than one is reported (ERROR) at
  once; once it has had more than one for `grace_s`, its commands are not applied (the
  consumer applies zero, the vessel stops being driven on that axis) until one is left.
  A short-lived intruder is dropped message by message and never stops the vessel; a
  lasting one (say, one whose writer numbers beyond the commanding one's) does. A
  restarted node keeps its name, so a crashed predecessor still in discovery is not
  taken for an intruder. A writer that numbers ahead of the commanding one (an intruder
  that has sent more, named like the commanding node or not) is refused: while a topic
  has more than one writer, a message is taken only when it follows the last one taken
  within `SEQUENCE_WINDOW` (the commanding writer's next, a few lost at most). Should one
  be taken all the same (numbered just ahead), the commanding one's next is out of
  sequence: that topic's commands stop being applied at once and stay stopped while it
  has more than one writer (there is no telling which writer is which), not for a
  report's 2 s (an intruder at 300 Hz numbering ahead drove the propellers after them).
- A writer whose node name is not discovered yet (`_NODE_NAME_UNKNOWN_`) is no second
  node: its name comes with the next graph read (it stopped every command for 3 s).

What it cannot stop: a process that is the one writer from the start, or that takes
over while the commanding writer is silent for `silence_s` (a restart looks the same);
SROS2 (doc/safety.md) authenticates writers.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from heol_usv_ros.nodes.log import throttled

#: The node name rmw reports for an endpoint whose participant is not discovered yet.
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
#: While a topic has several writers, a message is taken only within this many sequence
#: numbers after the last one taken (the commanding writer's next, a few lost at most).
SEQUENCE_WINDOW = 5


def _node_names(infos) -> list[str]:
    """Fully qualified node names of a topic's endpoints (TopicEndpointInfo), once each;
    an endpoint whose node is not discovered yet is left out."""
    return sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in infos
                   if i.node_name != UNKNOWN_NODE})


class CommandAuthority:
    """Watches the publishers of `topic_names` (resolved against `node`)."""

    #: how long [s] a second writer's refusal stays reported on /diagnostics
    REPORT_S = 2.0

    def __init__(self, node: Node, topic_names: list[str], period_s: float = 0.2,
                 silence_s: float = 0.5, grace_s: float = 1.0):
        self._node = node
        self.topics = [node.resolve_topic_name(t) for t in topic_names]
        self.contested: dict[str, list[str]] = {}
        self._contested_since: dict[str, float] = {}
        self.grace_s = grace_s
        self.silence_s = silence_s
        #: topic: (sequence, monotonic time, the sequence taken before it)
        self._taken: dict[str, tuple[int, float, int]] = {}
        #: topic: monotonic time a writer numbering ahead overtook the one taken
        self.taken_over: dict[str, float] = {}
        #: topic: (monotonic time, refused sequence, trusted sequence) of the last refusal
        self.intruded: dict[str, tuple[float, int, int]] = {}
        self.refused = 0
        self._counts: dict[str, tuple[int, int]] = {}  # topic: (publishers, their nodes)
        node.create_timer(period_s, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def publishers(self, topic: str) -> list[str]:
        """Fully qualified names of the nodes publishing `topic`."""
        return _node_names(self._node.get_publishers_info_by_topic(topic))

    def check(self) -> None:
        log = self._node.get_logger()
        now = time.monotonic()
        for topic in self.topics:
            infos = self._node.get_publishers_info_by_topic(topic)
            names = _node_names(infos)
            # The writer taken was overtaken by one numbering ahead (`in_sequence`): no
            # telling which is the commanding one, whatever their names, as long as there
            # are two.
            if topic in self.taken_over and len(infos) <= 1:
                del self.taken_over[topic]
                log.info(f"{topic}: one writer again: its commands are applied")
            taken_over = topic in self.taken_over
            if len(names) > 1 or taken_over:
                if len(names) == 1 and len(infos) > 1:
                    names = [f"{names[0]} ({len(infos)} writers)"]
                if self.contested.get(topic) != names:
                    log.error(f"{topic}: {', '.join(names)}, a second writer numbering ahead "
                              "of the commanding one: its commands are not applied"
                              if taken_over else
                              f"{topic} has {len(names)} publishing nodes ({', '.join(names)}):"
                              f" its commands are not applied if it lasts {self.grace_s} s")
                self.contested[topic] = names
                if taken_over:  # at once: the one driving may be the intruder
                    self._contested_since[topic] = now - 2 * self.grace_s
                self._contested_since.setdefault(topic, now)
            elif topic in self.contested:
                del self.contested[topic]
                del self._contested_since[topic]
                log.info(f"{topic}: one publishing node again ({', '.join(names) or 'none'}), "
                         "commands applied")

    def single_writer(self, topic: str) -> bool:
        """False while `topic` (resolved) has publishers of more than one node, read now
        (for a consumer without MessageInfo: drop the message). DDS delivers data only from
        a writer already discovered, so the graph shows a new writer's node by its first
        message; the count (12 µs) is read on every call, the names (95 µs) when it
        changes."""
        count = self._node.count_publishers(topic)
        seen = self._counts.get(topic)
        if seen is None or seen[0] != count:
            seen = self._counts[topic] = (count, len(self.publishers(topic)))
        if seen[1] > 1:
            self.refused += 1
            return False
        return True

    def in_sequence(self, topic: str, info: Mapping[str, Any] | None) -> bool:
        """False for a message of `topic` (resolved) from a second writer: drop it."""
        seq = (info or {}).get("publication_sequence_number")
        if not seq:  # the rmw does not number them: the graph check alone
            return True
        now = time.monotonic()
        last = self._taken.get(topic)
        alive = last is not None and now - last[1] < self.silence_s
        if alive and seq > last[0] + SEQUENCE_WINDOW and self._writers(topic) > 1:
            # Another writer numbering ahead: not taken (the commanding one goes on).
            self.refused += 1
            self.intruded[topic] = (now, seq, last[0])
            throttled(self._node.get_logger(), "error",
                      f"{topic}: a message from a second writer numbering ahead "
                      f"(publication sequence {seq}, the commanding one is at {last[0]}): "
                      "dropped", 1.0)
            return False
        if alive and seq <= last[0]:
            self.refused += 1
            self.intruded[topic] = (now, seq, last[0])
            throttled(self._node.get_logger(), "error",
                      f"{topic}: a message from a second writer (publication sequence "
                      f"{seq}, the commanding one is at {last[0]}): dropped", 1.0)
            if seq > last[2]:
                # It goes on from before the last message taken: that one came from a
                # writer numbering ahead, which has overtaken the one that was taken.
                self.taken_over[topic] = now
                self.check()  # stop this axis now, not at the next graph check
            return False
        self._taken[topic] = (seq, now, last[0] if last is not None else 0)
        return True

    def _writers(self, topic: str) -> int:
        """How many writers `topic` has, read now (12 µs)."""
        return self._node.count_publishers(topic)

    def allowed(self, topic: str) -> bool:
        """True unless `topic` (resolved) has had more than one publishing node for over
        `grace_s`."""
        since = self._contested_since.get(topic)
        return since is None or time.monotonic() - since <= self.grace_s

    def problems(self) -> list[str]:
        """ERROR lines for /diagnostics."""
        now = time.monotonic()
        return [f"{t}: {len(n)} publishing nodes ({', '.join(n)}), commands not applied"
                for t, n in self.contested.items()] + [
            f"{t}: messages from a second writer dropped (sequence {seq} after {trusted}, "
            f"{self.refused} so far)" for t, (when, seq, trusted) in self.intruded.items()
            if now - when < self.REPORT_S]
