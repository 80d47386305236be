"""`heol-usv`: offline simulation of the scenarios (and, later, runs and bag tools)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .bag_reader import BagError
from .guidance import LAWS
from .validation import ConfigError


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
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def write_results(log, scenario_name: str, law: str, settle_after_s: float, out: Path,
                  figures: bool = True) -> dict:
    """metrics.json and the figures of one vessel's run into `out`; returns the metrics."""
    from .metrics import json_safe, tracking_metrics
    from .plots import write_figures

    metrics = tracking_metrics(log, settle_after_s, scenario_name, law)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(json_safe(metrics), indent=2) + "\n")
    if figures:
        write_figures(log, out, f"{scenario_name} — {law}")
    return metrics


def _load(args: argparse.Namespace):
    from .scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if getattr(args, "controller", None):
        scenario = scenario.with_law(args.controller)
    return scenario


def cmd_simulate(args: argparse.Namespace) -> int:
    from .simulate import run_offline

    scenario = _load(args)
    law = scenario.guidance.law
    out = Path(args.out or f"out/{scenario.name}-{law}")
    metrics = write_results(run_offline(scenario), scenario.name, law, scenario.settle_after_s,
                            out, not args.no_figures)
    print(_table(metrics))
    print(f"  wrote {out}/metrics.json" + ("" if args.no_figures else " and figures"))
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from .bag_reader import read_run
    from .run import RunError, run_graph, vessel_namespaces

    scenario = _load(args)
    if args.controller:
        raise ConfigError("--controller: set controller.law in the scenario for a ROS run")
    law = scenario.guidance.law
    out = Path(args.out or f"out/{scenario.name}-{args.mode}")
    if args.vessels < 1:
        raise ConfigError(f"--vessels: must be >= 1, got {args.vessels}")
    print(f"running {scenario.name} ({args.mode}, {args.vessels} vessel(s)) -> {out}",
          flush=True)
    try:
        bag = run_graph(scenario, args.scenario, out, args.mode, args.vessels)
    except RunError as exc:
        print(f"heol-usv: error: {exc}", file=sys.stderr)
        return 1
    summary = {}
    for ns in vessel_namespaces(args.vessels):
        log = read_run(bag, ns)
        target = out / ns if ns else out
        m = write_results(log, scenario.name, law, scenario.settle_after_s, target,
                          not args.no_figures)
        m["mode"], m["namespace"] = args.mode, ns or "/"
        summary[ns or "/"] = m
        print(_table(m))
    if args.vessels > 1:
        from .metrics import json_safe

        (out / "metrics.json").write_text(json.dumps(json_safe(
            {"scenario": scenario.name, "controller": law, "mode": args.mode,
             "vessels": summary}), indent=2) + "\n")
    print(f"  wrote {out}/metrics.json, bag {bag}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="heol-usv", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="run a scenario offline (no ROS) and write metrics")
    sim.add_argument("scenario", help="YAML file, or a name under config/ (s1_hovercraft_line, "
                                      "s2_otter_circle)")
    sim.add_argument("--controller", choices=LAWS,
                     help="guidance law (default: the scenario's, heol)")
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
    run.add_argument("--out", help="output folder (default out/SCENARIO-MODE); must not hold "
                                   "a bag already")
    run.add_argument("--no-figures", action="store_true", help="write metrics.json only")
    run.set_defaults(func=cmd_run, controller=None)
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


if __name__ == "__main__":
    sys.exit(main())
