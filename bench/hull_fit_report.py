"""What the guidance's hull fit carries at the end of a run, told the model right and wrong.

Run: .venv/bin/python bench/hull_fit_report.py [--seed N] [--campaign FILE ...]
(default: seed 4, the base case and the m_u / beta levels x0.5 and x2 of
config/campaigns/s3_boat_and_site.yaml and s3_full_otter_model_axes.yaml, HEOL only).
Prints, per run, the guidance's /diagnostics values of the fit (`hull_fit`,
`hull_fit_heading_spread`, `hull_fixed_part_m_s2` = |F_b| [m/s^2]) and the run's RMS on lap
2: what a user reads on /diagnostics when the m_u or beta told is far off.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import yaml

from heol_usv_ros.tools.compare import controller_setup, run_metrics
from heol_usv_ros.tools.scenario import scenario_from_dict
from heol_usv_ros.tools.simulate import run_offline
from heol_usv_ros.tools.sweep import campaign_from_dict, cases

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGNS = [ROOT / "config" / "campaigns" / f"{name}.yaml"
             for name in ("s3_boat_and_site", "s3_full_otter_model_axes")]
LEVELS = {"controller.m_u": (0.5, 2.0), "controller.beta": (0.5, 2.0)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=4)
    ap.add_argument("--campaign", type=Path, nargs="+", default=CAMPAIGNS)
    args = ap.parse_args()
    print("campaign | level | hull_fit | spread | |F_b| [m/s^2] | RMS lap 2 [cm]")
    for path in args.campaign:
        data = yaml.safe_load(path.read_text())
        data.update(seeds=[args.seed], controllers=["heol"])
        for case in cases(campaign_from_dict(data, path.stem)):
            if not all(k in LEVELS and v in LEVELS[k] for k, v in case.levels):
                continue
            scenario = scenario_from_dict(copy.deepcopy(dict(case.data)), case.scenario)
            setup, guidance = controller_setup(scenario, "heol")
            guidance = guidance or setup.controller.make()
            m = run_metrics(scenario, "heol", run_offline(setup, guidance))
            d = guidance.diagnostics()
            level = ", ".join(f"{k} x{v:g}" for k, v in case.levels) or "base"
            print(f"{path.stem} | {level} | {d.get('hull_fit', 'off')} | "
                  f"{d.get('hull_fit_heading_spread', '-')} | "
                  f"{d.get('hull_fixed_part_m_s2', '-')} | {100 * m['rms_error_m']:.2f}")


if __name__ == "__main__":
    main()
