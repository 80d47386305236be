"""Campaign throughput: cases per second of S2 through `heol-usv sweep`, beside a plain
sequential loop over `simulate` (and the same metrics) in the same run.

Run: .venv/bin/python bench/sweep.py [--cases N]
Targets (issue 13): 2 local workers >= 1.8x the sequential loop; a 2-worker Dask
LocalCluster within 15 % of the local pool.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from heol_usv_ros.tools.compare import run_metrics
from heol_usv_ros.tools.scenario import scenario_from_dict
from heol_usv_ros.tools.simulate import run_offline
from heol_usv_ros.tools.sweep import campaign_from_dict, cases, sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=48, help="S2 cases (noise levels)")
    args = parser.parse_args()
    c = campaign_from_dict({
        "name": "bench", "scenarios": ["s2_otter_circle"], "controllers": ["heol"],
        "seeds": [1],
        "axes": {"disturbances.noise.position_std": [round(1e-4 * i, 6)
                                                     for i in range(args.cases)]}})
    todo = cases(c)
    t0 = time.perf_counter()
    for case in todo:  # what a hand-written campaign loop does: run, then the metrics
        scenario = scenario_from_dict(case.data, case.scenario)
        run_metrics(scenario, "heol", run_offline(scenario))
    seq = time.perf_counter() - t0
    results = {"sequential loop over simulate": seq}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            t0 = time.perf_counter()
            sweep(c, Path(tmp) / f"pool{workers}", workers=workers, progress=False)
            results[f"sweep, {workers} local worker(s)"] = time.perf_counter() - t0
        try:
            from distributed import LocalCluster

            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster:
                t0 = time.perf_counter()
                sweep(c, Path(tmp) / "dask", dask=cluster.scheduler_address, progress=False)
                results["sweep, Dask LocalCluster (2 workers)"] = time.perf_counter() - t0
        except ImportError:
            print("dask.distributed not installed: Dask row skipped")
    print(f"{len(todo)} S2 cases (120 s simulated each)")
    for label, wall in results.items():
        print(f"  {label:40s} {wall:7.2f} s  {len(todo) / wall:6.2f} cases/s  "
              f"{seq / wall:5.2f}x the sequential loop")
    pool2 = results["sweep, 2 local worker(s)"]
    dask = results.get("sweep, Dask LocalCluster (2 workers)")
    print(f"targets: 2 workers >= 1.8x sequential ({seq / pool2:.2f}x)"
          + (f"; Dask within 15 % of the pool ({dask / pool2 - 1:+.0%})" if dask else ""))


if __name__ == "__main__":
    main()
