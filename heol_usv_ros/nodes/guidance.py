"""The guidance nodes: a guidance core (HEOL, a flatness baseline or LOS) over the contract.

Subscribes `odom` and `reference/trajectory`; on each odometry message evaluates the
reference at the odometry stamp, runs one `step` of the core it was handed and publishes
`cmd/surge_force` (τ_u*), `cmd/heading` (ψ*), `heol/disturbance_estimate` (F̂) and
`heol/tracking_error`, all stamped with the odometry stamp.

Executables: `guidance` (law from its `law` parameter, HEOL by default),
`guidance_flatness_pid` (node `flatness_pid_guidance`, law pid) and `guidance_los`
(node `los_guidance`, line of sight + PID surge speed).
"""

from __future__ import annotations

import math
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from geometry_msgs.msg import QuaternionStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.serialization import deserialize_message
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heol_usv_ros.contract import cdr, parameters, topics
from heol_usv_ros.contract.messages import (
    odometry_state,
    reference_problem,
    stamp_to_ns,
    yaw_quaternion,
)
from heol_usv_ros.contract.position_gate import REACQUIRED, GateParams, PositionGate
from heol_usv_ros.control.controller import make_guidance, update_guidance
from heol_usv_ros.control.guidance import LEAD_MAX_RAD, GuidanceParams
from heol_usv_ros.control.interface import Guidance
from heol_usv_ros.control.laws import LAWS
from heol_usv_ros.control.los import LosGuidance, LosParams
from heol_usv_ros.control.reference import SampledReference
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import Guide
from heol_usv_ros.declare import Param
from heol_usv_ros.nodes.health import Health, SinceReport, StampStats, has_listener
from heol_usv_ros.nodes.lifecycle import ArmedLifecycle
from heol_usv_ros.nodes.log import clock_text, throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_LATCHED,
    QOS_PUB,
    Stopwatch,
    declare_all,
    declare_one,
    result,
    run_node,
    safety_refusal,
    stream_subscription,
    warn_undeclared_limits,
)
from heol_usv_ros.validation import ConfigError


class FlatnessCore:
    """FlatnessGuidance with its law, built and updated from flat node parameters."""

    def __init__(self, law: str, values: dict[str, Any]):
        #: The node parameters this core takes (the shared ones and its law's).
        self.keys = (set(GuidanceParams.__dataclass_fields__)
                     | set(LAWS[law][1].__dataclass_fields__))
        self.guidance: Guidance = make_guidance(law, **{k: values[k] for k in self.keys})
        #: whether a new reference that starts at the boat keeps the law's window (its
        #: state is the boat's and the water's; Riachy's estimates from e itself)
        self.keeps_window = law in ("heol", "pd", "pid")

    def update(self, changes: dict[str, Any]) -> None:
        update_guidance(self.guidance, changes)


class LosCore:
    """LosGuidance, built and updated from flat node parameters."""

    keys = set(LosParams.__dataclass_fields__)
    keeps_window = False  # its progress along the path is the path's

    def __init__(self, values: dict[str, Any]):
        self.guidance: Guidance = LosGuidance(LosParams(**{f.name: values[f.name]
                                                           for f in fields(LosParams)}))

    def update(self, changes: dict[str, Any]) -> None:
        self.guidance.set_params(replace(self.guidance.params, **changes))


@dataclass(frozen=True)
class GuidanceSpec:
    """What a guidance executable runs: node name, parameters, and how to build its core
    (which says, in `keys`, which parameters it takes)."""

    name: str
    params: Callable[[Node], tuple[Param, ...]]
    make_core: Callable[[dict[str, Any]], Any]


#: [m] a new reference within this of the boat at the last odometry starts where it is
KEEP_WINDOW_M = 0.5


def _reference_of(msg: Any) -> tuple[str, SampledReference]:
    """(frame id, reference) of a MultiDOFJointTrajectory: its CDR read with numpy at once
    (a mission's 4000 points in under 1 ms, where rclpy's message objects held the control
    steps for 80-230 ms at every mission and re-plan), or a message object (in-process
    delivery, a layout the fast reader does not take). ValueError names what is wrong."""
    if isinstance(msg, bytes):
        try:
            arrays = cdr.trajectory_arrays(msg)
        except (ValueError, struct.error):
            try:
                msg = deserialize_message(msg, MultiDOFJointTrajectory)
            except Exception as exc:  # rclpy raises its own types for bytes it cannot read
                raise ValueError(f"reference/trajectory does not deserialize ({exc})") from None
        else:
            return arrays.frame_id, SampledReference.from_arrays(
                arrays.stamp_s, arrays.offsets, arrays.p, arrays.v, arrays.a)
    return msg.header.frame_id, SampledReference.from_msg(msg)


class GuidanceNode(ArmedLifecycle):
    """Odometry and reference in, guidance commands out, with the core it is handed."""

    def __init__(self, spec: GuidanceSpec, namespace: str | None = None) -> None:
        super().__init__(spec.name, namespace=namespace, **NODE_OPTIONS)
        values = declare_all(self, spec.params(self))
        self.frame_id = values["frame_id"]
        try:
            self.core = spec.make_core(values)
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        #: the controller's guidance stage, hosted (its parameters update it in place)
        self.guide = Guide(self.core.guidance)
        warn_undeclared_limits(self, values)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.health = Health(self, lambda: self.lifecycle_state == "active",
                             values["odom_timeout_s"],
                             on_stale=self._publish_zero, on_disarm=self._publish_zero,
                             extra=self._diagnostic_values, checks=self._problems,
                             errors=self._errors, waiting=self._waiting)
        self.health.max_age_s = values["max_odom_age_s"]
        self.health.max_lead_s = values["max_odom_lead_s"]
        self.timing = StampStats()
        self._since = SinceReport("saturated", "not_live", "restarts", "bounded",
                                  "beyond_reach", "lead_clipped", "fhat_held", "astern")
        self._restarts_seen = 0
        self._bounded_seen = 0
        self._last_cmd = None
        self.reference: SampledReference | None = None
        self._last_stamp: int | None = None
        #: (stamp ns, body frame, τ_u*, heading quaternion) last published (re-sent)
        self._last_setpoint: tuple[int, str, float, tuple[float, ...]] | None = None
        self._warned_end = False
        self._said_idle = False  # "armed, no reference yet" logged once
        self._simulated = bool(self.get_parameter("use_sim_time").value)
        self._beyond_pct = 0.0  # psi* beyond heading_reach_rad, share of the last report
        # A position that jumps from where the last one, carried by its velocity, puts the
        # boat (an odometry source's re-acquisition or reset) starts the window afresh:
        # the estimator would read the jump as a huge disturbance.
        self._jumps = PositionGate(GateParams(reacquire_fixes=1))
        #: (stamp [s], position [m]) of the last odometry: a new reference starting there
        #: keeps the estimator window
        self._last_position: tuple[float, complex] | None = None
        self.pub_surge = self.create_publisher(WrenchStamped, topics.SURGE_FORCE.name, QOS_PUB)
        self.pub_heading = self.create_publisher(QuaternionStamped, topics.HEADING.name,
                                                 QOS_PUB)
        self.pub_fhat = self.create_publisher(Vector3Stamped, topics.F_HAT.name, QOS_PUB)
        self.pub_error = self.create_publisher(Vector3Stamped, topics.TRACKING_ERROR.name,
                                               QOS_PUB)
        self._reference_topic = self.resolve_topic_name(topics.TRAJECTORY.name)
        self._reference_writers = 0  # the most publishers of the reference seen on the graph
        self.create_subscription(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                 self._on_reference, QOS_LATCHED, raw=True)
        stream_subscription(self, Odometry, topics.ODOM.name, self._on_odom, view=True)
        self._yaw_seen = Stopwatch(self, self.health.clock)  # since the last cmd/yaw_moment
        # Liveness only: best effort, and raw (no deserialization at 100 Hz).
        self.create_subscription(WrenchStamped, topics.YAW_MOMENT.name, self._on_yaw_moment,
                                 qos_profile_sensor_data, raw=True)
        self.get_logger().info(f"{self.core.guidance.describe()}; waiting for "
                               f"{topics.TRAJECTORY.name} and {topics.ODOM.name}")
        self.enable_estop(self._publish_zero)
        self.start_lifecycle(values["armed"], self.health.armed_changed, values["autostart"])

    def _on_set_parameters(self, params):
        refused = self.arming_refusal(params) or safety_refusal(params, self.health.armed)
        if refused is not None:
            return refused
        updates = {p.name: p.value for p in params}
        if "frame_id" in updates:
            return result(False, "frame_id is read-only")
        changes = {k: v for k, v in updates.items() if k in self.core.keys}
        if changes:
            try:
                self.core.update(changes)
            except (ConfigError, TypeError) as exc:
                return result(False, str(exc))
            self.get_logger().info(f"parameters updated: {changes}")
        if "odom_timeout_s" in updates:
            self.health.timeout_s = updates["odom_timeout_s"]
        self.health.max_age_s = updates.get("max_odom_age_s", self.health.max_age_s)
        self.health.max_lead_s = updates.get("max_odom_lead_s", self.health.max_lead_s)
        if "armed" in updates:
            self.follow_armed(bool(updates["armed"]))
        return result(True)

    def _diagnostic_values(self) -> dict[str, str]:
        c = self._last_cmd
        period, age = self.timing.period_s, self.timing.age_s
        return {"fhat_norm_m_s2": f"{abs(c.F_hat):.3f}" if c else "nan",
                "saturated": str(bool(c and c.saturated)),
                "odom_period_s": "nan" if period is None else f"{period:.4f}",
                "odom_age_s": "nan" if age is None else f"{age:.4f}",
                "beyond_reach_pct": f"{self._beyond_pct:.0f}",
                **self.core.guidance.diagnostics()}

    def _errors(self) -> list[str]:
        """The odometry period the stamps show is not the one the estimator assumes; a peer
        gone (the heading autopilot, the reference's publisher)."""
        out = self._peers_down()
        period = self.timing.period_s
        declared = self.core.guidance.params.period_s
        if period is not None and abs(period - declared) > 0.25 * declared:
            out.append(f"odometry stamps come every {period:.4f} s but period_s is "
                       f"{declared} s: set period_s:={period:.4f} (the estimator's taps and "
                       "window assume it)")
        return out

    def _peers_down(self) -> list[str]:
        """The nodes this one needs, gone (issue 35: a node that dies is seen by its peers).

        The graph shows a node that exited at once (a crash in a callback still destroys its
        node on the way out), but one killed outright only after the DDS lease expires (Fast
        DDS: 20 s); the silence on cmd/yaw_moment shows the autopilot within odom_timeout_s.
        A vessel with its own autopilot never publishes there. The reference's publisher is
        looked for only once one was seen (a reference from another process's one-shot
        publisher that stays up counts; a test feeding the callback does not).
        """
        out = []
        if self._yaw_seen.marked and self.health.armed and not self.health.stale:
            age = self._yaw_seen.elapsed()
            if age > self.health.timeout_s:
                out.append(f"no {topics.YAW_MOMENT.name} for over {self.health.timeout_s} s: "
                           "the heading autopilot is down (the vessel zeroes its yaw moment)")
        writers = self.count_publishers(self._reference_topic)
        self._reference_writers = max(self._reference_writers, writers)
        if writers == 0 and self._reference_writers > 0:
            end = ("following the last reference to its end, then holding its last point"
                   if self.reference is not None else "no reference to follow")
            out.append(f"nobody publishes {self._reference_topic} any more: the trajectory "
                       f"node is down (missions are not heard; {end})")
        return out

    def _blind(self) -> list[str]:
        """Problems of the last diagnostics period that leave the controller blind or
        limited: F̂ not an estimate, the window restarting, the surge force saturated."""
        n = self._since.take()
        out = []
        if n["steps"] and self.core.guidance.estimate_counts().estimates:
            # Any sample of the period without an estimate, not only the last one.
            if n["not_live"]:
                out.append(f"F_hat not live (not an estimate in {n['not_live']} of "
                           f"{n['steps']} samples since the last report): window filling "
                           "or restarting")
            if n["restarts"] > 1:
                out.append(f"estimator window keeps restarting ({n['restarts']} times since "
                           "the last report)")
        share = SinceReport.share_over(n, "bounded")
        if share is not None:
            out.append(f"F_hat held at fhat_max in {share:.0f} % of the samples: the vessel "
                       "is not following the commands")
        share = SinceReport.share_over(n, "saturated")
        if share is not None:
            g = self.core.guidance.params
            out.append(f"surge force at its limit (surge_force_max {g.surge_force_max:g} N, "
                       f"surge_force_min {g.surge_force_min:g} N) in {share:.0f} % of the "
                       "samples")
        share = SinceReport.share_over(n, "astern")
        if share is not None:
            out.append(f"surge force held at 0 N instead of astern (astern_below_mps "
                       f"{self.core.guidance.params.astern_below_mps:g} m/s: the reference "
                       f"is under way) in {share:.0f} % of the samples")
        # psi* beyond heading_reach_rad (0.2 rad by default) is the estimator's own
        # boundary, passed in most turns while tracking to centimetres: a value, not a
        # WARN (the yaw moment's limit is the autopilot's to report).
        self._beyond_pct = 100.0 * n["beyond_reach"] / n["steps"] if n["steps"] else 0.0
        share = SinceReport.share_over(n, "fhat_held")
        if share is not None:
            out.append(f"F_hat held (the heading more than hold_beyond_rad "
                       f"{self.core.guidance.params.hold_beyond_rad:.3g} rad from psi*) in "
                       f"{share:.0f} % of the samples: the estimate is not following the "
                       "water while the vessel turns")
        share = SinceReport.share_over(n, "lead_clipped")
        if share is not None:
            out.append(f"heading lead held at its bound ({LEAD_MAX_RAD:.3g} rad) in "
                       f"{share:.0f} % of the samples: the turn is faster than heading_lead_s "
                       "can lead")
        age = self.timing.age_s
        declared = self.core.guidance.odom_latency_s
        # An age of seconds or more means stamps on another clock (a replay, a driver without
        # time sync): reported in the values, not taken for a latency.
        if age is not None and age < 5.0 and age - declared > max(0.02, 0.5 * declared):
            out.append(f"odometry arrives {age:.3f} s after its stamp but odom_latency_s is "
                       f"{declared} s: declare it (compensated) or fix the driver's stamps")
        return out

    def _problems(self) -> list[str]:
        """The controller blind or limited, or commands nobody acts on (a recorder does not
        count)."""
        problems = self._blind()
        for pub, what in ((self.pub_heading, "no autopilot follows psi*"),
                          (self.pub_surge, "no vessel driver takes the surge force")):
            if not has_listener(self, pub.topic_name):
                problems.append(f"nobody subscribes to {pub.topic_name}: {what}")
        return problems

    def _waiting(self) -> str | None:
        """What an armed guidance without a reference waits for (OK: no mission yet)."""
        if self.reference is not None:
            return None
        answer = ("not answering: the simulator waits" if self._simulated else
                  "zero surge force, psi* = the heading")
        return f"no mission yet: waiting for {topics.TRAJECTORY.name} ({answer})"

    def _on_yaw_moment(self, _msg: bytes) -> None:
        self._yaw_seen.mark()

    def _publish_disarmed(self, odom: Odometry) -> None:
        """Disarmed: zero surge force, heading setpoint = the measured heading."""
        ns = stamp_to_ns(odom.header.stamp)
        q = odom.pose.pose.orientation
        self._publish_setpoints(ns, odom.child_frame_id or "base_link", 0.0,
                                (q.x, q.y, q.z, q.w))
        self._last_stamp = None

    def _publish_setpoints(self, ns: int, body_frame: str, tau_u: float,
                           quaternion: tuple[float, float, float, float]) -> None:
        """Surge force τ_u* [N] in body_frame and heading setpoint of stamp ns [ns]."""
        surge = cdr.wrench_stamped(ns, body_frame, (tau_u, 0.0, 0.0), (0.0, 0.0, 0.0))
        heading = cdr.quaternion_stamped(ns, self.frame_id, quaternion)
        self.pub_surge.publish(surge)
        self.pub_heading.publish(heading)
        self._last_setpoint = (ns, body_frame, tau_u, quaternion)

    def _publish_zero(self) -> None:
        """Zero surge force (stamped with the last odometry); the heading is held."""
        if self._last_setpoint is None:
            return
        ns, body_frame = self._last_setpoint[:2]
        self.pub_surge.publish(cdr.wrench_stamped(ns, body_frame, (0.0, 0.0, 0.0),
                                                  (0.0, 0.0, 0.0)))

    def _reference_refusal(self, msg: Any) -> tuple[SampledReference | None, str | None]:
        """The reference of the message, or why it is refused where it enters: malformed,
        another frame, too far, too far ahead, or sent while the topic has several
        publishing nodes (a foreign reference: DDS delivers a message only from a writer it
        has discovered, so the graph already shows its node)."""
        names = sorted({f"{i.node_namespace.rstrip('/')}/{i.node_name}" for i in
                        self.get_publishers_info_by_topic(self._reference_topic)})
        if len(names) > 1:
            return None, (f"{self._reference_topic} from {len(names)} publishing nodes "
                          f"({', '.join(names)}): the reference held is kept")
        try:
            frame_id, ref = _reference_of(msg)
        except ValueError as exc:
            return None, str(exc)
        problem = reference_problem(
            frame_id, len(ref.times), ref.times[0],
            max(abs(p) for p in ref.p), self.get_clock().now().nanoseconds * 1e-9,
            self.frame_id, self.get_parameter("max_reference_distance_m").value,
            self.get_parameter("max_reference_lead_s").value)
        return (None, problem) if problem is not None else (ref, None)

    def _on_reference(self, msg: Any) -> None:
        ref, problem = self._reference_refusal(msg)
        if problem is not None:
            self.health.refuse(problem)
            throttled(self.get_logger(), "error", f"reference refused: {problem}", 1.0)
            return
        self.reference = ref
        self.core.guidance.set_reference(ref, ref.times[0], ref.t_end)
        # A reference that starts where the boat is (a mission's re-plan, a re-task)
        # keeps the estimator window: F̂ is the boat's and the water's, not the
        # reference's, and a fresh window leaves it blind for a window's length in the
        # current, every re-plan (on the wall clock: a re-plan loop). Riachy's variant
        # estimates from e itself, and a reference elsewhere makes e jump: a fresh window.
        last = self._last_position
        if last is None or not self.core.keeps_window or abs(
                ref.sample(last[0])[0] - last[1]) > KEEP_WINDOW_M:
            self.core.guidance.reset()
        self._warned_end = False
        self.get_logger().info(f"reference: {len(ref.times)} points from "
                               f"{clock_text(ref.times[0])} to {clock_text(ref.t_end)} "
                               f"({ref.t_end - ref.times[0]:.1f} s)")

    def _on_odom(self, msg: Odometry) -> None:
        if self.health.odometry_refusal(msg, self.frame_id) is not None:
            return
        ns = stamp_to_ns(msg.header.stamp)
        if ns == self._last_stamp and self._last_setpoint is not None:
            if self.health.retry(ns):
                self._publish_setpoints(*self._last_setpoint)
            elif self.health.stale:
                self._publish_zero()
            return
        t0 = time.perf_counter()
        armed = self.health.odometry()
        if self._last_stamp is not None and ns < self._last_stamp:
            self.get_logger().warn("odometry time went backwards: fresh window")
            self.health.fresh_start = True
            self._jumps.reset()
        x, y, psi, u, v, r = odometry_state(msg)
        if math.isfinite(x + y):
            self._last_position = (ns * 1e-9, complex(x, y))
        if math.isfinite(x + y) and self._jumps.check(ns * 1e-9, x, y, 0.0) == REACQUIRED:
            self.get_logger().warn(f"odometry position jumped {self._jumps.last_offset_m:.2f} "
                                   "m from where its velocity carried it: fresh window")
            self.health.fresh_start = True
        w = complex(u, v) * complex(math.cos(psi), math.sin(psi))
        self._jumps.velocity(w.real, w.imag, 0.0)
        if self.health.fresh_start:
            self.health.fresh_start = False
            self.core.guidance.reset()
            self.timing.reset()
        if not armed:
            self._publish_disarmed(msg)
            return
        ref = self.reference
        if ref is None:
            # Armed before any mission, on the wall clock: live zero commands (the
            # allocator and the vessel see a guidance that answers, not one gone quiet),
            # psi* = the heading. On simulated time no answer: the lockstep simulator holds
            # its clock until the guidance answers, so a run starts with its reference (an
            # answer of zeros let S1's boat drift 3.8 cm off before the reference came).
            if not self._said_idle:
                self.get_logger().info(f"armed, no {topics.TRAJECTORY.name} yet: "
                                       + ("waiting" if self._simulated else "zero surge "
                                          "force, psi* = the heading, until a mission"))
                self._said_idle = True
            if not self._simulated:
                self._publish_disarmed(msg)
            return
        t = ns / 1e9
        if t > ref.t_end and not self._warned_end:
            self.get_logger().warn(f"reference ended at {clock_text(ref.t_end)}: holding its "
                                   "end")
            self._warned_end = True
        self.timing.add(t, self.get_clock().now().nanoseconds * 1e-9)
        core = self.core.guidance
        cmd = self.guide(OdometrySample(t, x, y, psi, u, v, r), ref.sample)
        if cmd.refused:
            throttled(self.get_logger(), "error", f"{cmd.refused}: zero surge force", 1.0)
        elif cmd.event:
            throttled(self.get_logger(), "warn",
                      f"estimator window restarted ({core.estimate_counts().restarts} so "
                      f"far): {cmd.event}", 1.0)

        self._publish_setpoints(ns, msg.child_frame_id or "base_link", cmd.tau_u,
                                yaw_quaternion(cmd.psi_ref))
        self._last_stamp = ns
        self.pub_fhat.publish(cdr.vector3_stamped(
            ns, self.frame_id, (cmd.F_hat.real, cmd.F_hat.imag,
                                1.0 if cmd.estimate_live else 0.0)))
        self.pub_error.publish(cdr.vector3_stamped(
            ns, self.frame_id, (cmd.error.real, cmd.error.imag, abs(cmd.error))))
        self._last_cmd = cmd
        _, restarts, bounded = core.estimate_counts()
        self._since.add(saturated=cmd.saturated and not cmd.astern_withheld,
                        astern=cmd.astern_withheld, not_live=not cmd.estimate_live,
                        beyond_reach=cmd.beyond_reach, lead_clipped=cmd.lead_clipped,
                        fhat_held=cmd.fhat_held,
                        bounded=max(0, bounded - self._bounded_seen),  # a new law counts from 0
                        restarts=restarts - self._restarts_seen)
        self._bounded_seen, self._restarts_seen = bounded, restarts
        self.health.took(time.perf_counter() - t0)


def _law_params(node: Node) -> tuple[Param, ...]:
    """`law` first (read-only): it says which gains the node declares."""
    law = declare_one(node, parameters.LAW)
    if law not in LAWS:
        raise ConfigError(f"{node.get_fully_qualified_name()}: law: {law!r} is not one of "
                          f"{', '.join(LAWS)}")
    return tuple(p for p in parameters.guidance(law) if p.name != "law")


HEOL = GuidanceSpec("guidance", _law_params,
                    lambda values: FlatnessCore(values["law"], values))
FLATNESS_PID = GuidanceSpec("flatness_pid_guidance",
                            lambda node: parameters.FLATNESS_PID_GUIDANCE,
                            lambda values: FlatnessCore("pid", values))
LOS = GuidanceSpec("los_guidance", lambda node: parameters.LOS_GUIDANCE, LosCore)
#: What each guidance executable of the controller registry (`contract/controllers.py`)
#: runs, by executable name.
BY_EXECUTABLE = {"guidance": HEOL, "guidance_flatness_pid": FLATNESS_PID, "guidance_los": LOS}


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: GuidanceNode(HEOL), args)


def main_flatness_pid(args: list[str] | None = None) -> int:
    return run_node(lambda: GuidanceNode(FLATNESS_PID), args)


def main_los(args: list[str] | None = None) -> int:
    return run_node(lambda: GuidanceNode(LOS), args)


if __name__ == "__main__":
    raise SystemExit(main())
