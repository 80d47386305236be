"""Node health shared by the controller nodes: odometry watchdog, arming, /diagnostics.

- Watchdog: no odometry with a new stamp for `odom_timeout_s` (wall clock; simulated time
  under `use_sim_time`, see `runtime.Stopwatch`) -> the node's
  `on_stale` runs once (it publishes zero commands) and the node stops commanding until
  odometry returns. A repeated stamp (`repeated`) does not count as odometry: a driver whose
  clock froze goes stale as a silent one does.
- Arming: parameter `armed` and service `~/arm` (std_srvs/SetBool); disarmed nodes command
  zero.
- /diagnostics (diagnostic_msgs/DiagnosticArray, 1 Hz): OK (commanding within its limits,
  or armed and idle: `waiting` says for what, e.g. no mission yet), WARN (disarmed, with its
  lifecycle state; waiting for odometry; a problem the node's `checks` report, such as
  nobody listening to its commands or a limit held) or ERROR (stale odometry, refused
  input, e-stop), with loop rate, processing latency and counters.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import SetBool

from heol_usv_ros.contract.messages import odometry_problem, stamp_problem, stamp_to_s
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.in_process import local_readers
from heol_usv_ros.nodes.lifecycle import ArmedLifecycle
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import ClockProbe, Stopwatch


class StampStats:
    """Odometry timing seen by a node: the period between stamps and the age of each
    sample on arrival (node clock − stamp), medians over the last `size` samples [s]."""

    def __init__(self, size: int = 200):
        self._dt: deque[float] = deque(maxlen=size)
        self._age: deque[float] = deque(maxlen=size)
        self._last: float | None = None

    def add(self, stamp_s: float, now_s: float) -> None:
        if self._last is not None and stamp_s > self._last:
            self._dt.append(stamp_s - self._last)
        self._last = stamp_s
        if now_s > 0.0:  # 0: no clock yet (simulated time before the first /clock)
            self._age.append(now_s - stamp_s)

    def reset(self) -> None:
        self._dt.clear()
        self._age.clear()
        self._last = None

    @property
    def period_s(self) -> float | None:
        return float(np.median(self._dt)) if len(self._dt) >= 20 else None

    @property
    def age_s(self) -> float | None:
        return float(np.median(self._age)) if len(self._age) >= 20 else None


# Nodes that subscribe to commands only to record them (ours, ros2 bag record).
RECORDER_NODES = ("recorder", "rosbag2_recorder")


class SinceReport:
    """Counts per control step since the last /diagnostics report: `add(**counts)` once per
    step, `take()` at each report (the counts so far, then zero)."""

    def __init__(self, *names: str):
        self._names = ("steps", *names)
        self.counts = dict.fromkeys(self._names, 0)

    def add(self, **counts: int) -> None:
        n = self.counts
        n["steps"] += 1
        for name, value in counts.items():
            n[name] += value

    def take(self) -> dict[str, int]:
        n, self.counts = self.counts, dict.fromkeys(self._names, 0)
        return n

    @staticmethod
    def share_over(n: dict[str, int], name: str, threshold: float = 0.05) -> float | None:
        """The percentage of the steps `name` counts, when above `threshold` of them."""
        if n["steps"] and n[name] > threshold * n["steps"]:
            return 100.0 * n[name] / n["steps"]
        return None


#: [s] how long a graph answer of `has_listener` stands: a graph query takes 0.4-5 ms in
#: a fleet's graph, on the thread that runs the control steps.
LISTENER_RECHECK_S = 5.0
_listeners: dict[tuple[int, str], tuple[float, bool]] = {}


def has_listener(node: Node, topic: str, recheck_s: float = LISTENER_RECHECK_S) -> bool:
    """Whether a node other than a recorder subscribes to `topic` (fully qualified), on
    the graph or in this process (`in_process`). The graph is asked again after
    recheck_s: a subscriber that leaves shows within that time."""
    if local_readers(topic) > 0:
        return True
    key, now = (id(node), topic), time.monotonic()
    seen = _listeners.get(key)
    if seen is not None and now - seen[0] < recheck_s:
        return seen[1]
    found = any(i.node_name not in RECORDER_NODES
                for i in node.get_subscriptions_info_by_topic(topic))
    _listeners[key] = (now, found)
    return found


class Health:
    """Watchdog, arming and diagnostics of one node (composition, not inheritance)."""

    #: [s] bounds on an odometry stamp's age on the node's clock (the nodes set them from
    #: max_odom_age_s, max_odom_lead_s).
    max_age_s = 1.0
    max_lead_s = 0.5

    def __init__(self, node: ArmedLifecycle, is_armed: Callable[[], bool],
                 odom_timeout_s: float,
                 on_stale: Callable[[], None], on_disarm: Callable[[], None],
                 extra: Callable[[], dict[str, str]] | None = None,
                 checks: Callable[[], list[str]] | None = None,
                 errors: Callable[[], list[str]] | None = None,
                 waiting: Callable[[], str | None] | None = None):
        self.node = node
        self.checks = checks
        self.waiting = waiting
        self.errors = errors
        self._is_armed = is_armed
        self.timeout_s = odom_timeout_s
        self.on_stale, self.on_disarm, self.extra = on_stale, on_disarm, extra
        self.stale = False
        self.fresh_start = False  # set when odometry returns: the caller restarts its window
        self.stale_events = 0
        self.rejected = 0
        self.refused_reason: str | None = None  # the last input refused since the report
        self.repeats = 0
        self._frozen_ns: int | None = None  # stamp repeated since the last new one
        self.clock = ClockProbe(node)
        self._last_odom = Stopwatch(node, self.clock)  # since the last new odometry stamp
        #: (timeout clock [s], wall time it last changed): simulated time standing still
        #: is reported (a lockstep pause, or the clock source is gone).
        self._clock_seen = (float("nan"), time.monotonic())
        self._count = 0
        self._busy_s = 0.0
        self._t_report = time.monotonic()
        node.create_timer(0.02, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.diagnostics = DiagnosticsPublisher(node, self._status)
        node.create_service(SetBool, "~/arm", self._on_arm)

    # -- called by the node --------------------------------------------------------------
    def odometry(self) -> bool:
        """Note an odometry arrival; False while disarmed (command zero instead)."""
        self._last_odom.mark()
        self._frozen_ns = None
        if self.stale:
            self.stale = False
            self.fresh_start = True
            self.node.get_logger().info("odometry is back: commanding again, fresh window")
        return self.armed

    def odometry_refusal(self, msg, frame_id: str) -> str | None:
        """Why this odometry message is refused where it enters (frame, quaternion, stamp
        age on the node's clock), noted and logged (throttled); None to take it."""
        problem = odometry_problem(msg, frame_id) or stamp_problem(
            stamp_to_s(msg.header.stamp), self.node.get_clock().now().nanoseconds * 1e-9,
            self.max_age_s, self.max_lead_s)
        if problem is not None:
            self.refuse(problem)
            throttled(self.node.get_logger(), "error", f"{problem}: sample refused", 1.0)
        return problem

    def refuse(self, reason: str) -> None:
        """Note an input refused where it entered, with its one-line reason (reported on
        /diagnostics; the node logs it, throttled)."""
        self.rejected += 1
        self.refused_reason = reason

    def retry(self, ns: int) -> bool:
        """The stamp ns [ns] of the sample last answered, again. True: answer it again, as
        the lockstep retry it is (simulated time, armed, before the odometry timeout; the
        estimator is not stepped twice). Otherwise a frozen driver clock: noted, logged,
        not fed to the watchdog (after `odom_timeout_s` nothing but zero leaves the node),
        and False."""
        if self.armed and not self.stale and self.node.get_parameter("use_sim_time").value:
            return True
        self.repeats += 1
        self.rejected += 1
        self._frozen_ns = ns
        throttled(self.node.get_logger(), "warn",
                  f"odometry stamp {ns * 1e-9:.3f} s repeated (frozen driver clock?): "
                  "sample refused", 1.0)
        return False

    def clock_stopped_s(self, after_s: float = 2.0) -> float | None:
        """Wall time [s] for which simulated time has stood still, when over after_s
        (None on the wall clock, or while it moves)."""
        halt = time.monotonic() - self._clock_seen[1]
        return halt if halt > after_s else None

    def took(self, seconds: float) -> None:
        self._count += 1
        self._busy_s += seconds

    @property
    def armed(self) -> bool:
        """Whether the node commands: its lifecycle state is `active` (the one truth; the
        `armed` parameter and `~/arm` move the lifecycle, which this reads)."""
        return self._is_armed()

    def armed_changed(self, armed: bool) -> None:
        """The lifecycle entered (True) or left (False) `active`: the window starts fresh,
        the change is logged, and a disarmed node sends its zero at once."""
        self.fresh_start = armed
        self.node.get_logger().warn("ARMED: commanding" if armed else
                                    "DISARMED: zero commands")
        if not armed:
            self.on_disarm()

    # -- internals --------------------------------------------------------------------
    def _on_arm(self, request: SetBool.Request, response: SetBool.Response):
        from rclpy.parameter import Parameter

        self.node.set_parameters([Parameter("armed", value=bool(request.data))])
        response.success = self.armed == bool(request.data)
        response.message = "armed" if self.armed else "disarmed"
        return response

    def _watch(self) -> None:
        simulated, now = self._last_odom.now()
        if not simulated or now != self._clock_seen[0]:
            self._clock_seen = (now, time.monotonic())
        if not self._last_odom.marked or self.stale:
            return
        age = self._last_odom.elapsed()
        if age > self.timeout_s:
            self.stale = True
            self.stale_events += 1
            what = ("no odometry" if self._frozen_ns is None else
                    f"odometry stamp frozen at {self._frozen_ns * 1e-9:.3f} s")
            self.node.get_logger().error(f"{what} for {age:.2f} s (timeout "
                                         f"{self.timeout_s} s): zero commands, waiting")
            self.on_stale()

    def _status(self) -> Status:
        now = time.monotonic()
        span = max(now - self._t_report, 1e-9)
        rate = self._count / span
        latency_ms = 1e3 * self._busy_s / self._count if self._count else 0.0
        self._count, self._busy_s, self._t_report = 0, 0.0, now
        problems = self.checks() if self.checks is not None else []
        errors = self.errors() if self.errors is not None else []
        if self.node.estopped():  # before all: what an operator must clear
            level, message = ERROR, self.node.estopped()
        elif self.stale:
            level, message = ERROR, "stale odometry: not commanding"
            if self._frozen_ns is not None:
                message += (f" (its stamp is frozen at {self._frozen_ns * 1e-9:.3f} s: the "
                            "driver's clock stopped)")
            if self.refused_reason is not None:
                message += f"; input refused: {self.refused_reason}"
        elif self.refused_reason is not None:
            level, message = ERROR, f"input refused: {self.refused_reason}"
        elif not self._last_odom.marked or not self.armed:
            state = self.node.lifecycle_state
            level, message = WARN, ("waiting for odometry" if not self._last_odom.marked
                                    else f"disarmed ({state}): zero commands")
            if errors:  # a peer gone or a setting wrong matters before arming too
                level, message = ERROR, "; ".join([message, *errors])
        elif errors:
            level, message = ERROR, "; ".join(errors + problems)
        elif problems:
            level, message = WARN, "; ".join(problems)
        elif (halt := self.clock_stopped_s()) is not None:
            level, message = WARN, (f"simulated time stopped at {self._clock_seen[0]:.2f} s "
                                    f"{halt:.1f} s ago (wall clock): a paused simulator, or "
                                    "the /clock source is gone")
        elif (idle := self.waiting() if self.waiting is not None else None) is not None:
            level, message = OK, f"armed, idle: {idle}"
        else:
            level, message = OK, "commanding"
        values = {"rate_hz": f"{rate:.1f}", "latency_ms": f"{latency_ms:.3f}",
                  "armed": str(self.armed), "stale_events": str(self.stale_events),
                  "rejected_inputs": str(self.rejected),
                  "repeated_stamps": str(self.repeats)}
        if self.extra is not None:
            values.update(self.extra())
        self.refused_reason = None
        return level, message, values
