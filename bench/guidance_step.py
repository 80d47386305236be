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
from heol_usv_ros.tools.scenario import load_scenario


def time_guidance(g, calls: int) -> np.ndarray:
    """µs per `g.step` over `calls` steps at 100 Hz."""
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


def s3_guidance(**changes):
    """S3's own guidance, from its scenario file (so this cannot drift from what ships)."""
    return load_scenario("s3_otter_figure8").with_controller(**changes).controller.make()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=100_000)
    args = parser.parse_args()
    print(f"guidance step, {args.calls} calls per law (µs per call)")
    print(f"{'law':<30} {'median':>8} {'p99':>8} {'mean':>8}")
    cases = [("heol", make_guidance("heol")),
             ("heol (velocity, T = 0.26 s)", make_guidance("heol", estimator="velocity",
                                                          window_s=0.26)),
             ("heol, S3 as shipped, no fit", s3_guidance(hull_fit_s=0.0)),
             ("heol, S3 as shipped", s3_guidance()),
             ("heol-riachy", make_guidance("heol-riachy")), ("pd", make_guidance("pd")),
             ("pid", make_guidance("pid"))]
    for label, guidance in cases:
        d = time_guidance(guidance, args.calls)
        print(f"{label:<30} {np.median(d):8.2f} {np.percentile(d, 99):8.2f} {d.mean():8.2f}")
    print("target: median <= 20 µs for heol and heol-riachy; pd/pid show the cost of the"
          " estimator by difference")


if __name__ == "__main__":
    main()
