"""Guidance step cost: µs per call, median and p99 over 100k calls, per law.

Run: .venv/bin/python bench/guidance_step.py [--calls N]
Target (issues 2, 10): median <= 20 µs for the HEOL laws (estimator, iPD, reconstruction),
the velocity estimator of real sensors included.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from heol_usv_ros.control.controller import make_guidance


def time_law(law: str, calls: int, **params) -> np.ndarray:
    g = make_guidance(law, **params)
    h = 0.01
    # A realistic state sequence: a vessel on a 20 m circle, slightly off the reference.
    durations = np.empty(calls)
    clock = time.perf_counter_ns
    step = g.step
    for k in range(calls):
        t = k * h
        a = 0.1 * t
        ca, sa = math.cos(a), math.sin(a)
        ref_p = complex(20 * ca, 20 * sa)
        ref_v = complex(-2 * sa, 2 * ca)
        ref_a = complex(-0.2 * ca, -0.2 * sa)
        x, y, psi = 20.05 * ca, 20.05 * sa, a + math.pi / 2
        t0 = clock()
        step(t, x, y, psi, 2.0, 0.01, ref_p, ref_v, ref_a)
        durations[k] = clock() - t0
    return durations / 1e3


# What S3 ships (doc/tuning.md): the velocity estimator's two windows from the declared
# noise (which also has ψ* follow arg q through it), the heading reach, the lead and the
# hull fit, whose cost the row without the fit shows by difference.
S3_RULES = {"estimator": "velocity", "window_s": 0.0, "velocity_std": 0.03, "fhat_std": 0.07,
            "fhat_std_across": 0.04, "heading_reach_rad": 0.2, "heading_lead_s": 0.889,
            "hull_fit_s": 60.0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=100_000)
    args = parser.parse_args()
    print(f"guidance step, {args.calls} calls per law (µs per call)")
    print(f"{'law':<30} {'median':>8} {'p99':>8} {'mean':>8}")
    cases = [("heol", "heol", {}),
             ("heol (velocity, T = 0.26 s)", "heol", {"estimator": "velocity",
                                                     "window_s": 0.26}),
             ("heol, S3's rules, no fit", "heol", {**S3_RULES, "hull_fit_s": 0.0}),
             ("heol, S3's rules", "heol", S3_RULES),
             ("heol-riachy", "heol-riachy", {}), ("pd", "pd", {}), ("pid", "pid", {})]
    for label, law, params in cases:
        d = time_law(law, args.calls, **params)
        print(f"{label:<30} {np.median(d):8.2f} {np.percentile(d, 99):8.2f} {d.mean():8.2f}")
    print("target: median <= 20 µs for heol and heol-riachy; pd/pid show the cost of the"
          " estimator by difference")


if __name__ == "__main__":
    main()
