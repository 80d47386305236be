"""`heol-usv`: offline simulation, ROS 2 runs, and offline checks of their bags."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from heol_usv_ros.config_files import writable_file, writable_output
from heol_usv_ros.contract.controllers import REGISTRY
from heol_usv_ros.control.names import CONTROLLERS, controller_name
from heol_usv_ros.errors import BagError
from heol_usv_ros.validation import ConfigError


def _table(metrics: dict) -> str:
    rows = [
        ("scenario", metrics["scenario"]),
        ("controller", metrics["controller"]),
        (f"RMS error after {metrics['settle_after_s']:g} s [m]", f"{metrics['rms_error_m']:.4g}"),
        (f"max error after {metrics['settle_after_s']:g} s [m]", f"{metrics['max_error_m']:.4g}"),
        ("final error [m]", f"{metrics['final_error_m']:.4g}"),
        ("F_hat mean, last 10 s [m/s²]",
         "({:.3f}, {:.3f})".format(*metrics["fhat_mean_last10s"])),
        ("disturbance mean, last 10 s [m/s²]",
         "({:.3f}, {:.3f})".format(*metrics["disturbance_mean_last10s"])),
    ]
    from heol_usv_ros.tools.planned import lines_text

    for m in metrics.get("missions", []):
        rows.append((f"mission {m['mission']} ({m['kind']}, {lines_text(m['lines'])}, from "
                     f"{m['t_start_s']:.1f} s)",
                     f"{100 * m['rms_cross_track_m']:.2f} cm RMS, "
                     f"{100 * m['max_cross_track_m']:.2f} cm max off its lines "
                     f"({m['along_line_samples']} samples along them); outside the area "
                     f"{m['outside_area_s']:.1f} s, at most {m['max_outside_area_m']:.1f} m; "
                     f"join {m['join_s']:.1f} s, surge force {m['join_min_tau_u']:.1f} to "
                     f"{m['join_max_tau_u']:.1f} N"))
        for r in m.get("restarts", []):
            rows.append((f"  {r['kind']} at {r['t_s']:.1f} s", f"join {r['join_s']:.1f} s, "
                         f"surge force {r['join_min_tau_u']:.1f} to "
                         f"{r['join_max_tau_u']:.1f} N"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def write_results(log, scenario_name: str, law: str, settle_after_s: float, out: Path,
                  figures: bool = True) -> dict:
    """metrics.json and the figures of one vessel's run into `out`; returns the metrics."""
    from heol_usv_ros.tools.metrics import json_safe, tracking_metrics
    from heol_usv_ros.tools.plots import write_figures

    metrics = tracking_metrics(log, settle_after_s, scenario_name, law)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(json_safe(metrics), indent=2) + "\n")
    if figures:
        write_figures(log, out, f"{scenario_name} — {law}")
    return metrics


def _load(args: argparse.Namespace):
    from heol_usv_ros.tools.scenario import load_scenario

    return load_scenario(args.scenario)


def cmd_simulate(args: argparse.Namespace) -> int:
    from heol_usv_ros.tools.compare import controller_setup
    from heol_usv_ros.tools.simulate import run_offline

    base = _load(args)
    if args.controller:
        name = controller_name(args.controller, "--controller")
    else:  # the scenario's own law, by its controller name
        name = next(c for c, law in CONTROLLERS.items() if law == base.controller.law)
    scenario, guidance = controller_setup(base, name)
    out = writable_output(Path(args.out or f"out/{scenario.name}-{name}"))
    metrics = write_results(run_offline(scenario, guidance), scenario.name, name,
                            scenario.settle_after_s, out, not args.no_figures)
    print(_table(metrics))
    print(f"  wrote {out}/metrics.json" + ("" if args.no_figures else " and figures"))
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from heol_usv_ros.contract.fleet import fleet_namespaces
    from heol_usv_ros.tools.bags import read_run
    from heol_usv_ros.tools.run import RunError, run_graph

    scenario = _load(args)
    if args.controller:
        raise ConfigError("--controller: set controller.law in the scenario for a ROS run")
    law = scenario.controller.law if args.guidance == "heol" else args.guidance
    out = Path(args.out or f"out/{scenario.name}-{args.mode}"
               + ("" if args.guidance == "heol" else f"-{args.guidance}"))
    if args.out is None and (out / "bag").exists():
        import time

        out = out.with_name(out.name + time.strftime("-%Y%m%d-%H%M%S"))  # keep earlier runs
    if args.vessels < 1:
        raise ConfigError(f"--vessels: must be >= 1, got {args.vessels}")
    writable_output(out)
    print(f"running {scenario.name} ({args.mode}, {args.vessels} vessel(s)) -> {out}",
          flush=True)
    try:
        bag = run_graph(scenario, args.scenario, out, args.mode, args.vessels,
                        guidance=args.guidance, composed=args.composed)
    except RunError as exc:
        print(f"heol-usv: error: {exc}", file=sys.stderr)
        return 1
    summary = {}
    for ns in fleet_namespaces(args.vessels):
        log = read_run(bag, ns)
        target = out / ns if ns else out
        m = write_results(log, scenario.name, law, scenario.settle_after_s, target,
                          not args.no_figures)
        m["mode"], m["namespace"] = args.mode, ns or "/"
        summary[ns or "/"] = m
        print(_table(m))
    if args.vessels > 1:
        from heol_usv_ros.tools.metrics import json_safe

        (out / "metrics.json").write_text(json.dumps(json_safe(
            {"scenario": scenario.name, "controller": law, "mode": args.mode,
             "vessels": summary}), indent=2) + "\n")
    print(f"  wrote {out}/metrics.json, bag {bag}")
    return 0


def _run_context(bag: Path) -> tuple[str, str, float | None, Path | None]:
    """(scenario name, controller, settle_after_s, params file) of a bag written by
    `heol-usv run` (its params.yaml lies beside the bag); fallbacks for any other bag."""
    from heol_usv_ros.tools.replay import node_params
    from heol_usv_ros.tools.scenario import load_scenario

    params = bag.parent / "params.yaml"
    if not params.is_file():
        return bag.name, "unknown", None, None
    sim = node_params(params, "sim")
    law = node_params(params, "guidance").get("law", "unknown")
    try:
        scenario = load_scenario(sim["scenario"])
        return scenario.name, law, scenario.settle_after_s, params
    except (KeyError, ConfigError):
        return bag.name, law, None, params


def cmd_analyze(args: argparse.Namespace) -> int:
    from heol_usv_ros.tools.bags import read_run, vessel_namespaces
    from heol_usv_ros.tools.metrics import json_safe
    from heol_usv_ros.tools.planned import (
        mission_figures,
        mission_metrics,
        planned_missions,
        restarts_of,
    )

    bag = Path(args.bag)
    name, law, settle, _ = _run_context(bag)
    if args.settle_after is not None:
        if not (math.isfinite(args.settle_after) and args.settle_after >= 0.0):
            raise ConfigError(f"--settle-after: a time in seconds >= 0, got "
                              f"{args.settle_after}")
        settle = args.settle_after
    limits = _read_limits(Path(args.check)) if args.check else None
    namespaces = [args.namespace.strip("/")] if args.namespace is not None \
        else vessel_namespaces(bag)
    out = writable_output(Path(args.out)) if args.out else None
    results, failures = {}, []
    for ns in namespaces:
        log = read_run(bag, ns, progress=None if not args.json else False)
        if settle and log.t.size and settle > log.t[-1]:
            raise ConfigError(f"--settle-after: {settle:g} s is after the end of the run "
                              f"({log.t[-1]:.3f} s)")
        if out is not None:
            m = write_results(log, name, law, settle or 0.0, out / ns if ns else out,
                              not args.no_figures)
        else:
            from heol_usv_ros.tools.metrics import tracking_metrics

            m = tracking_metrics(log, settle or 0.0, name, law)
        m["namespace"] = ns or "/"
        missions = planned_missions(bag, ns)
        if missions:  # against the lines the user planned, per mission
            m["missions"] = mission_metrics(log, missions, restarts_of(bag, ns))
            if out is not None:
                target = out / ns if ns else out
                if not args.no_figures:
                    mission_figures(log, missions, m["missions"], target)
                (target / "metrics.json").write_text(json.dumps(json_safe(m), indent=2)
                                                     + "\n")
        results[ns or "/"] = m
        if limits:
            failures += [f"{ns or '/'}: {f}" for f in _check(m, limits)]
    report = results[next(iter(results))] if len(results) == 1 else {"vessels": results}
    if out is not None and len(results) > 1:
        (out / "metrics.json").write_text(json.dumps(json_safe(report), indent=2) + "\n")
    if args.json:
        print(json.dumps(json_safe(report), indent=2))
    else:
        for m in results.values():
            print(_table(m))
    for f in failures:
        print(f"heol-usv: check failed: {f}", file=sys.stderr)
    return 1 if failures else 0


_LIMIT_KEYS = ("rms_error_m", "max_error_m", "final_error_m", "max_abs_tau_u", "max_abs_tau_r")


def _read_limits(path: Path) -> dict[str, tuple[float, float]]:
    """{metric: (lo, hi)} from `metric: hi` or `metric: {min: lo, max: hi}`."""
    import math

    import yaml

    from heol_usv_ros.validation import number, reject_unknown, section

    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read limits ({exc.strerror})") from None
    except yaml.YAMLError:
        raise ConfigError(f"{path}: malformed YAML") from None
    data = section(data, str(path))
    reject_unknown(data, set(_LIMIT_KEYS), f"{path}: ")
    limits = {}
    for key, value in data.items():
        if isinstance(value, dict):
            reject_unknown(value, {"min", "max"}, f"{path}: {key}.")
            limits[key] = (number(value, "min", f"{path}: {key}.", default=-math.inf),
                           number(value, "max", f"{path}: {key}.", default=math.inf))
        else:
            limits[key] = (-math.inf, number(data, key, f"{path}: "))
    return limits


def _check(metrics: dict, limits: dict[str, tuple[float, float]]) -> list[str]:
    out = []
    for key, (lo, hi) in limits.items():
        value = metrics.get(key)
        if value is None or not (lo <= value <= hi):
            out.append(f"{key} = {value} outside [{lo}, {hi}]")
    return out


def cmd_replay(args: argparse.Namespace) -> int:
    from heol_usv_ros.tools.bags import vessel_namespaces
    from heol_usv_ros.tools.replay import replay

    bag = Path(args.bag)
    params = Path(args.params) if args.params else _run_context(bag)[3]
    if params is None:
        raise ConfigError(f"--params: {bag} has no params.yaml beside it; give the params "
                          "file the run used")
    namespaces = [args.namespace.strip("/")] if args.namespace is not None \
        else vessel_namespaces(bag)
    results = {}
    for ns in namespaces:
        r = replay(bag, params, ns)
        results[ns or "/"] = r.as_dict()
        if not args.json:
            print(f"{ns or '/'}: replayed {r.samples} odometry samples with {params}, "
                  f"compared {r.compared}")
            for key, unit in (("tau_u", "N"), ("psi_ref", "rad"), ("tau_r", "N·m")):
                print(f"  {key:<8} largest difference {r.max_abs[key]:.3e} {unit} "
                      f"(relative {r.max_rel[key]:.3e}) at t = {r.t_worst[key]:.2f} s")
    if args.json:
        from heol_usv_ros.tools.metrics import json_safe

        print(json.dumps(json_safe(results), indent=2))
    return 0


def cmd_viz(args: argparse.Namespace) -> int:
    from heol_usv_ros.config_files import config_dir
    from heol_usv_ros.tools.viz import write_viz

    out = writable_output(Path(args.out or f"viz-{args.namespace.strip('/') or 'root'}"))
    for path in write_viz(config_dir() / "viz", args.namespace, out):
        print(path)
    return 0


def cmd_params(args: argparse.Namespace) -> int:
    from heol_usv_ros.tools.params_files import dump_params, scenario_params

    if args.out:
        writable_file(Path(args.out))
    scenario = _load(args)
    if args.adapter != "none" and not args.boat:
        raise ConfigError("--adapter: only with --boat (a simulated run needs no adapter)")
    boat = (" --boat" if args.boat else "") + (
        f" --adapter {args.adapter}" if args.adapter != "none" else "")
    text = dump_params(scenario_params(scenario, args.scenario, args.mode, args.boat,
                                       args.adapter),
                       f"ROS 2 parameters of {scenario.name} for every node, any namespace"
                       + ("; for the vessel itself (launch/boat.launch.py): wall clock, "
                          "disarmed at start" if args.boat else "")
                       + f"; generated by: heol-usv params {args.scenario}{boat}")
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from heol_usv_ros.tools.compare import SCENARIOS, compare, markdown, write

    controllers = ([controller_name(c, "--controllers") for c in args.controllers.split(",")]
                   if args.controllers else list(REGISTRY))
    writable_output(Path(args.out))
    rows = compare(args.scenarios or list(SCENARIOS), controllers)
    print(markdown(rows))
    for path in write(rows, Path(args.out), figures=not args.no_figures):
        print(f"wrote {path}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from heol_usv_ros.config_files import config_dir
    from heol_usv_ros.tools.sweep import load_campaign, sweep

    path = Path(args.campaign)
    if not path.exists() and path.suffix not in (".yaml", ".yml"):
        path = config_dir() / "campaigns" / f"{args.campaign}.yaml"
    campaign = load_campaign(path)
    if args.workers < 1:
        raise ConfigError(f"--workers: must be >= 1, got {args.workers}")
    out = writable_output(Path(args.out or f"out/sweep-{campaign.name}"))
    t0 = time.perf_counter()
    rows = sweep(campaign, out, args.workers, args.dask, progress=not args.no_progress)
    failed = sum(r.get("status") != "ok" for r in rows)
    print(f"{len(rows)} cases ({failed} failed) in {time.perf_counter() - t0:.1f} s; wrote "
          f"{out}/results.csv, results.jsonl, summary.md and envelope figures")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="heol-usv", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="run a scenario offline (no ROS) and write metrics")
    sim.add_argument("scenario", help="YAML file, or a name under config/ (s1_hovercraft_line, "
                                      "s2_otter_circle, s3_otter_figure8, s4_otter_survey)")
    sim.add_argument("--controller", metavar="NAME",
                     help=f"{' | '.join(CONTROLLERS)} (default: the scenario's own)")
    sim.add_argument("--out", help="output folder (default out/SCENARIO-CONTROLLER)")
    sim.add_argument("--no-figures", action="store_true", help="write metrics.json only")
    sim.set_defaults(func=cmd_simulate)

    run = sub.add_parser("run", help="run a scenario as a ROS 2 graph (one process per node)")
    run.add_argument("scenario", help="YAML file, or a name under config/")
    run.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep",
                     help="lockstep: the simulator waits for each step's commands (fast, "
                          "reproducible); realtime: wall clock, commands held (default "
                          "lockstep)")
    run.add_argument("--vessels", type=int, default=1,
                     help="run N stacks in namespaces usv1..usvN, 60 m apart")
    run.add_argument("--out", help="output folder (default out/SCENARIO-MODE, or with the "
                                   "date appended if that one holds a run); must not hold a "
                                   "bag already")
    run.add_argument("--guidance", choices=tuple(REGISTRY), default="heol",
                     help="the controller in the guidance slot (default heol): "
                          + ", ".join(f"{c.name} ({c.executable})" for c in REGISTRY.values())
                          + "; los-pid with the LOS baseline's heading loop")
    run.add_argument("--composed", action="store_true",
                     help="every vessel's guidance, autopilot and allocator in one process "
                          "(the controllers executable) instead of one process per node")
    run.add_argument("--no-figures", action="store_true", help="write metrics.json only")
    run.set_defaults(func=cmd_run, controller=None)

    ana = sub.add_parser("analyze", help="metrics and figures from a rosbag2 bag (any "
                                         "recorder), without ROS")
    ana.add_argument("bag", help="bag directory (MCAP or sqlite3 storage)")
    ana.add_argument("--out", help="write metrics.json and figures into this folder")
    ana.add_argument("--json", action="store_true", help="print the metrics as JSON")
    ana.add_argument("--check", metavar="LIMITS.yaml",
                     help="exit 1 when a metric is outside its limit (metric: max, or "
                          "metric: {min, max}); keys: " + ", ".join(_LIMIT_KEYS))
    ana.add_argument("--namespace", help="vessel namespace (default: every vessel in the bag)")
    ana.add_argument("--settle-after", type=float,
                     help="errors over t >= this [s] (default: the run's scenario, else 0)")
    ana.add_argument("--no-figures", action="store_true")
    ana.set_defaults(func=cmd_analyze)

    rep = sub.add_parser("replay", help="recorded odometry and reference through the "
                                        "controller offline; largest command difference")
    rep.add_argument("bag", help="bag directory")
    rep.add_argument("--params", help="ROS 2 params file for guidance and autopilot "
                                      "(default: the params.yaml beside the bag)")
    rep.add_argument("--namespace", help="vessel namespace (default: every vessel)")
    rep.add_argument("--json", action="store_true")
    rep.set_defaults(func=cmd_replay)

    cmp_ = sub.add_parser("compare", help="HEOL against flatness + PID and line-of-sight + "
                                          "PID, offline: one table and figure per scenario")
    cmp_.add_argument("scenarios", nargs="*", help="YAML files or names under config/ "
                                                  "(default: all four scenarios)")
    cmp_.add_argument("--controllers", help="comma-separated subset of "
                      + ", ".join(REGISTRY) + " (default: all)")
    cmp_.add_argument("--out", default="out/compare",
                      help="folder for compare.md, compare.json, compare.png")
    cmp_.add_argument("--no-figures", action="store_true")
    cmp_.set_defaults(func=cmd_compare)

    swp = sub.add_parser("sweep", help="robustness campaign: many offline runs over axes, "
                                       "seeds and controllers, resumable, in parallel")
    swp.add_argument("campaign", help="campaign YAML (a file, or a name under "
                                      "config/campaigns/)")
    swp.add_argument("--out", help="results folder (default out/sweep-NAME); cases already "
                                   "in its results.jsonl are skipped")
    swp.add_argument("--workers", type=int, default=2,
                     help="local worker processes (default 2; 1: in this process)")
    swp.add_argument("--dask", metavar="ADDRESS",
                     help="run on an existing Dask cluster (tcp://host:8786) instead")
    swp.add_argument("--no-progress", action="store_true")
    swp.set_defaults(func=cmd_sweep)

    viz = sub.add_parser("viz", help="the RViz config and Foxglove layout for a vessel in "
                                     "a namespace (the shipped ones are the root's)")
    viz.add_argument("--namespace", required=True, help="the vessel's namespace (usv1)")
    viz.add_argument("--out", help="folder to write heol_usv.rviz and heol_usv.foxglove.json "
                                   "to (default viz-NAMESPACE)")
    viz.set_defaults(func=cmd_viz)

    par = sub.add_parser("params", help="print the ROS 2 params file of a scenario (all nodes, "
                                        "any namespace)")
    par.add_argument("scenario", help="YAML file, or a name under config/")
    par.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    par.add_argument("--boat", action="store_true",
                     help="for the vessel itself: no simulator, use_sim_time false, every "
                     "node disarmed at start, the reference starting with its node")
    par.add_argument("--adapter", choices=("none", "gnss_odometry", "ned_odometry"),
                     default="none",
                     help="with --boat: a section for the odometry adapter the boat needs, "
                          "its declared noise from the scenario's sensors (covariances "
                          "where the driver gives none) and its topics, to remap")
    par.add_argument("--out", help="write to this file instead of standard output")
    par.set_defaults(func=cmd_params, controller=None)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"heol-usv: error: {exc}", file=sys.stderr)
        return 2
    except BagError as exc:
        print(f"heol-usv: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


def entry() -> None:
    """The `heol-usv` command: `main`, then the exit with Ctrl-C ignored. Once the command
    is done (or stopped) there is nothing left to stop, and a SIGINT during the
    interpreter's exit (Python's handler gone, the default one back) killed it: exit -2
    instead of 0 or 130 (1 in 20 Ctrl-C's in test_sweep_interrupt on CI)."""
    import signal

    try:
        code = main()
    except KeyboardInterrupt:
        code = 130
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    entry()
