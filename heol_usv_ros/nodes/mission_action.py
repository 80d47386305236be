"""The trajectory node's mission interface as ROS users expect it (Nav2's FollowWaypoints as
the model): the `follow_mission` action (heol_usv_interfaces/action/FollowMission: goal,
feedback once a second, result; cancel holds the boat) and the latched `mission/status`
(heol_usv_interfaces/msg/MissionStatus).

The interface package is built from the wheels by `interfaces/build-into-venv` (.ci/setup
runs it) or by colcon on a full ROS 2 install. Without it the node runs on with the
`mission` topic and the Trigger services, and says so once (WARN).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.task import Future

from heol_usv_ros.contract import topics
from heol_usv_ros.mission.inputs import SHAPES as MISSION_SHAPES
from heol_usv_ros.mission.session import MissionSession
from heol_usv_ros.nodes.runtime import QOS_LATCHED

#: [s] steady: how often a running goal's end, cancel or replacement is checked
CHECK_PERIOD_S = 0.2
#: [s] steady: feedback and status period (status also at every change)
FEEDBACK_PERIOD_S = 1.0
#: A goal's shape: one of the mission layer's, or empty (the node's mission_shape)
SHAPES = ("", *MISSION_SHAPES)


def interfaces():
    """(FollowMission, MissionStatus), or None when heol_usv_interfaces is not installed."""
    try:
        from heol_usv_interfaces.action import FollowMission
        from heol_usv_interfaces.msg import MissionStatus
    except ImportError:
        return None
    return FollowMission, MissionStatus


@dataclass
class Progress:
    """Where the session's mission is now (the fields of MissionStatus and the feedback)."""

    mission: int
    kind: str
    state: str
    line: int
    along_line_m: float
    cross_track_m: float
    time_to_go_s: float
    replans: int


def progress_of(session: MissionSession, now: float, boat_position: complex | None
                ) -> Progress:
    """The session's progress at `now` [s]; cross-track from the boat [m] (NaN without)."""
    values = session.progress(now)
    plan = session.plan
    off = math.nan
    if plan is not None and boat_position is not None:
        off = abs(boat_position - plan.sample(now)[0])
    return Progress(session.count, values.get("kind", ""),
                    values.get("state", "none") if plan is not None else "none",
                    int(values.get("line", 0)), float(values.get("along_line_m", 0.0)),
                    off, float(values.get("time_to_go_s", 0.0)), session.replans)


class MissionAction:
    """The action server and the status topic of one trajectory node.

    `take(path, shape)` plans a mission on the node (None, or the refusal in one line);
    `boat()` is the boat's last position [m] or None; `cancel()` holds the boat.
    """

    def __init__(self, node: Node, types, take: Callable, boat: Callable,
                 cancel: Callable[[], None], problem: Callable[[], str | None]):
        from rclpy.action import ActionServer, CancelResponse

        self.node, self._take, self._boat, self._cancel = node, take, boat, cancel
        self._problem = problem
        self.FollowMission, self.MissionStatus = types
        self._goal = None  # (goal handle, mission number, acceptance time, future)
        self._last_key = None
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.pub_status = node.create_publisher(self.MissionStatus, topics.MISSION_STATUS.name,
                                                QOS_LATCHED)
        self.server = ActionServer(
            node, self.FollowMission, topics.MISSION_ACTION,
            execute_callback=self._execute,
            goal_callback=self._on_goal,
            cancel_callback=lambda handle: CancelResponse.ACCEPT)
        node.create_timer(CHECK_PERIOD_S, self._check, clock=self._steady)
        node.create_timer(FEEDBACK_PERIOD_S, self._feedback, clock=self._steady)
        self.publish_status()

    def _on_goal(self, goal):
        from rclpy.action import GoalResponse

        if goal.shape in SHAPES:
            return GoalResponse.ACCEPT
        self.node.get_logger().error(f"follow_mission goal rejected: shape {goal.shape!r} is "
                                     f"not one of {', '.join(s for s in SHAPES if s)}")
        return GoalResponse.REJECT

    def _now(self) -> float:
        return self.node.get_clock().now().nanoseconds * 1e-9

    def _progress(self) -> Progress:
        return progress_of(self.node.session, self._now(), self._boat())

    async def _execute(self, handle):
        problem = self._take(handle.request.path, handle.request.shape)
        session = self.node.session
        if problem is not None:
            handle.abort()
            return self._result(False, problem)
        # A goal before this one is replaced (the next check ends it as aborted).
        self._check()
        future = Future()
        self._goal = (handle, session.count, self._now(), future)
        self.publish_status()
        return await future

    def _result(self, success: bool, message: str, t0: float | None = None):
        s = self.node.session
        return self.FollowMission.Result(
            success=success, message=message, mission=s.count, replans=s.replans,
            duration_s=0.0 if t0 is None else max(0.0, self._now() - t0))

    def _end(self, outcome: str, message: str) -> None:
        handle, _, t0, future = self._goal
        self._goal = None
        result = self._result(outcome == "succeed", message, t0)
        {"succeed": handle.succeed, "abort": handle.abort, "canceled": handle.canceled}[outcome]()
        future.set_result(result)
        log = self.node.get_logger()
        (log.info if outcome == "succeed" else log.warn)(f"follow_mission goal: {message}")
        self.publish_status()

    def _check(self) -> None:
        """End the running goal when its mission ended, was replaced or cancelled; the
        status at every change of mission, kind, state or line."""
        p = self._progress()
        if (p.mission, p.kind, p.state, p.line) != self._last_key:
            self.publish_status(p)
        if self._goal is None:
            return
        handle, mission, _, _ = self._goal
        session = self.node.session
        if not handle.is_active:
            self._goal = None
            return
        if handle.is_cancel_requested:
            self._cancel()
            self._end("canceled", "cancelled: holding where the boat comes to rest")
        elif session.count != mission:
            self._end("abort", f"replaced by mission {session.count}")
        elif session.task is None:
            self._end("abort", "cancelled on ~/cancel: holding")
        elif session.plan is not None and session.plan.kind == "hold" and not session.paused:
            self._end("abort", self._problem() or "held (the geofence)")
        elif p.state == "holding":
            self._end("succeed", f"mission {mission} done: holding its last point")

    def _feedback(self) -> None:
        self.publish_status()
        if self._goal is None:
            return
        p = self._progress()
        self._goal[0].publish_feedback(self.FollowMission.Feedback(
            state=p.state, kind=p.kind, line=p.line, along_line_m=p.along_line_m,
            cross_track_m=p.cross_track_m, time_to_go_s=p.time_to_go_s))

    def publish_status(self, p: Progress | None = None) -> None:
        """mission/status now (latched)."""
        p = self._progress() if p is None else p
        self._last_key = (p.mission, p.kind, p.state, p.line)
        msg = self.MissionStatus(
            mission=p.mission, kind=p.kind, state=p.state, line=p.line,
            along_line_m=p.along_line_m, cross_track_m=p.cross_track_m,
            time_to_go_s=p.time_to_go_s, replans=p.replans, message=self._problem() or "")
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.header.frame_id = self.node.values["frame_id"]
        self.pub_status.publish(msg)

    def destroy(self) -> None:
        if self._goal is not None:
            self._end("abort", "the node is shutting down")
        self.server.destroy()
