"""Offline S2 closed loop: real-time factor, beside a straightforward per-sample estimator.

Run: .venv/bin/python bench/offline_sim.py [--repeat N] [--scenario NAME]
     .venv/bin/python bench/offline_sim.py --scenario s3_otter_figure8 --against DIR
       (DIR: another checkout, e.g. `git worktree add /tmp/b784c66 b784c66`: a plain
       `run_offline` loop of that tree and of this one, alternated, best of --repeat each)
Targets: >= 500x real time (issue 2: 120 s simulated in < 0.25 s); offline S3 within 20 %
of the tree before issue 19 (b784c66).
The baseline swaps the tap-form estimator for one that keeps the sample history in numpy
arrays and recomputes the kernel quadrature at every sample (same F̂ to rounding).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from heol_usv_ros.control.estimator import AlgebraicEstimator, estimate_naive
from heol_usv_ros.tools.metrics import tracking_metrics
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline
from heol_usv_ros.validation import ConfigError


class NaiveEstimator(AlgebraicEstimator):
    """Per-sample evaluation from the raw history: what the tap form replaces."""

    def __init__(self, window_s: float, period_s: float):
        super().__init__(window_s, period_s)
        self.window_s = window_s
        self._zh: list[complex] = []
        self._wh: list[complex] = []

    def update(self, t, zeta):
        self._zh.append(zeta)
        n = self.n
        if len(self._zh) > n and len(self._wh) >= n:
            self.F_hat = estimate_naive(np.array(self._zh[-(n + 1):]), np.array(self._wh[-n:]),
                                        self.window_s, self.period_s)
        else:
            self.F_hat = 0j
        return None

    def push_input(self, w):
        self._wh.append(w)

    @property
    def full(self):
        return len(self._zh) > self.n


def timed(scenario, make_guidance, repeat):
    best, log = np.inf, None
    for _ in range(repeat):
        g = make_guidance()
        t0 = time.perf_counter()
        log = run_offline(scenario, g)
        best = min(best, time.perf_counter() - t0)
    return best, log


REPO = Path(__file__).resolve().parent.parent

# What --against times in each tree: only calls an old tree has too.
PLAIN_LOOP = """
import sys, time
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline
s = load_scenario(sys.argv[1])
best = float("inf")
for _ in range(int(sys.argv[2])):
    t0 = time.perf_counter()
    run_offline(s)
    best = min(best, time.perf_counter() - t0)
print(best)
"""


def plain_loop_s(tree: Path, scenario: str, repeat: int) -> float:
    """Best wall time [s] of `run_offline` on `scenario` with the code of `tree`."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", PLAIN_LOOP, scenario, str(repeat)], env=env,
                         cwd=tree, check=True, capture_output=True, text=True).stdout
    return float(out.split()[-1])


def against(other: Path, scenario: str, repeat: int, pairs: int) -> None:
    print(f"offline {scenario}, plain run_offline loop, best of {repeat}: {other} against "
          f"this tree, alternated")
    ratios = []
    for k in range(pairs):
        base = plain_loop_s(other, scenario, repeat)
        here = plain_loop_s(REPO, scenario, repeat)
        ratios.append(here / base)
        print(f"  pair {k + 1}: {base:.3f} s against {here:.3f} s here: "
              f"{100 * (here / base - 1):+.1f} %")
    print(f"this tree is {100 * (min(ratios) - 1):+.1f} to {100 * (max(ratios) - 1):+.1f} % "
          f"of the other (target: within +20 % of b784c66 for S3)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per variant (best is kept)")
    parser.add_argument("--scenario", default="s2_otter_circle")
    parser.add_argument("--against", type=Path, metavar="DIR",
                        help="another checkout to time a plain loop against, alternated")
    parser.add_argument("--pairs", type=int, default=4, help="alternations for --against")
    args = parser.parse_args()
    if args.against is not None:
        against(args.against.resolve(), args.scenario, args.repeat, args.pairs)
        return
    s = load_scenario(args.scenario)
    rows = []
    for law in ("heol", "heol-riachy"):
        try:
            sc = s.with_law(law)
        except ConfigError as exc:  # Riachy's variant on a velocity-estimator scenario
            print(f"{law}: not run on {s.name} ({exc})")
            continue

        def tapped(sc=sc):
            return sc.controller.make()

        lp = sc.controller.params_of()

        def naive(sc=sc, lp=lp):
            g = sc.controller.make()
            g.law.estimator = NaiveEstimator(lp.window_s, sc.period_s)
            return g

        # The naive baseline is SPEC's position kernel at a fixed window; a scenario with the
        # velocity estimator or an automatic window (S3, S4) is timed as shipped only.
        variants = [("taps (shipped)", tapped)]
        if lp.estimator == "position" and lp.window_s > 0.0:
            variants.append(("naive per-sample", naive))
        for label, make in variants:
            wall, log = timed(sc, make, args.repeat)
            m = tracking_metrics(log, sc.settle_after_s, sc.name, law)
            rows.append((law, label, wall, s.duration_s / wall, m["rms_error_m"]))
    print(f"offline {s.name}: {s.duration_s:g} s simulated at T_s = {s.period_s} s, best of "
          f"{args.repeat}")
    print(f"{'law':<12} {'estimator':<18} {'wall [s]':>9} {'x real time':>12} {'RMS [m]':>10}")
    for law, label, wall, rtf, rms in rows:
        print(f"{law:<12} {label:<18} {wall:9.3f} {rtf:12.0f} {rms:10.5f}")
    for a, b in zip(rows, rows[1:]):
        if a[0] == b[0]:  # a law timed both ways
            print(f"{a[0]}: taps are {b[2] / a[2]:.1f}x faster than naive; "
                  f"RMS differs by {abs(a[4] - b[4]):.2e} m")
    print("target: >= 500x real time")


if __name__ == "__main__":
    main()
