"""Median RMS per controller over shipped campaign rows, per campaign and pooled.

Run: .venv/bin/python bench/campaign_medians.py [DIR ...]
(default: the four campaigns of issue 19 under doc/campaigns/; the full Otter's alone:
bench/campaign_medians.py doc/campaigns/s3_full_otter_{model_axes,strong_weather,moderate_weather},
not s3_full_otter_*, which takes its single rows too). Reads each DIR/results.csv as
`heol-usv sweep` writes it; prints HEOL's median, flatness + PID's, and their ratio, per
folder and pooled over the folders given.
"""

from __future__ import annotations

import argparse
import csv
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = [ROOT / "doc" / "campaigns" / name for name in (
    "s3_boat_and_site", "s3_full_otter_model_axes", "s3_full_otter_strong_weather",
    "s3_full_otter_moderate_weather")]


def rms_by_controller(rows: list[dict[str, str]]) -> dict[str, list[float]]:
    """rms_error_m [m] of the rows that ran, per controller."""
    out: dict[str, list[float]] = {}
    for r in rows:
        if r.get("status", "ok") == "ok" and r.get("rms_error_m"):
            out.setdefault(r["controller"], []).append(float(r["rms_error_m"]))
    return out


def line(name: str, rows: list[dict[str, str]]) -> str:
    by = rms_by_controller(rows)
    h, p = statistics.median(by["heol"]), statistics.median(by["flatness-pid"])
    return (f"{name}: {len(by['heol'])} HEOL runs, median {100 * h:.3f} cm; flatness + PID "
            f"{100 * p:.3f} cm; ratio {p / h:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="*", type=Path, default=DEFAULT)
    args = parser.parse_args()
    pooled: list[dict[str, str]] = []
    for d in args.dirs:
        with open(d / "results.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        print(line(d.name, rows))
        pooled += rows
    print(line("pooled", pooled))


if __name__ == "__main__":
    main()
