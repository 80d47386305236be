"""S3 with real sensors: HEOL (as shipped: the velocity estimator) against flatness + PID.

Run: .venv/bin/python bench/sensors.py [--seeds 1 2 ... 10] [--workers 2] [--heol KEY=VALUE ...]
     [--cases WORD ...] [--scenario NAME] [--autopilot KEY=VALUE ...]
Prints, per sensor case, the RMS position error over the scenario's metrics window (S3:
lap 2; median and worst over the seeds, ten by default: three flattered the earlier
heading loop, whose worst of twenty was 1.98 cm against 1.25 for seeds 1-3) and the time
a propeller command sits at its limit there, for both controllers: the README's "Tuning
for your sensors" table. Each case is the scenario as shipped plus only what the case says
(the noise block, the odometry timing, the odometry period).
"""

from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import yaml

from heol_usv_ros.tools.compare import run_metrics
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline
from sim_node.environment import Noise, OdometryTiming

RTK = {"position_std": 0.02, "heading_std": math.radians(0.3), "velocity_std": 0.03,
       "yaw_rate_std": 0.01}
# case: (noise, odometry timing, plant changes, controller changes (both controllers)[,
# wind changes])
CASES = {
    "clean": (None, None, {}, {}),
    "RTK, 100 Hz": (RTK, None, {}, {}),
    "RTK, position noise declared": (RTK, None, {}, {"position_std": 0.02}),
    "standalone GNSS (0.5 m), not declared": ({**RTK, "position_std": 0.5}, None, {}, {}),
    "standalone GNSS (0.5 m), declared": ({**RTK, "position_std": 0.5}, None, {},
                                          {"position_std": 0.5}),
    "clean, latency 0.1 s (known)": (None, {"latency_s": 0.1}, {}, {"odom_latency_s": 0.1}),
    "clean, latency 0.2 s (known)": (None, {"latency_s": 0.2}, {}, {"odom_latency_s": 0.2}),
    "RTK, latency 0.1 s (known)": (RTK, {"latency_s": 0.1}, {}, {"odom_latency_s": 0.1}),
    "RTK, latency 0.2 s (known)": (RTK, {"latency_s": 0.2}, {}, {"odom_latency_s": 0.2}),
    "RTK, latency 0.1 s (not declared)": (RTK, {"latency_s": 0.1}, {}, {}),
    "RTK, stamp jitter ±5 ms": (RTK, {"stamp_jitter_s": 0.005}, {}, {}),
    "clean, 10 Hz odometry (plant at 100 Hz)": (None, None, {"period_s": 0.1,
                                                             "integration_step_s": 0.01}, {}),
    "RTK, 10 Hz odometry (plant at 100 Hz)": (RTK, None, {"period_s": 0.1,
                                                          "integration_step_s": 0.01}, {}),
    "RTK, gusts 15 N (three times S3's)": (RTK, None, {}, {}, {"gust_std": 15.0}),
    # A 10 Hz receiver behind 50 Hz odometry (gnss_odometry publish_on: imu: the fix's
    # position and velocity carried to each IMU sample), the fix period declared or not.
    "RTK receiver 10 Hz, 50 Hz odometry, fix period not declared": (
        {**RTK, "fix_period_s": 0.1}, None, {"period_s": 0.02, "integration_step_s": 0.01},
        {}),
    "RTK receiver 10 Hz, 50 Hz odometry, position_std declared, fix period not": (
        {**RTK, "fix_period_s": 0.1}, None, {"period_s": 0.02, "integration_step_s": 0.01},
        {"position_std": 0.02}),
    "RTK receiver 10 Hz, 50 Hz odometry, velocity_period_s declared": (
        {**RTK, "fix_period_s": 0.1}, None, {"period_s": 0.02, "integration_step_s": 0.01},
        {"velocity_period_s": 0.1}),
}
CONTROLLERS = {"heol": {}, "flatness-pid": {"law": "pid"}}


def run_case(args):
    case, controller, seed, heol, scenario, autopilot = args
    noise, timing, plant, ctrl, *wind = CASES[case]
    s = load_scenario(scenario)
    env = s.environment
    if wind:
        env = replace(env, wind=replace(env.wind, **wind[0]))
    if noise is not None:
        env = replace(env, noise=Noise(**noise, seed=seed))
    if timing is not None:
        env = replace(env, odometry=OdometryTiming(**timing, seed=seed))
    s = s.with_plant(environment=env, **plant)
    if "period_s" in plant:
        s = s.with_controller(period_s=plant["period_s"])
    s = s.with_controller(**ctrl, **CONTROLLERS[controller])
    if controller == "heol" and heol:
        s = s.with_controller(**heol)
    if autopilot:
        s = replace(s, autopilot=replace(s.autopilot, **autopilot).validated())
    t0 = time.perf_counter()
    m = run_metrics(s, controller, run_offline(s))
    at_limit = m["actuator_limit_share"] * (s.duration_s - s.settle_after_s)  # propellers
    return case, controller, seed, m["rms_error_m"], at_limit, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 11)))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--heol", nargs="*", default=[], metavar="KEY=VALUE",
                        help="controller values for HEOL on top of S3's (e.g. fhat_max=0.6)")
    parser.add_argument("--cases", nargs="*", help="only the cases whose name contains one "
                        "of these words")
    parser.add_argument("--autopilot", nargs="*", default=[], metavar="KEY=VALUE",
                        help="heading autopilot values for both controllers (e.g. k_psi=9 "
                        "k_r=6)")
    parser.add_argument("--scenario", default="s3_otter_figure8",
                        help="base scenario (name under config/ or path)")
    args = parser.parse_args()
    heol = {k: yaml.safe_load(v) for k, v in (kv.split("=", 1) for kv in args.heol)}
    autopilot = {k: yaml.safe_load(v) for k, v in (kv.split("=", 1) for kv in args.autopilot)}
    cases = [c for c in CASES if not args.cases or any(w in c for w in args.cases)]
    jobs = [(c, k, s, heol, args.scenario, autopilot) for c in cases for k in CONTROLLERS
            for s in args.seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(run_case, jobs))
    base = load_scenario(args.scenario)
    window = base.duration_s - base.settle_after_s
    print(f"{base.name} (metrics over the last {window:.0f} s), seeds {args.seeds}: RMS [cm] "
          f"median / worst; time a propeller is at its limit [s] median / worst")
    print("| sensors | HEOL RMS | flatness+PID RMS | ratio (worst) | ratio (lowest seed) | "
          "HEOL at limit | PID at limit |")
    print("|---|---|---|---|---|---|---|")
    if heol:
        print(f"HEOL with {heol}")
    if autopilot:
        print(f"autopilot with {autopilot}")
    for case in cases:
        row = {}
        for k in CONTROLLERS:
            r = np.array([(x[3], x[4]) for x in results if x[0] == case and x[1] == k])
            row[k] = (np.median(r[:, 0]) * 100, r[:, 0].max() * 100, np.median(r[:, 1]),
                      r[:, 1].max())
        h, p = row["heol"], row["flatness-pid"]
        # "any seed >= 2x" (issue 19) is a per-seed ratio, not the ratio of the worsts
        by_seed = {(x[1], x[2]): x[3] for x in results if x[0] == case}
        lowest = min(by_seed["flatness-pid", s] / by_seed["heol", s] for s in args.seeds)
        print(f"| {case} | {h[0]:.2f} / {h[1]:.2f} | {p[0]:.2f} / {p[1]:.2f} | "
              f"{p[1] / h[1]:.1f}x | {lowest:.2f}x | {h[2]:.1f} / {h[3]:.1f} | "
              f"{p[2]:.1f} / {p[3]:.1f} |")
    print(f"{len(jobs)} runs in {time.perf_counter() - t0:.0f} s wall, {args.workers} workers")


if __name__ == "__main__":
    main()
