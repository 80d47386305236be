"""`allocator` node: (τ_u, τ_r) -> (T_L, T_R) for a twin-propeller vessel.

Subscribes `cmd/surge_force` and `cmd/yaw_moment`; publishes `thrusters/left/thrust` and
`thrusters/right/thrust` (std_msgs/Float64, newtons, as VRX-style drivers take them) and
`thrusters/command` (sensor_msgs/JointState: both, stamped with the odometry they answer)
once per odometry stamp, when both commands of that stamp are in (yaw first, then surge,
when the limits bind; see `model.thrusters.allocate`). The commands of a stamp already
allocated (a lockstep re-send) are not allocated again: the stamped command of that stamp
goes out again, so that a reply lost before the vessel had matched is answered. A command
whose stamp is more than `cmd_timeout_s` behind the other counts as zero (its node is
down), and with no command of a new stamp for `cmd_timeout_s` (wall clock: nothing
arrives, or only the same stamps again) the allocator publishes zero thrust once
(`thrusters/command` stamped after every command seen) and reports why on /diagnostics.

Manual override (`control/manual.py`): a command on `manual/wrench` (force.x, torque.z) or
`joy` (sensor_msgs/Joy, the dead-man button held) takes the propellers at once, the
guidance's commands then ignored, and they stay manual until `~/manual` (std_srvs/SetBool)
false; `~/manual` true takes them with zero thrust until a command comes. With no operator
command for `manual_timeout_s` the thrust is zero (ERROR), never the guidance's. The
manual thrust goes out with each operator command and every 50 ms. The e-stop wins.
"""

from __future__ import annotations

import math
import time

from geometry_msgs.msg import WrenchStamped
from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import JointState, Joy
from std_msgs.msg import Float64
from std_srvs.srv import SetBool

from heol_usv_ros.contract import cdr, parameters, topics
from heol_usv_ros.contract.messages import stamp_to_ns, thrust_command_cdr
from heol_usv_ros.control.manual import MANUAL, JoyMapping, ManualOverride, joy_wrench
from heol_usv_ros.control.vessel_controller import Allocate
from heol_usv_ros.model.thrusters import TwinThrusters
from heol_usv_ros.nodes.authority import CommandAuthority
from heol_usv_ros.nodes.command_pair import CommandPair
from heol_usv_ros.nodes.command_stamps import CommandStampGate
from heol_usv_ros.nodes.diagnostics import ERROR, OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.health import SinceReport
from heol_usv_ros.nodes.lifecycle import ArmedLifecycle
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.runtime import (
    NODE_OPTIONS,
    QOS_PUB,
    Stopwatch,
    declare_all,
    result,
    run_node,
    safety_refusal,
    stream_subscription,
)
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.ALLOCATOR


class AllocatorNode(ArmedLifecycle):
    """Surge force and yaw moment of one stamp in, the two propeller thrusts out.

    `message_info`: the command callbacks read rclpy's MessageInfo, to drop a second
    writer's messages by their sequence numbers (the process then runs the
    SingleThreadedExecutor: the EventsExecutor cannot hand it over). False (the composed
    executable, which keeps the EventsExecutor for its CPU): the graph is read per message
    instead, by node name."""

    def __init__(self, namespace: str | None = None, message_info: bool = True) -> None:
        super().__init__("allocator", namespace=namespace, **NODE_OPTIONS)
        v = declare_all(self, PARAMS)
        try:
            #: the controller's allocation stage, hosted
            self.allocate = Allocate(self._thrusters(v))
        except ValueError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        self.pair = CommandPair(v["cmd_timeout_s"])
        self.stamps = CommandStampGate(self, v["cmd_timeout_s"], v["max_cmd_lead_s"])
        self._last_new = Stopwatch(self)  # since the last command of a new stamp
        self._newest_ns = -1  # the newest command stamp seen [ns]
        self.repeats = 0  # commands since then that did not advance the stamp
        self.zeroed = False
        self.limited = 0
        self._since = SinceReport("at_limit")  # allocations since the last report
        self.count = 0
        self.pub_left = self.create_publisher(Float64, topics.THRUST_LEFT.name, QOS_PUB)
        self.pub_right = self.create_publisher(Float64, topics.THRUST_RIGHT.name, QOS_PUB)
        self.pub_command = self.create_publisher(JointState, topics.THRUST_COMMAND.name,
                                                 QOS_PUB)
        self._command = b""  # the last stamped command, raw (re-sent on a re-send)
        self._command_ns = -1
        self.resent = 0
        self._simulated = bool(self.get_parameter("use_sim_time").value)
        if message_info:
            stream_subscription(self, WrenchStamped, topics.SURGE_FORCE.name,
                                lambda m, info: self._on_command("surge", m,
                                                                 m.wrench.force.x, info),
                                view=True)
            stream_subscription(self, WrenchStamped, topics.YAW_MOMENT.name,
                                lambda m, info: self._on_command("yaw", m,
                                                                 m.wrench.torque.z, info),
                                view=True)
        else:
            stream_subscription(self, WrenchStamped, topics.SURGE_FORCE.name,
                                lambda m: self._on_command("surge", m, m.wrench.force.x),
                                view=True)
            stream_subscription(self, WrenchStamped, topics.YAW_MOMENT.name,
                                lambda m: self._on_command("yaw", m, m.wrench.torque.z),
                                view=True)
        self.manual = ManualOverride(v["manual_timeout_s"])
        self.joy = JoyMapping(v["joy_surge_axis"], v["joy_yaw_axis"], v["joy_deadman_button"])
        self._manual_zeroed = False  # the dead-man's zero sent (and said) once
        stream_subscription(self, WrenchStamped, topics.MANUAL_WRENCH.name,
                            lambda m: self._on_manual(m.wrench.force.x, m.wrench.torque.z))
        stream_subscription(self, Joy, topics.JOY.name, self._on_joy)
        self.create_service(SetBool, "~/manual", self._on_manual_service)
        self.authority = CommandAuthority(self, [topics.SURGE_FORCE.name,
                                                 topics.YAW_MOMENT.name])
        self._resolved = dict(zip(("surge", "yaw"), self.authority.topics))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_timer(0.05, self._watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.diagnostics = DiagnosticsPublisher(self, self._status)
        th = self.thrusters
        self.get_logger().info(f"propellers at +-{th.arm_m} m, thrust {th.thrust_min_n} .. "
                               f"{th.thrust_max_n} N each (|tau_r| <= "
                               f"{th.yaw_moment_max:.1f} N.m)")
        self.enable_estop(self._zero_thrust)
        # No `armed`: active from the start, unless a manager is to drive it.
        self.start_lifecycle(True, None, v["autostart"])

    @property
    def thrusters(self) -> TwinThrusters:
        return self.allocate.thrusters

    @staticmethod
    def _thrusters(v: dict) -> TwinThrusters:
        return TwinThrusters(arm_m=v["arm_m"], thrust_max_n=v["thrust_max_n"],
                             thrust_min_n=v["thrust_min_n"]).validated()

    def _on_set_parameters(self, params):
        refused = safety_refusal(params, self.lifecycle_state == "active")
        if refused is not None:
            return refused
        values = {"arm_m": self.thrusters.arm_m, "thrust_max_n": self.thrusters.thrust_max_n,
                  "thrust_min_n": self.thrusters.thrust_min_n}
        values.update({p.name: p.value for p in params if p.name in values})
        try:
            thrusters = self._thrusters(values)
        except ValueError as exc:
            return result(False, str(exc))
        self.allocate = Allocate(thrusters)
        for p in params:
            if p.name == "cmd_timeout_s":
                self.pair.timeout_s = self.stamps.timeout_s = p.value
            elif p.name == "max_cmd_lead_s":
                self.stamps.max_lead_s = p.value
            elif p.name == "manual_timeout_s":
                self.manual.timeout_s = p.value
        return result(True)

    # -- manual override ----------------------------------------------------------------
    def _on_manual(self, tau_u: float, tau_r: float) -> None:
        if self.estopped():
            throttled(self.get_logger(), "error", f"manual command refused: "
                      f"{self.estopped()}", 2.0)
            return
        if not (math.isfinite(tau_u) and math.isfinite(tau_r)):
            throttled(self.get_logger(), "error", "manual command refused: not finite", 2.0)
            return
        if self.manual.state != MANUAL:
            self.get_logger().warn("MANUAL: the operator drives the propellers (the "
                                   "guidance's commands ignored until ~/manual false)")
        self.manual.take(time.monotonic(), tau_u, tau_r)
        self._manual_zeroed = False
        self._publish_manual()

    def _on_joy(self, msg: Joy) -> None:
        th = self.thrusters
        asked = joy_wrench(list(msg.axes), list(msg.buttons), self.joy, th.surge_force_max,
                           th.surge_force_min, th.yaw_moment_max)
        if asked is not None:
            self._on_manual(*asked)

    def _on_manual_service(self, request: SetBool.Request, response: SetBool.Response):
        if request.data and self.estopped():
            response.success, response.message = False, f"refused: {self.estopped()}"
            return response
        if request.data:
            self.manual.hold()
            self._publish_manual()
            response.message = "manual: zero thrust until an operator command comes"
        else:
            self.manual.release()
            response.message = "automatic: the guidance's commands apply"
        self.get_logger().warn(response.message)
        response.success = True
        return response

    def _publish_manual(self) -> None:
        """The operator's thrust now (zero when the dead-man has run out or inactive)."""
        tau_u, tau_r = self.manual.command(time.monotonic())
        left, right = self.allocate(tau_u, tau_r)
        if self.lifecycle_state != "active" or self.estopped():
            left = right = 0.0
        self.pub_left.publish(cdr.float64(left))
        self.pub_right.publish(cdr.float64(right))
        self.pub_command.publish(thrust_command_cdr(self.get_clock().now().nanoseconds,
                                                    left, right))

    def _on_command(self, which: str, msg: WrenchStamped, value: float,
                    info: dict | None = None) -> None:
        topic = self._resolved[which]
        ns = stamp_to_ns(msg.header.stamp)
        # Too far ahead or too old: it changes nothing, the next good one counts. (The
        # newest stamp again was taken once; aged past the timeout it is the frozen clock
        # `_why_zero` names.)
        if ns != self._newest_ns and self.stamps.refusal(topic, ns) is not None:
            return
        if not (self.authority.in_sequence(topic, info) if info is not None
                else self.authority.single_writer(topic)):
            return  # a second writer: what the commanding one sent stands
        if not self.authority.allowed(self._resolved[which]):
            value = 0.0  # a second commanding node: nobody drives this axis
        # Only a new stamp shows the commanding nodes alive: the same stamps again (a frozen
        # clock upstream) let the timeout run out.
        if ns > self._newest_ns:
            self._newest_ns, self.repeats = ns, 0
            self._last_new.mark()
        else:
            self.repeats += 1
        # A stamp already allocated is a lockstep re-send; a first command whose other one
        # never comes (its node is not up) is allocated alone by `_watch`.
        done = self.pair.offer(which, ns, value)
        if done is not None:
            self._publish(*done)
        elif ns == self._command_ns and not self.zeroed and self._simulated:
            # A lockstep re-send (simulated time only: on a boat the same stamp again is a
            # frozen clock upstream): the same message again. A vessel that applied it has
            # nothing new, one whose reader matched too late gets its reply.
            self.resent += 1
            self.pub_command.publish(self._command)

    def _publish(self, ns: int, tau_u: float, tau_r: float) -> None:
        if self.manual.state == MANUAL:
            return  # the operator drives
        left, right = self.allocate(tau_u, tau_r)
        if self.lifecycle_state != "active":
            left = right = 0.0  # inactive: zero thrust, whatever the commands
        th = self.thrusters
        at_limit = left in (th.thrust_min_n, th.thrust_max_n) or right in (
            th.thrust_min_n, th.thrust_max_n)
        self.limited += at_limit
        self._since.add(at_limit=at_limit)
        self.pub_left.publish(cdr.float64(left))
        self.pub_right.publish(cdr.float64(right))
        self._command = thrust_command_cdr(ns, left, right)
        self._command_ns = ns
        self.pub_command.publish(self._command)
        self.count += 1
        self.zeroed = False

    def _watch(self) -> None:
        if self.manual.state == MANUAL:
            if self.manual.dead(time.monotonic()):
                if not self._manual_zeroed:
                    self._manual_zeroed = True
                    self.get_logger().error(self._dead_man())
                    self._publish_manual()
            else:
                self._publish_manual()  # drivers with a command timeout of their own
            return
        expired = self.pair.pending_expired()
        if expired is not None:
            which, done = expired
            self.get_logger().warn(f"no {'yaw moment' if which == 'surge' else 'surge force'} "
                                   f"command within {self.pair.timeout_s} s: allocating the "
                                   f"{which} command alone")
            self._publish(*done)
        if not self._last_new.marked or self.zeroed:
            return
        if self._last_new.elapsed() > self.pair.timeout_s:
            self.zeroed = True
            self.get_logger().error(f"{self._why_zero()}: zero thrust")
            self._zero_thrust()

    def _zero_thrust(self) -> None:
        self.pub_left.publish(cdr.float64(0.0))
        self.pub_right.publish(cdr.float64(0.0))
        # Stamped after every command seen, so that it answers no step's odometry.
        self.pub_command.publish(thrust_command_cdr(self._newest_ns + 1, 0.0, 0.0))

    def _why_zero(self) -> str:
        if self.repeats:
            return (f"commands keep coming ({self.repeats}) but their stamps stopped at "
                    f"{self._newest_ns * 1e-9:.3f} s for over {self.pair.timeout_s} s")
        return f"no command for {self.pair.timeout_s} s"

    def _dead_man(self) -> str:
        return (f"manual: no operator command for {self.manual.timeout_s} s (dead-man): "
                "zero thrust; ~/manual false returns to automatic")

    def _status(self) -> Status:
        values = {"allocations": str(self.count), "at_a_thrust_limit": str(self.limited),
                  "stamped_commands_resent": str(self.resent),
                  "repeated_command_stamps": str(self.repeats)}
        values["refused_command_stamps"] = str(self.stamps.refused)
        active = self.lifecycle_state == "active"
        errors = ([self.estopped()] if self.estopped() else []) + self.authority.problems() + (
            [f"{self._why_zero()}: zero thrust"] if self.zeroed and active else []
        ) + self.stamps.problems()
        values["mode"] = self.manual.state
        if self.manual.state == MANUAL and not self.estopped():
            if self.manual.dead(time.monotonic()):
                errors.append(self._dead_man())
            elif not errors:
                return WARN, ("manual: the operator drives the propellers (the guidance's "
                              "commands ignored until ~/manual false)"), values
        if errors:
            return ERROR, "; ".join(errors), values
        if not active:
            return WARN, f"{self.lifecycle_state}: zero thrust", values
        if not self._last_new.marked:
            return WARN, "waiting for cmd/surge_force and cmd/yaw_moment", values
        share = SinceReport.share_over(self._since.take(), "at_limit", 0.10)
        if share is not None:
            th = self.thrusters
            return WARN, (f"a propeller at its thrust limit (thrust_max_n {th.thrust_max_n:g} "
                          f"N, thrust_min_n {th.thrust_min_n:g} N) in {share:.0f} % of the "
                          "allocations: the commands ask more than the boat gives"), values
        return OK, "allocating", values


def main(args: list[str] | None = None) -> int:
    return run_node(AllocatorNode, args, message_info=True)


if __name__ == "__main__":
    raise SystemExit(main())
