"""The follow_mission action and the latched mission/status (heol_usv_interfaces): a goal
is planned from the boat, fed back once a second, ends with its plan (success), is
replaced by a newer mission (aborted, naming it), refused in one line (aborted), cancelled
into a hold; a late subscriber gets the last status. One process, simulated time driven
through /clock by the test."""

from __future__ import annotations

import math
import time

import pytest
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture
from test_mission_node import LAWNMOWER, _odom, _path

from heol_usv_ros.nodes.mission_action import interfaces

pytestmark = pytest.mark.skipif(
    interfaces() is None, reason="heol_usv_interfaces not installed (interfaces/build-into-venv)")


class Graph:
    """The trajectory node and a client node on one executor, the clock in the test's hand."""

    def __init__(self):
        import rclpy
        from rclpy.action import ActionClient
        from rosgraph_msgs.msg import Clock

        from heol_usv_ros.nodes.runtime import QOS_LATCHED
        from heol_usv_ros.nodes.trajectory import TrajectoryNode

        FollowMission, MissionStatus = interfaces()
        self.FollowMission = FollowMission
        self.node = TrajectoryNode()
        self.client_node = rclpy.create_node("operator")
        self.clock_pub = self.client_node.create_publisher(Clock, "/clock", 10)
        self.client = ActionClient(self.client_node, FollowMission, "follow_mission")
        self.statuses = []
        self.feedback = []
        self.status_sub = self.client_node.create_subscription(
            MissionStatus, "mission/status", self.statuses.append, QOS_LATCHED)
        self.executor = rclpy.executors.SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.executor.add_node(self.client_node)
        self.t = 0.0
        self.advance(1.0)
        assert self.client.wait_for_server(timeout_sec=5.0)

    def advance(self, t: float, x: float = 0.0, y: float = 0.0) -> None:
        """Simulated time to t [s] (the node's clock follows /clock), the boat at (x, y)."""
        from rosgraph_msgs.msg import Clock

        self.t = t
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = int(t), int((t - int(t)) * 1e9)
        self.clock_pub.publish(msg)
        self.spin_until(lambda: abs(self.node.get_clock().now().nanoseconds * 1e-9 - t) < 1e-6,
                        2.0)
        self.node._on_odom(_odom(x, y, 0.0, 0.0, t=t))

    def spin_until(self, done, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if done():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return done()

    def send(self, points, shape: str = "", frame: str = "odom"):
        goal = self.FollowMission.Goal(path=_path(frame, points), shape=shape)
        future = self.client.send_goal_async(goal, feedback_callback=self.feedback.append)
        assert self.spin_until(future.done, 5.0)
        return future.result()

    def result(self, handle, timeout: float = 5.0):
        future = handle.get_result_async()
        assert self.spin_until(future.done, timeout), "no result"
        return future.result()

    def close(self) -> None:
        self.node.destroy_node()
        self.client_node.destroy_node()


@pytest.fixture
def graph(rclpy_args):  # noqa: F811
    rclpy_args("type:=mission", "use_sim_time:=true", "mission_speed_mps:=1.0",
               "mission_accel_mps2:=0.1")
    g = Graph()
    yield g
    g.close()


def test_a_goal_is_fed_back_and_succeeds_when_its_plan_ends(graph):
    from action_msgs.msg import GoalStatus

    handle = graph.send([(10.0, 0.0)], shape="goto")
    assert handle.accepted
    assert graph.spin_until(lambda: graph.feedback, 3.0), "no feedback within 3 s"
    fb = graph.feedback[-1].feedback
    plan = graph.node.session.plan
    assert (fb.state, fb.kind) == ("running", "goto")
    assert fb.time_to_go_s == pytest.approx(plan.t0 + plan.duration_s - graph.t, abs=0.1)
    assert fb.cross_track_m == pytest.approx(0.0, abs=1e-9)  # the boat is where it starts
    # The plan's end (a boat that followed it): the goal succeeds, the boat holds there.
    graph.advance(plan.t0 + plan.duration_s + 0.5, 10.0, 0.0)
    res = graph.result(handle)
    assert res.status == GoalStatus.STATUS_SUCCEEDED and res.result.success
    assert res.result.mission == 1 and "done" in res.result.message
    assert res.result.duration_s == pytest.approx(plan.duration_s + 0.5, abs=1e-6)
    # The latched status, to a subscriber that joins now: the hold at the goal.
    from heol_usv_ros.nodes.runtime import QOS_LATCHED

    late = []
    graph.client_node.create_subscription(type(graph.statuses[-1]), "mission/status",
                                          late.append, QOS_LATCHED)
    assert graph.spin_until(lambda: late, 3.0)
    assert (late[-1].mission, late[-1].kind, late[-1].state) == (1, "goto", "holding")
    assert late[-1].header.frame_id == "odom" and late[-1].message == ""


def test_a_newer_goal_replaces_the_running_one_and_cancel_holds(graph):
    from action_msgs.msg import GoalStatus

    graph.advance(2.0, 0.0, -3.0)
    first = graph.send(LAWNMOWER)
    assert first.accepted and graph.node.session.plan.kind == "survey"
    assert graph.spin_until(lambda: graph.statuses and graph.statuses[-1].kind == "survey", 3.0)
    assert graph.statuses[-1].state == "running" and graph.statuses[-1].line >= 1
    second = graph.send([(0.0, 0.0), (30.0, 0.0)], shape="line")
    res = graph.result(first)
    assert res.status == GoalStatus.STATUS_ABORTED and not res.result.success
    assert res.result.message == "replaced by mission 2"
    # Cancel: the goal ends cancelled, the boat holds where it comes to rest.
    cancel = second.cancel_goal_async()
    assert graph.spin_until(cancel.done, 3.0)
    res = graph.result(second)
    assert res.status == GoalStatus.STATUS_CANCELED and "holding" in res.result.message
    assert graph.node.session.plan.kind == "hold" and graph.node.session.task is None


@pytest.mark.parametrize("points, shape, why", [
    ([(0.0, 0.0), (math.nan, 1.0)], "", "not finite"),
    ([(0.0, 0.0), (6e4, 0.0)], "route", "more than 50000 m"),
    ([], "", "needs waypoints"),
])
def test_a_bad_goal_is_aborted_in_one_line_and_the_mission_before_it_goes_on(
        graph, points, shape, why):
    from action_msgs.msg import GoalStatus

    graph.send([(20.0, 0.0)], shape="goto")
    plan = graph.node.session.plan
    bad = graph.send(points, shape=shape)
    res = graph.result(bad)
    assert res.status == GoalStatus.STATUS_ABORTED and why in res.result.message
    assert "\n" not in res.result.message
    assert graph.node.session.plan is plan and graph.node.session.count == 1


def test_a_goal_of_an_unknown_shape_is_rejected(graph):
    assert not graph.send([(20.0, 0.0)], shape="spiral").accepted
    assert graph.node.session.plan is None


def test_the_installed_trajectory_node_serves_the_action(ros_env, tmp_path, installed):
    """The executable as `ros2 run heol_usv_ros trajectory` starts it (its own executor):
    a goal fed back from the boat's odometry, cancelled into a hold."""
    import subprocess
    import sys

    import rclpy
    from action_msgs.msg import GoalStatus
    from nav_msgs.msg import Odometry
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor

    from heol_usv_ros.tools.run import child_env

    FollowMission, _ = interfaces()
    exe = installed("trajectory")
    log = open(tmp_path / "trajectory.log", "wb")  # noqa: SIM115 - closed below
    proc = subprocess.Popen([sys.executable, str(exe), "--ros-args", "-p", "type:=mission",
                             "-p", "use_sim_time:=false"], env={**child_env(), **ros_env},
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    rclpy.init(args=[])
    try:
        node = rclpy.create_node("operator")
        odom = node.create_publisher(Odometry, "odom", 10)

        def publish_odom():
            now = node.get_clock().now().nanoseconds * 1e-9
            odom.publish(_odom(0.0, 0.0, 0.0, 0.0, t=now))

        node.create_timer(0.1, publish_odom)
        client = ActionClient(node, FollowMission, "follow_mission")
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        assert client.wait_for_server(timeout_sec=20.0), "no follow_mission server"
        feedback = []
        end = time.monotonic() + 2.0
        while time.monotonic() < end:  # the node has the boat's odometry
            executor.spin_once(timeout_sec=0.05)
        sent = client.send_goal_async(FollowMission.Goal(path=_path("odom", [(30.0, 0.0)])),
                                      feedback_callback=feedback.append)
        executor.spin_until_future_complete(sent, timeout_sec=5.0)
        handle = sent.result()
        assert handle.accepted
        end = time.monotonic() + 5.0
        while not feedback and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        assert feedback, "no feedback within 5 s"
        assert (feedback[-1].feedback.kind, feedback[-1].feedback.state) == ("goto", "running")
        result = handle.get_result_async()
        executor.spin_until_future_complete(handle.cancel_goal_async(), timeout_sec=5.0)
        executor.spin_until_future_complete(result, timeout_sec=5.0)
        assert result.result().status == GoalStatus.STATUS_CANCELED
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
        proc.send_signal(2)
        code = proc.wait(timeout=20)
        log.close()
    assert code == 0, (tmp_path / "trajectory.log").read_text()
