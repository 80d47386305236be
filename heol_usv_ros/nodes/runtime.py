"""Helpers shared by the nodes: stamps, yaw quaternions, QoS, parameters, the main loop."""

from __future__ import annotations

import difflib
import faulthandler
import gc
import inspect
import math
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from heol_usv_ros.contract import cdr
from heol_usv_ros.declare import NO_LIMIT, Param, declares_limit, range_problem
from heol_usv_ros.nodes.log import throttled
from heol_usv_ros.nodes.parameter_services import ParameterServices
from heol_usv_ros.validation import ConfigError

#: Odometry and command subscriptions: best effort, which matches reliable publishers
#: (the bundled nodes) and best-effort ones (MAVROS, sensor-data drivers) alike; a
#: reliable subscription would receive nothing from the latter, silently. On loopback
#: nothing is lost; a lost lockstep sample is asked for again by the simulator.
QOS_STREAM = QoSProfile(depth=20, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
#: Publishers keep a deep history: a slow reliable reader (the recorder on a loaded
#: machine) catches up instead of losing samples.
QOS_PUB = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
#: Latched (transient local, depth 1): references and paths for late joiners.
QOS_LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


class ClockProbe:
    """Whether a /clock message has reached the node: a raw best-effort subscription that
    only notes it (rclpy's TimeSource does not say; simulated time reads 0 both before the
    first /clock and at a simulator's first step)."""

    def __init__(self, node: Node):
        from rosgraph_msgs.msg import Clock

        self.seen = False
        qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        self._sub = node.create_subscription(Clock, "/clock", self._on_clock, qos, raw=True)

    def _on_clock(self, _msg: bytes) -> None:
        self.seen = True


class Stopwatch:
    """Time since `mark()` [s] on the clock a node judges its input timeouts on: simulated
    time under `use_sim_time` once a /clock has come (a lockstep simulator waiting for
    another vessel's reply is a pause, not silence: on the wall clock the other vessels
    went stale and restarted their windows), the monotonic wall clock otherwise (a driver
    on `use_sim_time` that publishes no /clock: simulated time stays 0 and no timeout
    could ever run out). A mark taken on the other clock starts again from now."""

    def __init__(self, node: Node, probe: ClockProbe | None = None):
        self.node = node
        self.probe = probe if probe is not None else ClockProbe(node)
        self._mark: tuple[bool, float] | None = None

    def now(self) -> tuple[bool, float]:
        """(simulated, time [s]) on the clock timeouts run on."""
        if self.probe.seen and self.node.get_parameter("use_sim_time").value:
            return True, self.node.get_clock().now().nanoseconds * 1e-9
        return False, time.monotonic()

    def mark(self) -> None:
        self._mark = self.now()

    @property
    def marked(self) -> bool:
        return self._mark is not None

    def elapsed(self) -> float | None:
        """Seconds since the mark (None before the first)."""
        if self._mark is None:
            return None
        now = self.now()
        if now[0] != self._mark[0]:
            self._mark = now
        return now[1] - self._mark[1]


def ns_to_stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


#: Every node is built with these: parameters given to it (params file, -p) are declared
#: from the overrides, so that `declare_all` can tell, through the public API, which of
#: them no declaration claims (rclpy would silently ignore those, hiding typos).
#: rclpy's parameter services are replaced by `declare_all`'s (`nodes/parameter_services.py`).
NODE_OPTIONS = {"automatically_declare_parameters_from_overrides": True,
                "start_parameter_services": False}
#: Parameters every rclpy node has, or that rclpy reads itself.
_BUILTIN = ("use_sim_time", "start_type_description_service")


def _descriptor(p: Param) -> ParameterDescriptor:
    desc = ParameterDescriptor(description=p.description, read_only=p.read_only)
    if p.lo is None and p.hi is None:
        return desc
    lo = -math.inf if p.lo is None else p.lo
    hi = math.inf if p.hi is None else p.hi
    if isinstance(p.default, bool) or not isinstance(p.default, (int, float)):
        return desc
    if isinstance(p.default, int):
        desc.integer_range = [IntegerRange(from_value=int(max(lo, -2**62)),
                                           to_value=int(min(hi, 2**62)), step=0)]
    else:
        desc.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                        to_value=float(hi), step=0.0)]
    return desc


def _declared(node: Node) -> dict[str, Any]:
    return node.__dict__.setdefault("heol_declared", {})


def declare_one(node: Node, p: Param) -> Any:
    """Declare p with its ParameterDescriptor (range enforced by rclpy); returns its value.

    A parameter given as an override was declared from it without a descriptor: it is
    declared again with ours, and the override applies again (rcl keeps the overrides)."""
    if node.has_parameter(p.name):
        given = node.get_parameter(p.name).value
        problem = range_problem(p.name, given, p.lo, p.hi)
        if problem is not None:  # the reason the scenario loader gives, not rclpy's
            raise ConfigError(f"{node.get_fully_qualified_name()}: {problem}")
        node.undeclare_parameter(p.name)
    value = node.declare_parameter(p.name, p.default, _descriptor(p)).value
    _declared(node)[p.name] = value
    return value


def declare_all(node: Node, params: Iterable[Param]) -> dict[str, Any]:
    """Declare each parameter (those not declared yet); returns {name: value} of all the
    node's declared ones. ConfigError for a given parameter nothing declares."""
    done = _declared(node)
    for p in params:
        if p.name not in done:
            declare_one(node, p)
    check_no_unknown_overrides(node)
    if "heol_parameter_services" not in node.__dict__:
        # rclpy's own are not started (NODE_OPTIONS): these refuse a call that touches
        # armed and a safety-critical parameter whole.
        node.__dict__["heol_parameter_services"] = ParameterServices(node, same_call_refusal)
    return dict(done)


def keep_current(node: Node, values: dict[str, Any],
                 on_change: Callable[[dict[str, Any]], None] | None = None) -> None:
    """Keep `values` (from `declare_all`) current when parameters are set at runtime, for
    nodes that read them as they go; `on_change(values)` then runs. Ranges and read-only
    are enforced by the descriptors before this is called."""

    def post(params) -> None:
        values.update({p.name: p.value for p in params})
        if on_change is not None:
            on_change(values)

    node.add_post_set_parameters_callback(post)


def check_no_unknown_overrides(node: Node) -> None:
    """Raise ConfigError for a parameter given to the node (params file, -p) but never
    declared by it."""
    done = _declared(node)
    names = node.list_parameters([], 0).names
    for name in names:
        if name in done or name in _BUILTIN or name.startswith("qos_overrides."):
            continue
        close = difflib.get_close_matches(name, list(done), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ConfigError(f"{node.get_fully_qualified_name()}: unknown parameter '{name}'{hint}")


class Decoding:
    """A raw subscription's callback that reads the message with `contract.cdr` first and
    hands the callback its view; handed a message object (in-process delivery), it passes
    it on as it is. A message nothing can read is dropped with a one-line error."""

    def __init__(self, node: Node, topic: str, decode: Callable[[Any], Any],
                 callback: Callable):
        self.node, self.topic, self.decode, self.callback = node, topic, decode, callback

    def refused(self) -> None:
        throttled(self.node.get_logger(), "error",
                  f"{self.topic}: a message that does not deserialize: dropped", 1.0)

    def __call__(self, data: Any) -> None:
        msg = self.decode(data)
        if msg is None:
            return self.refused()
        self.callback(msg)


class DecodingWithInfo(Decoding):
    """`Decoding` for a callback that also takes the MessageInfo."""

    def __call__(self, data: Any, info: Any) -> None:  # type: ignore[override]
        msg = self.decode(data)
        if msg is None:
            return self.refused()
        self.callback(msg, info)


def deserializer(msg_type: type) -> Callable[[bytes], Any]:
    """rclpy's reader of msg_type's CDR: a message object, or None if it cannot read it."""
    from rclpy.serialization import deserialize_message

    def deserialize(data: bytes) -> Any:
        try:
            return deserialize_message(data, msg_type)
        except Exception:  # rclpy raises its RMWError (or a TypeError) on malformed bytes
            return None

    return deserialize


def takes_info(callback: Callable) -> bool:
    """Whether a subscription callback takes the MessageInfo too (rclpy decides it the same
    way: by whether the callback can be called with the message alone)."""
    if isinstance(callback, DecodingWithInfo):
        return True
    if isinstance(callback, Decoding):
        return False
    try:
        inspect.signature(callback).bind(object())
        return False
    except TypeError:
        return True


def stream_subscription(node: Node, msg_type: type, topic: str, callback: Callable,
                        view: bool = False, **kwargs: Any):
    """A QOS_STREAM subscription whose history, depth, reliability and durability can be
    overridden by parameters (`qos_overrides.<topic>.subscription.reliability: reliable`).

    `view`: a type `contract.cdr` reads (odometry, the stamped commands) is taken raw and
    read there: the callback gets a read-only view with the message's field names, in a
    few µs instead of rclpy's tens (doc/benchmarks.md); for callbacks that read fields,
    not for those that copy a sub-message into another message."""
    from rclpy.qos_overriding_options import QoSOverridingOptions

    decode = cdr.decoder(cdr.type_name(msg_type), deserializer(msg_type)) \
        if view and not kwargs.get("raw") else None
    if decode is not None:
        kind = DecodingWithInfo if takes_info(callback) else Decoding
        callback = kind(node, topic, decode, callback)
        kwargs["raw"] = True
    return node.create_subscription(
        msg_type, topic, callback, QOS_STREAM,
        qos_overriding_options=QoSOverridingOptions.with_default_policies(), **kwargs)


def result(ok: bool, reason: str = "") -> SetParametersResult:
    return SetParametersResult(successful=ok, reason=reason)


#: Parameters that bound what reaches the actuators or when it stops: not changed while a
#: node commands (any node on the domain can call set_parameters; SROS2 aside, this is
#: the only gate).
SAFETY_CRITICAL = frozenset({
    "surge_force_max", "surge_force_min", "astern_below_mps", "yaw_moment_max",
    "thrust_max_n", "thrust_min_n", "arm_m", "odom_timeout_s", "cmd_timeout_s",
    "max_odom_age_s", "max_odom_lead_s", "max_cmd_lead_s",
    "max_reference_distance_m", "max_reference_lead_s"})


def same_call_refusal(names: set[str]) -> SetParametersResult | None:
    """A refusal for one call that touches `armed` and a safety-critical parameter."""
    touched = sorted(names & SAFETY_CRITICAL)
    if "armed" in names and touched:
        return result(False, f"{', '.join(touched)}: safety-critical, not changed in the same "
                             "call as armed (disarm, change them, then arm, in three calls)")
    return None


def safety_refusal(params, commanding: bool) -> SetParametersResult | None:
    """A refusal for a change of a safety-critical parameter while `commanding`, or in the
    same call as `armed`; else None."""
    same = same_call_refusal({p.name for p in params})
    if same is not None:
        return same
    touched = sorted(p.name for p in params if p.name in SAFETY_CRITICAL)
    if commanding and touched:
        return result(False, f"{', '.join(touched)}: safety-critical, not changed while "
                             "commanding (disarm first)")
    return None


#: The force and moment limits a commanding node should be told (a node without them
#: commands up to NO_LIMIT: what the vessel cannot give, F̂ told it was applied).
FORCE_LIMITS = ("surge_force_max", "surge_force_min", "yaw_moment_max")


def warn_undeclared_limits(node: Node, values: dict[str, Any]) -> list[str]:
    """Log one WARN naming the force or moment limits left at their "none declared" value
    (±NO_LIMIT); returns their names."""
    left = [n for n in FORCE_LIMITS if n in values and not declares_limit(values[n])]
    if left:
        node.get_logger().warn(
            f"{', '.join(left)} not declared ({NO_LIMIT:g}: none): commands are not held "
            "to what the vessel can give; set the vessel's limits (heol-usv params "
            "SCENARIO --boat writes them)")
    return left


def update_core(node: Node, core: Any, updates: dict[str, Any]) -> SetParametersResult:
    """Apply parameter updates to a core object (`core.params`, `core.set_params`): the
    new dataclass is validated first, so a refused update leaves the old values."""
    from dataclasses import fields, replace

    names = {f.name for f in fields(core.params)}
    changes = {k: v for k, v in updates.items() if k in names}
    if not changes:
        return result(True)
    try:
        core.set_params(replace(core.params, **changes))
    except (ConfigError, TypeError) as exc:
        return result(False, str(exc))
    node.get_logger().info(f"parameters updated: {changes}")
    return result(True)


def check_params_files(args: list[str]) -> None:
    """ConfigError for a `--params-file` that is missing or not YAML, before rcl sees it
    (rcl would log its own multi-line error first)."""
    import yaml

    from heol_usv_ros.config_files import load_params_file

    for i, arg in enumerate(args[:-1]):
        if arg != "--params-file":
            continue
        path = args[i + 1]
        try:
            with open(path) as fh:
                load_params_file(fh)
        except OSError as exc:
            raise ConfigError(f"params file {path}: {exc.strerror}") from None
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" line {mark.line + 1}:" if mark is not None else ""
            problem = getattr(exc, "problem", None) or "malformed YAML"
            raise ConfigError(f"params file {path}:{where} {problem}") from None


#: Set by SIGINT / SIGTERM: loops end, nodes close what they hold, the process exits 0.
STOP = threading.Event()


def running() -> bool:
    """False once a stop was asked for (signal) or the context is shut down."""
    return not STOP.is_set() and rclpy.ok()


#: [s] after a stop request, a process still alive prints every thread's stack (where it
#: is stuck: a middleware call that never returns) and exits with code 1.
SHUTDOWN_GRACE_S = 10.0


def _ask_stop(signum, frame) -> None:
    if not STOP.is_set():
        faulthandler.dump_traceback_later(SHUTDOWN_GRACE_S, exit=True)
    STOP.set()


def flush_publishers(node: Node, timeout_s: float = 2.0) -> None:
    """Wait (bounded) until subscribers acknowledged what was published: a process that
    exits right after its last publish would otherwise take it with it (a recorder
    still catching up loses the end of the run)."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + timeout_s
    for pub in list(node.publishers):
        left = deadline - time.monotonic()
        if left <= 0.0:
            break
        try:
            pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
        except Exception:  # noqa: BLE001 - best effort at shutdown
            pass


def run_node(make_node: Callable[[], Node], args: list[str] | None = None, *,
             message_info: bool | Callable[[Node], bool] = False,
             loop: Callable[[Node, Any], int | None] | None = None,
             close: Callable[[Node], None] | None = None) -> int:
    """Init rclpy, build the node, spin until Ctrl-C or SIGTERM, shut down cleanly.

    `message_info`: its callbacks read rclpy's MessageInfo (the SingleThreadedExecutor,
    the EventsExecutor cannot hand it over), or a function of the node built saying so;
    `loop(node, executor)`: its own main loop
    instead of spinning (its exit code); `close(node)`: before its publishers are flushed
    and it is destroyed. A bad params file, an unknown or out-of-range parameter gives one
    line on stderr and exit code 2.
    """
    info = message_info if isinstance(message_info, bool) else \
        (lambda nodes: message_info(nodes[0]))
    return run_nodes(lambda: [make_node()], args, message_info=info,
                     loop=(lambda nodes, ex: loop(nodes[0], ex)) if loop else None,
                     close=close)


def run_nodes(make_nodes: Callable[[], list[Node]], args: list[str] | None = None, *,
              message_info: bool | Callable[[list[Node]], bool] = False,
              loop: Callable[[list[Node], Any], int | None] | None = None,
              close: Callable[[Node], None] | None = None) -> int:
    """`run_node` for several nodes in one process, on one executor."""
    from rclpy.exceptions import (
        InvalidParameterTypeException,
        InvalidParameterValueException,
        ParameterException,
    )
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.experimental import EventsExecutor

    args = sys.argv if args is None else args
    prog = args[0].rsplit("/", 1)[-1] if args else "node"
    # Our own handlers, not rclpy's: a flag checked between spins cannot be lost, whatever
    # the executor is doing when the signal comes.
    signal.signal(signal.SIGINT, _ask_stop)
    signal.signal(signal.SIGTERM, _ask_stop)
    # `kill -USR1 PID`: every thread's stack on stderr, the node running on (C-level: it
    # answers even when the interpreter is blocked in a middleware call).
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    try:
        check_params_files(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except ConfigError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - RCLError for a missing/malformed params file
        print(f"{prog}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    nodes: list[Node] = []
    executor = None
    code = 0
    try:
        nodes = make_nodes()
        # Everything built so far lives as long as the nodes: keep the collector off it, so
        # that a collection cannot stall a control step.
        gc.collect()
        gc.freeze()
        # rclpy 7.1's EventsExecutor (4-7x faster) cannot hand a callback its MessageInfo
        # ("SystemError: null argument to internal routine"): the nodes that read it, to
        # tell a second writer on a command topic (authority.py), take the other one.
        wants = message_info if isinstance(message_info, bool) else message_info(nodes)
        executor = SingleThreadedExecutor() if wants else EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        if loop is not None:
            code = loop(nodes, executor) or 0
        else:
            while running():
                executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ConfigError, InvalidParameterTypeException, InvalidParameterValueException,
            ParameterException) as exc:
        print(f"{prog}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        code = 2
    finally:
        for node in nodes:
            if close is not None:
                close(node)
            flush_publishers(node)
        if executor is not None:
            # Off the executor before they are destroyed: the events executor keeps
            # callbacks on the nodes' entities and a timer thread (an autopilot died of
            # SIGSEGV at a launch's Ctrl-C once, destroyed while still attached).
            executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
