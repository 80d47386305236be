"""`heol-usv compare` of every scenario and controller, offline: wall time and real-time
factor per run, beside the same S3 run through a scipy ODE solver (the baseline).

Run: .venv/bin/python bench/compare.py [--scenarios ...]
The baseline integrates S3 with HEOL by scipy's RK45 (adaptive, between control steps)
instead of the fixed-step RK4 the simulator uses: what one would write first (it applies
the allocated thrusts without the propeller lag, so it is only a timing baseline).
"""

from __future__ import annotations

import argparse
import time

from scipy.integrate import solve_ivp

from heol_usv_ros.control.autopilot import HeadingAutopilot
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import VesselController
from heol_usv_ros.model.thrusters import wrench
from heol_usv_ros.tools.compare import CONTROLLERS, SCENARIOS, compare
from heol_usv_ros.tools.scenario import load_scenario
from sim_node.dynamics import VesselSimulator


def scipy_loop(name: str) -> tuple[float, float]:
    """(wall [s], simulated [s]) of the scenario with solve_ivp between control steps."""
    s = load_scenario(name)
    sim = VesselSimulator(s.vessel, s.initial_state, s.environment, s.limits)
    th = s.vessel.thrusters
    controller = VesselController(s.controller.make(), HeadingAutopilot(s.autopilot), th)
    h = s.period_s
    steps = int(round(s.duration_s / h))
    t0 = time.perf_counter()
    for k in range(steps):
        out = controller.step(OdometrySample(k * h, *sim.state), s.reference.sample)
        tau = wrench(*out.thrust, th) if th else (out.guidance.tau_u, out.tau_r)
        t = k * h
        sol = solve_ivp(lambda tt, st: sim.derivatives(tt, st, *tau), (t, t + h),
                        sim.state, rtol=1e-9, atol=1e-12)
        sim.state = tuple(sol.y[:, -1])
    return time.perf_counter() - t0, s.duration_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="*", default=list(SCENARIOS))
    args = parser.parse_args()
    t0 = time.perf_counter()
    rows = compare(args.scenarios, list(CONTROLLERS))
    total = time.perf_counter() - t0
    print(f"{'scenario':20s} {'controller':13s} {'simulated [s]':>13s} {'wall [s]':>9s} "
          f"{'x real time':>11s}")
    for r in rows:
        sim_s = r["realtime_factor"] * r["wall_s"]
        print(f"{r['scenario']:20s} {r['controller']:13s} {sim_s:13.1f} {r['wall_s']:9.2f} "
              f"{r['realtime_factor']:11.0f}")
    simulated = sum(r["realtime_factor"] * r["wall_s"] for r in rows)
    print(f"all {len(rows)} runs: {simulated:.0f} s simulated in {total:.1f} s wall "
          f"({simulated / total:.0f}x real time, metrics and cross-track included)")
    wall, sim_s = scipy_loop("s3_otter_figure8")
    heol = next(r for r in rows if r["scenario"] == "s3_otter_figure8"
                and r["controller"] == "heol") if "s3_otter_figure8" in args.scenarios else None
    print(f"baseline, S3 heol with scipy solve_ivp between steps: {wall:.1f} s wall "
          f"({sim_s / wall:.0f}x real time)"
          + (f"; the shipped loop is {wall / heol['wall_s']:.0f}x faster" if heol else ""))


if __name__ == "__main__":
    main()
