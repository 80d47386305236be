"""The simulator's /diagnostics while it holds simulated time for a recorder that is
behind (issue 22): not OK, saying so and by how much; after `recorder_timeout_s` it goes on
without the recorder and keeps saying that the bag may miss samples."""

from __future__ import annotations

import pytest
from diagnostic_msgs.msg import DiagnosticStatus


class _Executor:
    """Stands in for the simulator's executor: each spin, what /diagnostics would say; the
    recorder reports progress after `report_after` spins (never if None)."""

    def __init__(self, node, report_after: int | None, to_ns: int):
        self.node, self.report_after, self.to_ns = node, report_after, to_ns
        self.said: list[tuple[int, str]] = []

    def spin_once(self, timeout_sec: float) -> None:
        level, message, _ = self.node._status()
        self.said.append((level, message))
        if self.report_after is not None and len(self.said) >= self.report_after:
            self.node.recorded_ns = self.to_ns


@pytest.fixture
def make_sim(ros_env):
    """make_sim(recorder_timeout_s): S2's simulator stepping, waiting for a recorder that
    has written up to t = 1 s; destroyed, with any node made beside it, after the test."""
    import rclpy

    made = []

    def make(timeout_s: float):
        from sim_node.node import SimNode

        rclpy.init(args=["--ros-args", "-p", "scenario:=s2_otter_circle",
                         "-p", "wait_for_recorder:=true",
                         "-p", f"recorder_timeout_s:={timeout_s}"])
        node = SimNode()
        node.phase = "stepping"
        node.recorded_ns = 1_000_000_000
        made.append(node)
        return node, made

    yield make
    for n in made:
        n.destroy_node()
    rclpy.try_shutdown()


def test_waiting_for_the_recorder_is_a_warn_with_how_far_behind(make_sim):
    node, _ = make_sim(30.0)
    ex = _Executor(node, report_after=3, to_ns=2_500_000_000)
    node._wait_for_recorder(ex, 4_000_000_000, 1_500_000_000)
    assert len(ex.said) == 3 and node.recorder_waits == 1
    assert all(level == DiagnosticStatus.WARN for level, _ in ex.said)
    assert ex.said[-1][1] == ("waiting for the recorder (written up to t=1.000 s, "
                              "3.000 s behind)")
    level, message, _ = node._status()
    assert (level, message) == (DiagnosticStatus.OK, "stepping (lockstep)")
    node._wait_for_recorder(ex, 4_000_000_000, 1_500_000_000)  # caught up: no wait
    assert node.recorder_waits == 1


def test_a_recorder_that_never_catches_up_is_left_behind_and_said(make_sim):
    node, _ = make_sim(0.1)
    ex = _Executor(node, report_after=None, to_ns=0)
    node._wait_for_recorder(ex, 4_000_000_000, 0)
    assert ex.said and ex.said[-1][0] == DiagnosticStatus.WARN
    level, message, _ = node._status()
    assert level == DiagnosticStatus.WARN
    assert message == ("the recorder fell behind for 0.1 s and is no longer waited for: "
                       "the bag may miss samples")
    n = len(ex.said)
    node._wait_for_recorder(ex, 5_000_000_000, 0)  # given up: no more waiting
    assert len(ex.said) == n


def test_progress_from_two_nodes_is_not_taken_and_is_an_error(make_sim):
    import time

    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.executors import SingleThreadedExecutor

    node, made = make_sim(30.0)
    recorder = rclpy.create_node("recorder")
    intruder = rclpy.create_node("not_the_recorder")
    made += [recorder, intruder]
    executor = SingleThreadedExecutor()
    for n in (node, recorder, intruder):
        executor.add_node(n)
    pubs = [n.create_publisher(Time, "/recorder/recorded_until", 10)
            for n in (recorder, intruder)]
    deadline = time.monotonic() + 10.0
    contested = ""
    while time.monotonic() < deadline and "publishing nodes" not in contested:
        pubs[0].publish(Time(sec=7))
        executor.spin_once(timeout_sec=0.05)
        level, contested, _ = node._status()
    assert level == DiagnosticStatus.ERROR, contested
    assert contested == ("/recorder/recorded_until has 2 publishing nodes (/not_the_recorder,"
                         " /recorder): the recorder's progress is not taken, nor waited for")
    while time.monotonic() < deadline and node.recorded_ns is not None:
        pubs[0].publish(Time(sec=8))  # from the recorder, but two nodes publish
        executor.spin_once(timeout_sec=0.05)
    assert node.recorded_ns is None
    n0 = node.recorder_waits
    node._wait_for_recorder(executor, 60_000_000_000, 0)
    assert node.recorder_waits == n0
