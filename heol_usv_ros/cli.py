"""`heol-usv`: offline simulation of the scenarios (and, later, runs and bag tools)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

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


def cmd_simulate(args: argparse.Namespace) -> int:
    from .metrics import tracking_metrics
    from .plots import write_figures
    from .scenario import load_scenario
    from .simulate import run_offline

    scenario = load_scenario(args.scenario)
    if args.controller:
        scenario = scenario.with_law(args.controller)
    law = scenario.guidance.law
    log = run_offline(scenario)
    metrics = tracking_metrics(log, scenario.settle_after_s, scenario.name, law)
    out = Path(args.out or f"out/{scenario.name}-{law}")
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if not args.no_figures:
        write_figures(log, out, f"{scenario.name} — {law}")
    print(_table(metrics))
    print(f"  wrote {out}/metrics.json" + ("" if args.no_figures else " and figures"))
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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"heol-usv: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
