"""S3 on a boat and a site it was not tuned for: HEOL against flatness + PID.

Run: .venv/bin/python bench/envelope.py [--seeds 1 2 3] [--workers 2] [--scenario NAME]
     [--cases WORD ...]
Each case is the scenario as shipped with the RTK noise block, plus only what the case
says: the controller told m_u, beta or I_r wrong (the plant keeps its own), or a current or
a mean wind from another direction. Prints the RMS position error over the metrics window
(S3: lap 2), worst over the seeds, and the time a propeller command sits at its limit: the
"boat and site" table of doc/tuning.md.
"""

from __future__ import annotations

import argparse
import copy
import math
import time
from concurrent.futures import ProcessPoolExecutor

from sensors import RTK  # bench/ is on the path when this runs as a script

from heol_usv_ros.config_files import read_yaml, resolve_scenario_path
from heol_usv_ros.tools.compare import run_metrics
from heol_usv_ros.tools.scenario import load_scenario, scenario_from_dict
from heol_usv_ros.tools.simulate import run_offline


def toward(norm: float, deg: float) -> complex:
    """A world (ENU) vector of `norm` pointing `deg` degrees from east, counter-clockwise."""
    return norm * complex(math.cos(math.radians(deg)), math.sin(math.radians(deg)))


# case: (controller scale of m_u, beta; autopilot scale of I_r; current; mean wind [N])
CASES = {
    "right numbers": (1.0, 1.0, 1.0, None, None),
    "told m_u x0.5": (0.5, 1.0, 1.0, None, None),
    "told m_u x2": (2.0, 1.0, 1.0, None, None),
    "told beta x0.5": (1.0, 0.5, 1.0, None, None),
    "told beta x2": (1.0, 2.0, 1.0, None, None),
    "told I_r x0.5": (1.0, 1.0, 0.5, None, None),
    "told I_r x2": (1.0, 1.0, 2.0, None, None),
    "current 0.3 m/s toward 120 deg": (1.0, 1.0, 1.0, toward(0.3, 120), None),
    "current 0.4 m/s toward 120 deg": (1.0, 1.0, 1.0, toward(0.4, 120), None),
    "current 0.4 m/s toward 250 deg": (1.0, 1.0, 1.0, toward(0.4, 250), None),
    "wind 25 N toward 45 deg": (1.0, 1.0, 1.0, None, toward(25.0, 45)),
    "wind 30 N toward north": (1.0, 1.0, 1.0, None, toward(30.0, 90)),
}
CONTROLLERS = ("heol", "flatness-pid")


def run_case(args) -> tuple[str, str, int, float, float]:
    """One case, configured as a user would write it (the scenario file's keys), so that the
    rules of `control/defaults.py` see the numbers the controller is told."""
    case, controller, seed, name = args
    m_u, beta, I_r, current, wind = CASES[case]
    data = copy.deepcopy(read_yaml(resolve_scenario_path(name)))
    base = load_scenario(name)
    dist = data.setdefault("disturbances", {})
    dist["noise"] = {**RTK, "seed": seed}
    if current is not None:
        dist["current"] = [current.real, current.imag]
    if wind is not None:
        dist.setdefault("wind", {})["mean"] = [wind.real, wind.imag]
    ctrl = data.setdefault("controller", {})
    ctrl["m_u"] = base.controller.guidance.m_u * m_u
    ctrl["beta"] = base.controller.guidance.beta * beta
    data.setdefault("autopilot", {})["I_r"] = base.autopilot.I_r * I_r
    if controller == "flatness-pid":
        ctrl["law"] = "pid"
    s = scenario_from_dict(data, base.name)
    m = run_metrics(s, controller, run_offline(s))
    at_limit = m["actuator_limit_share"] * (s.duration_s - s.settle_after_s)  # propellers
    return case, controller, seed, 100.0 * m["rms_error_m"], at_limit


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenario", default="s3_otter_figure8")
    parser.add_argument("--cases", nargs="*", help="words a case name must contain")
    args = parser.parse_args()
    cases = [c for c in CASES if not args.cases or any(w in c for w in args.cases)]
    jobs = [(c, ctrl, seed, args.scenario) for c in cases for ctrl in CONTROLLERS
            for seed in args.seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(run_case, jobs))
    print(f"{args.scenario} + RTK block, seeds {args.seeds}: RMS [cm] worst over the seeds;"
          " time a propeller is at its limit [s] worst")
    print("| case | HEOL | flatness + PID | HEOL at a limit | PID at a limit |")
    print("|---|---|---|---|---|")
    for c in cases:
        row = {ctrl: [r for r in results if r[0] == c and r[1] == ctrl] for ctrl in CONTROLLERS}
        rms = {k: max(r[3] for r in v) for k, v in row.items()}
        lim = {k: max(r[4] for r in v) for k, v in row.items()}
        print(f"| {c} | {rms['heol']:.2f} | {rms['flatness-pid']:.2f} | {lim['heol']:.1f} | "
              f"{lim['flatness-pid']:.1f} |")
    print(f"{len(jobs)} runs in {time.perf_counter() - t0:.0f} s wall, {args.workers} workers")


if __name__ == "__main__":
    main()
