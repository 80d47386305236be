"""Helpers shared by the nodes: stamps, yaw quaternions, QoS, parameters, the main loop."""

from __future__ import annotations

import difflib
import gc
import math
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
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

from .stamps import stamp_to_ns, stamp_to_s, yaw_of_quaternion  # noqa: F401 - re-exported
from .validation import ConfigError

#: Reliable, keep last 20: commands and odometry must not be dropped in lockstep.
QOS_STREAM = QoSProfile(depth=20, history=HistoryPolicy.KEEP_LAST,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
#: Publishers keep a deep history: a slow reliable reader (the recorder on a loaded
#: machine) catches up instead of losing samples. Control subscribers keep QOS_STREAM.
QOS_PUB = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.VOLATILE)
#: Latched (transient local, depth 1): references and paths for late joiners.
QOS_LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


def ns_to_stamp(ns: int) -> Time:
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def s_to_ns(t: float) -> int:
    return round(t * 1e9)


def set_yaw_quaternion(q: Any, psi: float) -> None:
    """Write the quaternion of a pure yaw ψ [rad] into q (geometry_msgs/Quaternion)."""
    q.x = 0.0
    q.y = 0.0
    q.z = math.sin(0.5 * psi)
    q.w = math.cos(0.5 * psi)


@dataclass(frozen=True)
class Param:
    """A parameter declaration: name, default, description with unit, and range."""

    name: str
    default: Any
    description: str
    lo: float | None = None
    hi: float | None = None
    read_only: bool = False


def declare_all(node: Node, params: Iterable[Param]) -> dict[str, Any]:
    """Declare each parameter with a ParameterDescriptor; returns {name: value}."""
    values = {}
    for p in params:
        desc = ParameterDescriptor(description=p.description, read_only=p.read_only)
        if p.lo is not None or p.hi is not None:
            lo = -math.inf if p.lo is None else p.lo
            hi = math.inf if p.hi is None else p.hi
            if isinstance(p.default, bool) or not isinstance(p.default, (int, float)):
                pass
            elif isinstance(p.default, int):
                desc.integer_range = [IntegerRange(from_value=int(max(lo, -2**62)),
                                                   to_value=int(min(hi, 2**62)), step=0)]
            else:
                desc.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                                to_value=float(hi), step=0.0)]
        values[p.name] = node.declare_parameter(p.name, p.default, desc).value
    check_no_unknown_overrides(node)
    return values


def check_no_unknown_overrides(node: Node) -> None:
    """Raise ConfigError for a parameter given to the node (params file, -p) but never
    declared: rclpy silently ignores those, which hides typos in params files."""
    overrides = getattr(node, "_parameter_overrides", {}) or {}
    for name in overrides:
        if name.startswith("qos_overrides.") or node.has_parameter(name):
            continue
        close = difflib.get_close_matches(name, list(node._parameters), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ConfigError(f"{node.get_fully_qualified_name()}: unknown parameter '{name}'{hint}")


def result(ok: bool, reason: str = "") -> SetParametersResult:
    return SetParametersResult(successful=ok, reason=reason)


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

    for i, arg in enumerate(args[:-1]):
        if arg != "--params-file":
            continue
        path = args[i + 1]
        try:
            with open(path) as fh:
                yaml.safe_load(fh)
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


def _ask_stop(signum, frame) -> None:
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


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """Init rclpy, build the node, spin until Ctrl-C or SIGTERM, shut down cleanly.

    A bad params file, an unknown or out-of-range parameter gives one line on stderr and
    exit code 2.
    """
    from rclpy.exceptions import (
        InvalidParameterTypeException,
        InvalidParameterValueException,
        ParameterException,
    )
    from rclpy.experimental import EventsExecutor

    args = sys.argv if args is None else args
    prog = args[0].rsplit("/", 1)[-1] if args else "node"
    # Our own handlers, not rclpy's: a flag checked between spins cannot be lost, whatever
    # the executor is doing when the signal comes.
    signal.signal(signal.SIGINT, _ask_stop)
    signal.signal(signal.SIGTERM, _ask_stop)
    try:
        check_params_files(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except ConfigError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - RCLError for a missing/malformed params file
        print(f"{prog}: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        node = make_node()
        # Everything built so far lives as long as the node: keep the collector off it, so
        # that a collection cannot stall a control step.
        gc.collect()
        gc.freeze()
        executor = EventsExecutor()
        executor.add_node(node)
        loop = getattr(node, "main_loop", None)
        if loop is not None:
            code = loop(executor) or 0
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
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            flush_publishers(node)
            node.destroy_node()
        rclpy.try_shutdown()
    return code
