"""`sim` node: the vessel simulator behind the topic contract (one vessel or a fleet).

Publishes `odom`, `sim/ground_truth`, `sim/disturbance`, `sim/applied_wrench` per vessel,
`/clock` and `/diagnostics`; takes `cmd/surge_force` and `cmd/yaw_moment`. Two modes:

- lockstep: after publishing the odometry of t_k, waits until both commands stamped t_k
  have arrived from every vessel, then integrates to t_{k+1}; the odometry is re-sent
  every 0.5 s while a reply is missing. The first step waits as long as it takes; later, a
  reply missing after `reply_timeout_s` (wall clock) is logged as an error and the step
  goes on with the commands held (zeroed once older than `cmd_timeout_s`).
- realtime: steps on the wall clock every period with the latest commands held, as a
  vessel does; commands older than `cmd_timeout_s` (like diff_drive's cmd_vel_timeout)
  are replaced by zero.

In both, a scenario's `disturbances.dropout` loses odometry messages at random (fault
injection; ground truth is still published) and the vessel holds its commands.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from heol_usv_ros.contract import cdr, topics
from heol_usv_ros.contract.messages import stamp_to_ns, state_odometry_cdr, thrust_command
from heol_usv_ros.nodes.authority import CommandAuthority
from heol_usv_ros.nodes.command_stamps import CommandStampGate
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_PUB,
    declare_all,
    result,
    run_node,
    running,
    safety_refusal,
    stream_subscription,
)
from heol_usv_ros.nodes.tf import body_frame
from heol_usv_ros.validation import ConfigError

from .dynamics import VesselSimulator
from .otter_full import make_simulator
from .parameters import PARAMS
from .plant import load_plant
from .timeline import SAMPLE, events


class PlantDiverged(RuntimeError):
    """A simulated vessel's state left the finite numbers (one line, names the vessel)."""


class _Vessel:
    """One simulated vessel: model, its publishers and its latest commands."""

    def __init__(self, node: Node, ns: str, sim: VesselSimulator, thrusters: bool = False,
                 keep_first: bool = False):
        prefix = f"{ns}/" if ns else ""
        self.keep_first = keep_first
        self.name = ns or node.get_namespace()
        #: the odometry's body frame, prefixed as /tf and the viewer name it (REP-105)
        self.child_frame_id = body_frame(self.name, "", node.child_frame_id)
        self.sim = sim
        self.pub_odom = node.create_publisher(Odometry, prefix + topics.ODOM.name, QOS_PUB)
        self.pub_truth = node.create_publisher(Odometry, prefix + topics.GROUND_TRUTH.name,
                                               QOS_PUB)
        self.pub_dist = node.create_publisher(Vector3Stamped,
                                              prefix + topics.TRUE_DISTURBANCE.name, QOS_PUB)
        self.pub_applied = node.create_publisher(WrenchStamped,
                                                 prefix + topics.APPLIED_WRENCH.name, QOS_PUB)
        self.odom_topic = self.pub_odom.topic_name
        self.cmd_topics = (prefix + topics.SURGE_FORCE.name, prefix + topics.YAW_MOMENT.name)
        self.surge = (-1, 0.0)  # (stamp ns, τ_u), or (stamp ns, T_L) for thrusters
        self.yaw = (-1, 0.0)  # (stamp ns, τ_r), or (stamp ns, T_R)
        self.responsive = True
        self.rejected = 0
        self.dropped = False  # the arriving sample was lost (fault injection)
        self.drops = 0
        self.samples: dict[int, tuple] = {}  # measured samples not yet arrived, by index
        self.last_odom: tuple | None = None  # the latest sample published (for re-sends)
        self.zeroed: tuple[bool, bool] = (False, False)  # (surge, yaw) replaced by zero
        self.logger = node.get_logger()
        self.thrusters = thrusters
        if thrusters:
            # Both thrusts of a step in one stamped message (the allocator's
            # thrusters/command): a reply is matched by its stamp, as the wrench is.
            self.cmd_topics = (prefix + topics.THRUST_COMMAND.name,)
        # Per message the graph is read (a message while a topic has two publishing nodes
        # is dropped), and a second publishing node stops the axis at once (grace 0), as a
        # driver without MessageInfo should. On the wall clock the simulator also reads
        # MessageInfo (the SingleThreadedExecutor): a second writer's sequence numbers drop
        # its messages even before the graph shows it (a loaded machine let 3 of 5 runs of
        # test_authority's intruders through on the graph alone). Lockstep keeps the
        # EventsExecutor (a step 2.7x faster), which cannot hand MessageInfo over.
        self.authority = CommandAuthority(node, list(self.cmd_topics), grace_s=0.0)
        info = node.values["mode"] == "realtime"
        # On the simulator's own clock (the /clock it publishes), as a driver would check
        # a command against its clock.
        self.stamps = CommandStampGate(node, node.values["cmd_timeout_s"],
                                       node.values["max_cmd_lead_s"],
                                       now_ns=lambda: max(node._clock_ns, 0))
        if thrusters:
            self._resolved = {"thrusts": self.authority.topics[0]}
            stream_subscription(node, JointState, self.cmd_topics[0],
                                (lambda m, i: self._on_thrusts(m, i)) if info else
                                self._on_thrusts, view=True)
            return
        self._resolved = dict(zip(("surge", "yaw"), self.authority.topics))
        if info:
            stream_subscription(node, WrenchStamped, self.cmd_topics[0],
                                lambda m, i: self._on_command("surge", m, m.wrench.force.x, i),
                                view=True)
            stream_subscription(node, WrenchStamped, self.cmd_topics[1],
                                lambda m, i: self._on_command("yaw", m, m.wrench.torque.z, i),
                                view=True)
            return
        stream_subscription(node, WrenchStamped, self.cmd_topics[0],
                            lambda m: self._on_command("surge", m, m.wrench.force.x), view=True)
        stream_subscription(node, WrenchStamped, self.cmd_topics[1],
                            lambda m: self._on_command("yaw", m, m.wrench.torque.z), view=True)

    def _one_writer(self, topic: str, info) -> bool:
        """The message is the commanding writer's: one publishing node on the graph and,
        with MessageInfo, in that writer's sequence."""
        return self.authority.single_writer(topic) and (
            info is None or self.authority.in_sequence(topic, info))

    def _on_thrusts(self, msg: JointState, info=None) -> None:
        got = thrust_command(msg)
        if isinstance(got, str):
            self.rejected += 1
            throttled(self.logger, "warn", f"{self.name}: {got}: ignored", 5.0)
            return
        ns, left, right = got
        topic = self._resolved["thrusts"]
        if self.stamps.refusal(topic, ns) is not None:
            self.rejected += 1
            return  # too far ahead or too old: what was applied stands
        if not self._one_writer(topic, info):
            return  # a second node's writer: what was applied stands, then zero
        if not self.authority.allowed(topic):
            left = right = 0.0  # a second commanding node: nobody drives the propellers
        if self.keep_first and self.surge[0] == ns:
            return  # the same step again (a re-sent reply): the first stands
        self.surge, self.yaw = (ns, left), (ns, right)

    def _on_command(self, which: str, msg: WrenchStamped, value: float, info=None) -> None:
        if not math.isfinite(value):
            self.rejected += 1
            return
        ns = stamp_to_ns(msg.header.stamp)
        if self.stamps.refusal(self._resolved[which], ns) is not None:
            self.rejected += 1
            return  # too far ahead or too old: what was applied stands
        if not self._one_writer(self._resolved[which], info):
            return  # a second node's writer: what was applied stands, then zero
        if not self.authority.allowed(self._resolved[which]):
            value = 0.0  # a second commanding node: nobody drives this axis
        # Lockstep: the command of a step is the one computed from its odometry, the first
        # with its stamp; a later one (a node's watchdog zero while another vessel is slow to
        # answer) must not replace it. Realtime keeps the latest, as a vessel does.
        if self.keep_first and getattr(self, which)[0] == ns:
            return
        setattr(self, which, (ns, value))

    def replied(self, ns: int) -> bool:
        return self.surge[0] == ns and self.yaw[0] == ns

    def commands(self, now_ns: int, timeout_ns: int) -> tuple[float, float]:
        """(τ_u, τ_r), or (T_L, T_R) from the allocator, to apply at now: each zero once
        older than the timeout."""
        first, second = self.surge, self.yaw  # (T_L, T_R) for a thruster vessel
        fresh_u = 0 <= now_ns - first[0] <= timeout_ns
        fresh_r = 0 <= now_ns - second[0] <= timeout_ns
        zeroed = (not fresh_u and first[0] >= 0, not fresh_r and second[0] >= 0)
        if zeroed != self.zeroed:
            for was, now, what in zip(self.zeroed, zeroed, self.command_names):
                if now and not was:
                    self.logger.warn(f"{self.name}: {what} command older than cmd_timeout_s "
                                     f"at t={now_ns * 1e-9:.2f} s: applying zero")
                elif was and not now:
                    self.logger.info(f"{self.name}: {what} commands are back at "
                                     f"t={now_ns * 1e-9:.2f} s")
            self.zeroed = zeroed
        return (first[1] if fresh_u else 0.0), (second[1] if fresh_r else 0.0)

    @property
    def command_names(self) -> tuple[str, str]:
        return ("left thrust", "right thrust") if self.thrusters else ("surge force",
                                                                      "yaw moment")


class SimNode(Node):
    def __init__(self) -> None:
        super().__init__("sim", **NODE_OPTIONS)
        v = declare_all(self, PARAMS)
        self.values = v
        if v["mode"] not in ("lockstep", "realtime"):
            raise ConfigError(f"{self.get_fully_qualified_name()}: mode: {v['mode']!r} is not "
                              "lockstep or realtime")
        if v["command_input"] not in ("wrench", "thrusters"):
            raise ConfigError(f"{self.get_fully_qualified_name()}: command_input: "
                              f"{v['command_input']!r} is not wrench or thrusters")
        try:
            scenario = load_plant(v["scenario"])
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: scenario: {exc}") from None
        self.scenario = scenario
        thrusters = v["command_input"] == "thrusters"
        if thrusters and scenario.vessel.thrusters is None:
            raise ConfigError(f"{self.get_fully_qualified_name()}: command_input: thrusters, "
                              f"but the vessel of {scenario.name} has no thrusters")
        self.period_s = v["period_s"] or scenario.period_s
        self.h_int = min(scenario.integration_step_s, self.period_s)
        self.timing = scenario.environment.odometry
        self.duration_s = v["duration_s"] or scenario.duration_s
        self.steps = None if self.duration_s < 0 else int(round(self.duration_s / self.period_s))
        if len(v["vessel_offset"]) != 2:
            raise ConfigError(f"{self.get_fully_qualified_name()}: vessel_offset: expected "
                              "[dx, dy]")
        off = complex(*v["vessel_offset"])
        self.frame_id, self.child_frame_id = v["frame_id"], v["child_frame_id"]
        self.vessels = []
        for i, ns in enumerate(v["vessels"] or [""]):
            x, y, psi, u, vv, r = scenario.initial_state
            start = complex(x, y) + i * off
            env = scenario.environment
            env = replace(env, noise=replace(env.noise, seed=env.noise.seed + i)) \
                if env.noise.active else env
            sim = make_simulator(scenario.vessel, (start.real, start.imag, psi, u, vv, r), env,
                                  scenario.limits)
            self.vessels.append(_Vessel(self, ns.strip("/"), sim, thrusters,
                                        keep_first=v["mode"] == "lockstep"))
        self.pub_clock = self.create_publisher(Clock, topics.CLOCK.name, QOS_PUB)
        self._clock_ns = -1
        self.missed_ticks = 0
        self.resends = 0
        self.timeouts = 0
        self.late_replies = 0  # realtime: steps taken before that step's commands arrived
        self._extras: list[tuple[Any, bytes]] = []  # (publisher, bytes) of this instant
        self.max_late_s = 0.0  # realtime: worst lateness of a tick [s]
        self.phase = "waiting for the graph"
        self.sim_time_s = 0.0
        self.recorded_ns: int | None = None  # the recorder's progress, once it reports it
        self.recorder_waits = 0
        self._recorder_given_up = False
        self._recorder_authority: CommandAuthority | None = None
        if v["wait_for_recorder"]:
            self.create_subscription(Time, topics.RECORDED.name, self._on_recorded, 10)
            # Anyone on the domain can publish a recorder's progress: from two nodes at
            # once it is not taken (and not waited for), and that is an ERROR.
            self._recorder_authority = CommandAuthority(self, [topics.RECORDED.name],
                                                        grace_s=0.0)
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        names = ", ".join(x.name for x in self.vessels)
        self.get_logger().info(
            f"{scenario.name}: {len(self.vessels)} vessel(s) [{names}], {v['mode']}, "
            f"period {self.period_s} s, duration "
            f"{'forever' if self.steps is None else f'{self.duration_s} s'}")

    def _status(self) -> Status:
        problems = []
        for v in self.vessels:
            for zeroed, what in zip(v.zeroed, v.command_names):
                if zeroed:
                    problems.append(f"{v.name}: no fresh {what} command, applying zero")
            if not v.responsive:
                problems.append(f"{v.name}: commands missing in lockstep")
        if self._recorder_given_up:
            problems.append(f"the recorder fell behind for {self.values['recorder_timeout_s']:g}"
                            " s and is no longer waited for: the bag may miss samples")
        contested = [p for v in self.vessels
                     for p in v.authority.problems() + v.stamps.problems()]
        recorders = self._recorder_authority and self._recorder_authority.contested
        for topic, names in (recorders or {}).items():
            contested.append(f"{topic} has {len(names)} publishing nodes ({', '.join(names)}):"
                             " the recorder's progress is not taken, nor waited for")
        if contested:
            level, message = ERROR, "; ".join(contested)
        elif self.phase != "stepping":
            level, message = WARN, self.phase
        elif problems:
            level, message = WARN, "; ".join(problems)
        else:
            level, message = OK, f"stepping ({self.values['mode']})"
        values = {"sim_time_s": f"{self.sim_time_s:.2f}", "vessels": str(len(self.vessels)),
                  "resent_odometry": str(self.resends), "reply_timeouts": str(self.timeouts),
                  "missed_realtime_ticks": str(self.missed_ticks),
                  "late_replies": str(self.late_replies),
                  "worst_tick_lateness_ms": f"{self.max_late_s * 1e3:.1f}",
                  "odometry_dropped": str(sum(v.drops for v in self.vessels)),
                  "rejected_commands": str(sum(v.rejected for v in self.vessels))}
        return level, message, values

    def _on_set_parameters(self, params):
        # The vessel's own command timeout is set at start, like a driver's.
        refused = safety_refusal(params, True)
        if refused is not None:
            return refused
        for p in params:
            self.values[p.name] = p.value
        return result(True)

    def _on_recorded(self, msg: Time) -> None:
        auth = self._recorder_authority
        if auth is not None and not auth.single_writer(auth.topics[0]):
            self.recorded_ns = None  # a recorder that does not report: no waiting
            return
        self.recorded_ns = stamp_to_ns(msg)

    def _wait_for_recorder(self, executor, ns: int, lag_ns: int) -> None:
        """Hold simulated time while the recorder has written less than up to ns - lag_ns
        [ns]: each lockstep step (its reader queues are finite; a lockstep run outpaces a
        recorder on a loaded machine), and the last step of either mode. Only for a
        recorder that reports its progress; bounded by `recorder_timeout_s`, then a WARN
        and no more waiting."""
        if self.recorded_ns is None or self._recorder_given_up or self.recorded_ns >= ns - lag_ns:
            return
        self.recorder_waits += 1
        t0 = time.monotonic()
        phase, self.phase = self.phase, "waiting for the recorder"
        try:
            # None again: its progress came from two nodes (`_on_recorded`), stop waiting.
            while running() and self.recorded_ns is not None and self.recorded_ns < ns - lag_ns:
                if time.monotonic() - t0 > self.values["recorder_timeout_s"]:
                    self._recorder_given_up = True
                    self.get_logger().warn(
                        f"the recorder has written up to t={self.recorded_ns * 1e-9:.3f} s, "
                        f"{(ns - self.recorded_ns) * 1e-9:.3f} s behind, for "
                        f"{self.values['recorder_timeout_s']:g} s: going on without it (the "
                        "bag may miss samples)")
                    return
                self.phase = (f"waiting for the recorder (written up to "
                              f"t={self.recorded_ns * 1e-9:.3f} s, "
                              f"{(ns - self.recorded_ns) * 1e-9:.3f} s behind)")
                executor.spin_once(timeout_sec=0.01)
        finally:
            self.phase = phase

    # -- events -----------------------------------------------------------------------
    def _events(self):
        """The plant's timeline (samples, arrivals): the offline loop's (sim_node.timeline)."""
        return events(self.timing, self.period_s, None if self.steps is None
                      else self.steps * self.period_s)

    def _publish_clock(self, t: float) -> None:
        ns = round(t * 1e9)
        if ns <= self._clock_ns:  # once per instant (a sample and its arrival share one)
            return
        self._clock_ns = ns
        self.sim_time_s = ns * 1e-9
        self.pub_clock.publish(cdr.clock(ns))

    def _sample(self, k: int, stamp_s: float) -> None:
        """Sample k of every vessel: measured (noise drawn even when lost, as offline),
        kept until it arrives; ground truth and disturbance published at once."""
        ns = round(stamp_s * 1e9)
        for vessel in self.vessels:
            sim = vessel.sim
            measured = sim.measure()
            # The first odometry is never lost (as offline): the loops need a first sample.
            dropped = k > 0 and sim.odom_dropped()
            vessel.drops += dropped
            if not dropped:
                vessel.samples[k] = measured
            self._extras.append((vessel.pub_truth, state_odometry_cdr(
                ns, self.frame_id, vessel.child_frame_id, sim.state)))
            d = sim.disturbance_world()
            self._extras.append((vessel.pub_dist, cdr.vector3_stamped(
                ns, self.frame_id, (d.real, d.imag, 0.0))))

    def _arrive(self, k: int, stamp_s: float) -> int:
        """Sample k reaches the controllers: its odometry is published (where not lost)."""
        ns = round(stamp_s * 1e9)
        for vessel in self.vessels:
            measured = vessel.samples.pop(k, None)
            vessel.dropped = measured is None
            if measured is not None:
                vessel.last_odom = measured
                self._publish_odom(vessel, ns)
        self._flush_extras()
        return ns

    def _flush_extras(self) -> None:
        """Publish the recorded-only messages of this instant (truth, disturbance, applied
        wrench) after the odometry, so that the controllers' inputs leave first."""
        for pub, data in self._extras:
            pub.publish(data)
        self._extras.clear()

    def _publish_odom(self, vessel: _Vessel, ns: int) -> None:
        vessel.pub_odom.publish(state_odometry_cdr(ns, self.frame_id, vessel.child_frame_id,
                                                   vessel.last_odom))

    def _advance_all(self, t_to: float) -> None:
        """Integrate every vessel to t_to with the commands in force since its time."""
        timeout_ns = round(self.values["cmd_timeout_s"] * 1e9)
        for vessel in self.vessels:
            sim = vessel.sim
            if t_to <= sim.t:
                continue
            now_ns = round(sim.t * 1e9)
            commands = vessel.commands(now_ns, timeout_ns)
            try:
                sim.advance(t_to, commands, self.h_int, thrusters=vessel.thrusters)
            except (ValueError, OverflowError):
                sim.state = (math.nan,) * 6
            if not all(map(math.isfinite, sim.state)):
                raise PlantDiverged(
                    f"{vessel.name or 'vessel'}: the plant's state is not finite at t="
                    f"{sim.t:.2f} s under commands {commands[0]:.3g}, {commands[1]:.3g}: "
                    "it diverged (declare the vessel's limits: a plant without them takes "
                    "any finite command)")
            tau_u, tau_r = sim.applied_wrench
            self._extras.append((vessel.pub_applied, cdr.wrench_stamped(
                now_ns, vessel.child_frame_id, (tau_u, 0.0, 0.0), (0.0, 0.0, tau_r))))

    # -- loops --------------------------------------------------------------------------
    def _wait_for_graph(self, executor) -> bool:
        need = self.values["wait_for_subscribers"]
        if need <= 0:
            return True
        t_log = time.monotonic()

        def extra(v: _Vessel) -> list[str]:
            if not self.values["wait_for_recorder"]:
                return []
            return [v.pub_truth.topic_name, v.pub_dist.topic_name, v.pub_applied.topic_name,
                    self.pub_clock.topic_name]

        while running():
            ready = all(
                self.count_subscribers(v.odom_topic) >= need
                and all(self.count_publishers(c) >= 1 for c in v.cmd_topics)
                and all(self.count_subscribers(t) >= 1 for t in extra(v))
                for v in self.vessels)
            if ready:
                return True
            if time.monotonic() - t_log > 5.0:
                t_log = time.monotonic()
                self.get_logger().info(f"waiting for {need} odometry subscribers and the "
                                       "command publishers of every vessel")
            executor.spin_once(timeout_sec=0.05)
        return False

    def main_loop(self, executor) -> int:
        if not self._wait_for_graph(executor):
            return 0
        self.get_logger().info("graph ready: starting")
        self.phase = "stepping"
        t0 = time.monotonic()
        try:
            if self.values["mode"] == "lockstep":
                self._run_lockstep(executor)
            else:
                self._run_realtime(executor)
        except PlantDiverged as exc:
            self.get_logger().error(f"{exc}: run stopped")
            return 1
        wall = time.monotonic() - t0
        if running():
            self.get_logger().info(
                f"done: {self.duration_s} s simulated in {wall:.2f} s wall "
                f"({self.duration_s / wall:.1f}x real time); resent odometry {self.resends}, "
                f"reply timeouts {self.timeouts}, missed realtime ticks {self.missed_ticks}, "
                f"late replies {self.late_replies}, worst tick lateness "
                f"{self.max_late_s * 1e3:.1f} ms, waits for the recorder {self.recorder_waits}, "
                f"odometry dropped on purpose {sum(v.drops for v in self.vessels)}")
        return 0

    def _run_lockstep(self, executor) -> None:
        first = True
        lag_ns = round(self.values["recorder_lag_s"] * 1e9)
        ns = None
        for t_ev, kind, k, stamp in self._events():
            if not running():
                return
            self._advance_all(t_ev)
            self._publish_clock(t_ev)
            if kind == SAMPLE:
                self._sample(k, stamp)
                continue
            ns = self._arrive(k, stamp)
            self._wait_for_replies(executor, ns, first)
            self._wait_for_recorder(executor, ns, lag_ns)
            first = False
        self._flush_extras()
        if ns is not None:  # the last step and its commands in the bag before exiting
            self._wait_for_recorder(executor, ns, 0)

    def _wait_for_replies(self, executor, ns: int, first: bool) -> None:
        """Lockstep: spin until every vessel answered the odometry stamped ns (re-sent every
        0.5 s); the first one waits as long as it takes, later ones `reply_timeout_s`."""
        resend_s = 0.5
        t_pub = t_resend = t_log = time.monotonic()
        # A vessel whose odometry was lost cannot answer: it holds its commands.
        pending = [v for v in self.vessels if not (v.dropped or v.replied(ns))]
        while pending and running():
            waited = time.monotonic() - t_pub
            # The first step waits for as long as it takes (a guidance still waiting for
            # its reference is not a fault); later ones time out.
            timeout = math.inf if first else self.values["reply_timeout_s"]
            if first and time.monotonic() - t_log > 5.0:
                t_log = time.monotonic()
                self.get_logger().info("waiting for the first commands of "
                                       + ", ".join(v.name for v in pending))
            if all(not v.responsive for v in pending):
                timeout = min(timeout, 0.02)
            if waited > timeout:
                self.timeouts += 1
                for v in pending:
                    if v.responsive:
                        self.get_logger().error(
                            f"{v.name}: no commands for t={ns * 1e-9:.3f} s within "
                            f"{timeout:.3f} s: going on with the held commands "
                            f"(zero after cmd_timeout_s)")
                    v.responsive = False
                break
            if time.monotonic() - t_resend > resend_s:
                t_resend = time.monotonic()
                self.resends += 1
                for v in pending:
                    self._publish_odom(v, ns)
            executor.spin_once(timeout_sec=0.01)
            pending = [v for v in pending if not v.replied(ns)]
        for v in self.vessels:
            if v.replied(ns) and not v.responsive:
                v.responsive = True
                self.get_logger().info(f"{v.name}: commands are back at t={ns * 1e-9:.3f} s")

    def _run_realtime(self, executor) -> None:
        start = None
        last_ns = None
        for t_ev, kind, k, stamp in self._events():
            if not running():
                return
            if start is not None:
                deadline = start + t_ev
                while running():
                    remaining = deadline - time.monotonic()
                    if remaining <= 0.0:
                        break
                    if self._extras:  # time to spare before the tick: they go now
                        self._flush_extras()
                        continue
                    executor.spin_once(timeout_sec=remaining)
                late = time.monotonic() - deadline
                self.max_late_s = max(self.max_late_s, late)
                if late > self.period_s:
                    self.missed_ticks += 1
                    throttled(self.get_logger(), "warn",
                              f"realtime loop {late * 1e3:.1f} ms late at t={t_ev:.2f} s", 1.0)
            self._advance_all(t_ev)
            self._publish_clock(t_ev)
            if kind == SAMPLE:
                self._sample(k, stamp)
                continue
            if last_ns is not None:  # steps taken before that sample's commands arrived
                self.late_replies += sum(not (v.dropped or v.replied(last_ns))
                                         for v in self.vessels)
            last_ns = self._arrive(k, stamp)
            if start is None:
                start = time.monotonic() - t_ev  # after the first publish (type support)
        self._flush_extras()
        if last_ns is not None:  # the run's end in the bag before exiting (as lockstep)
            self._wait_for_recorder(executor, last_ns, 0)


def main(args: list[str] | None = None) -> int:
    return run_node(SimNode, args, loop=SimNode.main_loop,
                    message_info=lambda sim: sim.values["mode"] == "realtime")


if __name__ == "__main__":
    raise SystemExit(main())


