"""ROS 2 graph benchmarks (separate processes over loopback). Prints numbers.

    .venv/bin/python bench/ros_graph.py lockstep        # S2 lockstep real-time factor
    .venv/bin/python bench/ros_graph.py latency         # odom -> cmd/yaw_moment, realtime
    .venv/bin/python bench/ros_graph.py fleet [--max N] # vessels that keep 100 Hz
    .venv/bin/python bench/ros_graph.py fleet --both --sizes 1 3 6  # beside the composed
    .venv/bin/python bench/ros_graph.py fleet --both --scenario s3_otter_figure8 --sizes 1 2

Targets (issue 3): lockstep >= 5x real time; latency median < 1.5 ms, p99 < 4 ms; fleet:
the largest N with no missed step, CPU per vessel.
Each command runs in its own ROS_DOMAIN_ID (domain_coordinator) on loopback.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parent.parent
HEOL_USV = [sys.executable, "-m", "heol_usv_ros.tools.cli"]


def _env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.setdefault("ROS_LOG_DIR", tempfile.mkdtemp(prefix="heol_bench_log_"))
    return env


def _sim_summary(log: Path) -> dict[str, float]:
    text = log.read_text()
    m = re.search(r"in ([\d.]+) s wall \(([\d.]+)x real time\); resent odometry (\d+), reply "
                  r"timeouts (\d+), missed realtime ticks (\d+), late replies (\d+), worst tick "
                  r"lateness ([\d.]+) ms", text)
    if not m:
        raise SystemExit(f"no summary in {log}:\n{text[-2000:]}")
    keys = ("wall_s", "rtf", "resends", "timeouts", "missed_ticks", "late_replies",
            "max_late_ms")
    return dict(zip(keys, map(float, m.groups())))


def bench_lockstep(args) -> None:
    from domain_coordinator import domain_id

    with domain_id() as dom, tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        t0 = time.perf_counter()
        subprocess.run(HEOL_USV + ["run", "s2_otter_circle", "--out", str(out), "--no-figures"],
                       env=_env(dom), check=True, capture_output=True)
        total = time.perf_counter() - t0
        s = _sim_summary(out / "logs" / "sim.log")
        m = json.loads((out / "metrics.json").read_text())
    print("lockstep S2 (120 s simulated), 5 processes incl. recorder, 2 hops per step")
    print(f"  stepping: {s['wall_s']:.2f} s wall = {s['rtf']:.1f}x real time "
          f"({s['wall_s'] / 12001 * 1e3:.3f} ms per step)  [target >= 5x]")
    print(f"  whole command (start, discovery, stop, bag analysis): {total:.1f} s")
    print(f"  RMS after 60 s: {m['rms_error_m']:.5f} m (offline: 0.05188 m)")


# -- latency ---------------------------------------------------------------------------
def _relay_main() -> None:
    """Baseline: a minimal Python node answering odom with a yaw moment right away."""
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    from heol_usv_ros.nodes.runtime import QOS_STREAM

    rclpy.init()
    node = rclpy.create_node("relay")
    pub = node.create_publisher(WrenchStamped, "cmd/yaw_moment", QOS_STREAM)

    def cb(msg):
        out = WrenchStamped()
        out.header.stamp = msg.header.stamp
        pub.publish(out)

    node.create_subscription(Odometry, "odom", cb, QOS_STREAM)
    ex = EventsExecutor()
    ex.add_node(node)
    try:
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()


def _measure_latency(seconds: float, rate_hz: float, odom_subscribers: int = 1) -> list[float]:
    import rclpy
    from builtin_interfaces.msg import Time
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rclpy.experimental import EventsExecutor

    from heol_usv_ros.nodes.runtime import QOS_STREAM

    rclpy.init()
    node = rclpy.create_node("latency_probe")
    sent: dict[int, float] = {}
    lat: list[float] = []

    def on_yaw(msg):
        ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        t = sent.pop(ns, None)
        if t is not None:
            lat.append(time.perf_counter() - t)

    pub = node.create_publisher(Odometry, "odom", QOS_STREAM)
    node.create_subscription(WrenchStamped, "cmd/yaw_moment", on_yaw, QOS_STREAM)
    ex = EventsExecutor()
    ex.add_node(node)
    deadline = time.monotonic() + 30
    # Every node of the graph must have matched before the clock starts (else the first
    # seconds go unanswered and count as lost replies).
    while (node.count_subscribers("odom") < odom_subscribers
           or node.count_publishers("cmd/yaw_moment") < 1):
        ex.spin_once(timeout_sec=0.05)
        if time.monotonic() > deadline:
            raise SystemExit("the graph did not come up")
    h = 1.0 / rate_hz
    warm = int(2.0 * rate_hz)
    n = int(seconds * rate_hz) + warm
    start = time.monotonic()
    t0_ns = time.time_ns()  # stamps on the wall clock: the nodes refuse stale odometry
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = "odom", "base_link"
    for k in range(n):
        a = 0.1 * k * h
        ns = t0_ns + round(k * h * 1e9)
        msg.header.stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
        msg.pose.pose.position.x, msg.pose.pose.position.y = 20 * math.cos(a), 20 * math.sin(a)
        psi = a + math.pi / 2
        msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = math.sin(psi / 2), \
            math.cos(psi / 2)
        msg.twist.twist.linear.x = 2.0
        if k == warm:
            lat.clear()
        sent[ns] = time.perf_counter()
        pub.publish(msg)
        while True:
            remaining = start + (k + 1) * h - time.monotonic()
            if remaining <= 0:
                break
            ex.spin_once(timeout_sec=remaining)
    t_end = time.monotonic() + 0.2
    while time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.02)
    rclpy.try_shutdown()
    return lat


def _latency_child(seconds: float, rate: float, out: str, odom_subscribers: int) -> None:
    Path(out).write_text(json.dumps(_measure_latency(seconds, rate, odom_subscribers)))


def bench_latency(args) -> None:
    from domain_coordinator import domain_id

    from heol_usv_ros.tools.run import child_env, executable

    rows = []
    for label in ("baseline: one relay node", "guidance + autopilot (sync_heading)"):
        with domain_id() as dom, tempfile.TemporaryDirectory() as tmp:
            env = {**child_env(), **_env(dom)}
            params = Path(tmp) / "p.yaml"
            subprocess.run(HEOL_USV + ["params", "s2_otter_circle", "--out", str(params)],
                           env=env, check=True)
            data = yaml.safe_load(params.read_text())
            for section in data.values():  # one section per node
                section["ros__parameters"]["use_sim_time"] = False
            # The probe sends a 20 m circle stamped on the wall clock; the reference starts
            # now (the replies, not the tracking, are measured).
            data["/**/trajectory"]["ros__parameters"].update(start_now=True,
                                                             duration_s=args.seconds + 30)
            params.write_text(yaml.safe_dump(data))
            if label.startswith("baseline"):
                procs = [subprocess.Popen([sys.executable, __file__, "_relay"], env=env)]
            else:
                procs = [subprocess.Popen([str(executable(n)), "--ros-args", "--params-file",
                                           str(params)], env=env, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL)
                         for n in ("trajectory", "guidance", "autopilot")]
            res = Path(tmp) / "lat.json"
            subscribers = 1 if label.startswith("baseline") else 2  # guidance, autopilot
            subprocess.run([sys.executable, __file__, "_probe", str(args.seconds),
                            str(args.rate), str(res), str(subscribers)], env=env, check=True)
            for p in procs:
                p.send_signal(2)
            for p in procs:
                p.wait(timeout=20)
            lat = sorted(json.loads(res.read_text()))
        if not lat:
            raise SystemExit(f"{label}: no reply received")
        q = lambda f: lat[min(len(lat) - 1, int(f * len(lat)))] * 1e3  # noqa: E731
        rows.append((label, len(lat), q(0.5), q(0.99), lat[-1] * 1e3))
    print(f"odometry publish -> cmd/yaw_moment receipt, {args.rate:g} Hz for {args.seconds:g} s"
          " (after 2 s warm-up), loopback, separate processes")
    print(f"  {'graph':<38} {'replies':>8} {'median':>9} {'p99':>9} {'max':>9}  [ms]")
    for label, n, med, p99, mx in rows:
        print(f"  {label:<38} {n:8d} {med:9.3f} {p99:9.3f} {mx:9.3f}")
    print("  target: median < 1.5 ms, p99 < 4 ms")


CONTROL_STACK = ("guidance", "autopilot", "allocator", "controllers")


def _children(pid: int) -> list[int]:
    """Every descendant of pid (Linux /proc)."""
    parent: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                pass
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def _cpu_by_executable(pid: int) -> dict[str, float]:
    """CPU seconds so far of each descendant of pid, by the executable's name."""
    tick = os.sysconf("SC_CLK_TCK")
    cpu: dict[str, float] = {}
    for c in _children(pid):
        try:
            fields = Path(f"/proc/{c}/stat").read_text().rsplit(")", 1)[1].split()
            argv = Path(f"/proc/{c}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        names = [Path(a.decode(errors="replace")).name for a in argv[:2]]
        name = next((x for x in names if x in CONTROL_STACK + ("sim", "recorder",
                                                                  "trajectory")), names[0])
        cpu[name] = cpu.get(name, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    return cpu


def _steady_cpu(proc: subprocess.Popen, sim_log: Path, seconds: float) -> dict[str, float]:
    """CPU share [of one core] of each executable while the graph steps (after start-up:
    a boat runs for hours), sampled over the middle half of the run."""
    t0 = time.monotonic()
    while proc.poll() is None and time.monotonic() - t0 < 300:
        if sim_log.exists() and "graph ready" in sim_log.read_text():
            break
        time.sleep(0.1)
    time.sleep(seconds * 0.25)
    a, ta = _cpu_by_executable(proc.pid), time.monotonic()
    time.sleep(seconds * 0.5)
    b, tb = _cpu_by_executable(proc.pid), time.monotonic()
    return {k: (b[k] - a.get(k, 0.0)) / (tb - ta) for k in b if proc.poll() is None}


def _fleet_run(base: dict, n: int, seconds: float, composed: bool) -> dict | None:
    """One realtime fleet run of n vessels: the simulator's summary, CPU per vessel (over
    the whole run, and while stepping: all processes and the control stack alone), RMS."""
    from domain_coordinator import domain_id

    with domain_id() as dom, tempfile.TemporaryDirectory() as tmp:
        scen = Path(tmp) / "fleet.yaml"
        scen.write_text(yaml.safe_dump(base))
        out = Path(tmp) / "run"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.Popen(HEOL_USV + ["run", str(scen), "--mode", "realtime",
                                            "--vessels", str(n), "--out", str(out),
                                            "--no-figures"] + (["--composed"] if composed
                                                               else []),
                                env=_env(dom), stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        steady = _steady_cpu(proc, out / "logs" / "sim.log", seconds)
        _, stderr = proc.communicate()
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode != 0:
            lines = stderr.strip().splitlines() or [f"exit code {proc.returncode}"]
            # heol-usv's first line names the node; the node's own last line says why.
            print(f"  {n:3d} {'one' if composed else 'per node':>10} run failed: "
                  f"{lines[0][:160]} ... {lines[-1].strip()[-240:]}")
            return None
        s = _sim_summary(out / "logs" / "sim.log")
        m = json.loads((out / "metrics.json").read_text())
        s["rms"] = max(v["rms_error_m"] for v in m["vessels"].values()) if "vessels" in m \
            else m["rms_error_m"]
    cpu = (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
    s["cpu_per_vessel"] = cpu / seconds / n
    s["steady_per_vessel"] = sum(steady.values()) / n
    s["stack_per_vessel"] = sum(v for k, v in steady.items() if k in CONTROL_STACK) / n
    s["by_executable"] = steady
    return s


def reference_loop_ms() -> float:
    """[ms] a fixed pure-Python loop, best of 3: how fast this machine is right now. On a
    shared VM it moves by up to 2x from one minute to the next (0.39-0.70 s for the same
    loop, idle, 22 Dec 2026); a fleet run is read beside it."""
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        s = 0
        for i in range(300_000):
            s += i * i
        best = min(best, time.perf_counter() - t)
    return best * 1e3


def bench_fleet(args) -> None:
    from heol_usv_ros.config_files import resolve_scenario_path

    base = yaml.safe_load(resolve_scenario_path(args.scenario).read_text())
    base.update(duration_s=float(args.seconds), settle_after_s=float(args.seconds) / 2)
    kinds = [False, True] if args.both else [args.composed]
    print(f"fleet of {args.scenario} in realtime mode at 100 Hz, {args.seconds:g} s per run, "
          f"{os.cpu_count()} cores")
    print(f"  {'N':>3} {'processes':>10} {'missed ticks':>13} {'late replies':>13} "
          f"{'worst late':>10} {'CPU/vessel':>11} {'stepping':>9} {'stack':>6} "
          f"{'worst RMS':>10} {'ref loop':>8}")
    best = {k: 0 for k in kinds}
    sizes = args.sizes or range(1, args.max + 1)
    for n in sizes:
        for composed in kinds:  # alternating: both see the same machine
            ref_ms = reference_loop_ms()
            s = _fleet_run(base, n, args.seconds, composed)
            if s is None:  # printed; the other runs still tell something
                continue
            steps = n * args.seconds * 100
            ok = s["missed_ticks"] == 0 and s["late_replies"] <= 0.001 * steps
            print(f"  {n:3d} {'one' if composed else 'per node':>10} "
                  f"{int(s['missed_ticks']):13d} {int(s['late_replies']):13d} "
                  f"{s['max_late_ms']:10.1f} {s['cpu_per_vessel'] * 100:10.0f}% "
                  f"{s['steady_per_vessel'] * 100:8.0f}% {s['stack_per_vessel'] * 100:5.0f}% "
                  f"{s['rms']:10.4f} {ref_ms:8.1f}{'' if ok else '  <- missed steps'}")
            if ok:
                best[composed] = max(best[composed], n)
            print("      while stepping, % of a core: " + ", ".join(
                f"{k} {v * 100:.0f}" for k, v in sorted(s["by_executable"].items(),
                                                        key=lambda kv: -kv[1])))
    for composed, n in best.items():
        print(f"  largest fleet with no missed tick and <= 0.1 % late replies "
              f"({'controllers in one process' if composed else 'one process per node'}): {n}")
    print("  missed tick: the simulator stepped more than one period late; late reply: a "
          "step's commands arrived after the next tick (held one period more). CPU per "
          "vessel: % of one core over the run, every process incl. the simulator, "
          "trajectories, recorder, start-up and bag analysis; stepping: the same over the "
          "middle half of the run; stack: of that, guidance, autopilot and allocator (or the "
          "one controllers process), what a boat's computer carries besides its driver. ref "
          "loop [ms]: a fixed Python loop timed just before the run (the machine's speed "
          "then; on a shared VM it moves by up to 2x).")


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "_relay":
        return _relay_main()
    if len(sys.argv) > 1 and sys.argv[1] == "_probe":
        return _latency_child(float(sys.argv[2]), float(sys.argv[3]), sys.argv[4],
                              int(sys.argv[5]))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    sub.add_parser("lockstep").set_defaults(func=bench_lockstep)
    lat = sub.add_parser("latency")
    lat.add_argument("--seconds", type=float, default=20.0)
    lat.add_argument("--rate", type=float, default=100.0)
    lat.set_defaults(func=bench_latency)
    fl = sub.add_parser("fleet")
    fl.add_argument("--max", type=int, default=8)
    fl.add_argument("--seconds", type=float, default=20.0)
    fl.add_argument("--sizes", type=int, nargs="*", help="fleet sizes (default 1..max)")
    fl.add_argument("--scenario", default="s2_otter_circle",
                    help="each vessel's scenario (s3_otter_figure8: twin thrusters, the "
                         "allocator in the graph)")
    fl.add_argument("--composed", action="store_true",
                    help="guidance, autopilot, allocator of all vessels in one process")
    fl.add_argument("--both", action="store_true",
                    help="one process per node and the composed process, alternating")
    fl.set_defaults(func=bench_fleet)
    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
