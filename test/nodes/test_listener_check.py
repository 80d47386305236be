"""health.has_listener asks the graph at most once per LISTENER_RECHECK_S per node and
topic (a graph query takes 0.4-5 ms in a fleet, on the control thread), and sees a
subscriber leave within that time; a recorder does not count as a listener."""

from __future__ import annotations

from types import SimpleNamespace

from heol_usv_ros.nodes import health
from heol_usv_ros.nodes.health import LISTENER_RECHECK_S, RECORDER_NODES, has_listener


class Graph:
    def __init__(self):
        self.queries, self.subscribers = 0, ["sim"]

    def get_subscriptions_info_by_topic(self, topic):
        self.queries += 1
        return [SimpleNamespace(node_name=n) for n in self.subscribers]


def test_the_graph_is_asked_again_after_the_recheck_time(monkeypatch):
    now = [1000.0]
    monkeypatch.setattr(health.time, "monotonic", lambda: now[0])
    node = Graph()
    assert has_listener(node, "/usv1/cmd/yaw_moment")
    for _ in range(50):  # diagnostics at 1 Hz... or faster: one query
        now[0] += 0.05
        assert has_listener(node, "/usv1/cmd/yaw_moment")
    assert node.queries == 1
    node.subscribers = [next(iter(RECORDER_NODES))]  # the driver left, a recorder stays
    now[0] = 1000.0 + LISTENER_RECHECK_S + 0.01
    assert not has_listener(node, "/usv1/cmd/yaw_moment")
    assert node.queries == 2
    assert has_listener(node, "/usv1/cmd/surge_force", recheck_s=0.0) is False  # other topic
    assert node.queries == 3
