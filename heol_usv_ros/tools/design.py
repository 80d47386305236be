"""Crossed campaign designs (issue 39): every axis at once over a space-filling sample
(scrambled Sobol or Latin hypercube, `scipy.stats.qmc`), instead of a grid or one axis at
a time. A crossed axis is a range, not a list of levels:

    controller.m_u: {scale_range: [0.5, 2.0]}      # the controller told m_u x 0.5..2 (log)
    controller.cg_x_m: {range: [-0.2, 0.2]}         # a value, uniform
    disturbances.current.velocity: {norm_range: [0, 0.4], toward_range_deg: [0, 360]}
    vessel.model: {choice: [otter_3dof, otter_fossen_6dof]}

Each of the `points` points gives every axis one value (a polar axis takes two of the
sample's dimensions); the seeds run at every point. The summary reads the design as a
whole: per controller the median and worst, HEOL against each baseline point by point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from heol_usv_ros.validation import ConfigError

CROSSED = ("sobol", "latin_hypercube")


def _pair(where: str, spec: Mapping[str, Any], key: str, lo_min: float | None = None
          ) -> tuple[float, float]:
    value = spec.get(key)
    if not (isinstance(value, list) and len(value) == 2 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value) and value[0] <= value[1]):
        raise ConfigError(f"{where}.{key}: expected [low, high], low <= high")
    if lo_min is not None and value[0] <= lo_min:
        raise ConfigError(f"{where}.{key}: expected factors > {lo_min:g}")
    return float(value[0]), float(value[1])


def dimensions(key: str, spec: Any) -> int:
    """How many of the sample's dimensions a crossed axis takes."""
    where = f"axes.{key}"
    if isinstance(spec, Mapping) and "norm_range" in spec:
        return 2
    if isinstance(spec, Mapping) and ({"range", "scale_range"} & set(spec)
                                      or "choice" in spec):
        return 1
    raise ConfigError(f"{where}: a crossed design's axis is {{range: [lo, hi]}}, "
                      "{scale_range: [lo, hi]}, {norm_range: [lo, hi], toward_range_deg: "
                      "[lo, hi]} or {choice: [...]}")


def axis_values(key: str, spec: Mapping[str, Any], u: np.ndarray
                ) -> tuple[tuple[Any, ...], bool, tuple[str, ...] | None]:
    """(values, scale, labels) of one crossed axis from its columns `u` in [0, 1)."""
    where = f"axes.{key}"
    if "norm_range" in spec:
        n_lo, n_hi = _pair(where, spec, "norm_range")
        d_lo, d_hi = _pair(where, spec, "toward_range_deg") if "toward_range_deg" in spec \
            else (0.0, 360.0)
        if n_lo < 0:
            raise ConfigError(f"{where}.norm_range: expected norms >= 0")
        norms = n_lo + u[:, 0] * (n_hi - n_lo)
        dirs = d_lo + u[:, 1] * (d_hi - d_lo)
        values = tuple([round(n * math.cos(math.radians(d)), 12),
                        round(n * math.sin(math.radians(d)), 12)]
                       for n, d in zip(norms, dirs))
        labels = tuple(f"{n:.3g} toward {d:.0f} deg" for n, d in zip(norms, dirs))
        return values, False, labels
    if "scale_range" in spec:  # log-uniform: x 0.5 as likely as x 2
        lo, hi = _pair(where, spec, "scale_range", lo_min=0.0)
        return tuple(round(float(lo * (hi / lo) ** v), 12) for v in u[:, 0]), True, None
    if "range" in spec:
        lo, hi = _pair(where, spec, "range")
        return tuple(round(float(lo + v * (hi - lo)), 12) for v in u[:, 0]), False, None
    choices = spec["choice"]
    if not (isinstance(choices, list) and choices):
        raise ConfigError(f"{where}.choice: expected a non-empty list")
    picks = np.minimum((u[:, 0] * len(choices)).astype(int), len(choices) - 1)
    return tuple(choices[i] for i in picks), False, None


def sample(kind: str, points: int, dims: int, seed: int) -> np.ndarray:
    """`points` × `dims` in [0, 1): scrambled Sobol (points a power of 2: each axis then
    has exactly one point in each of `points` equal strata) or a Latin hypercube (one per
    stratum for any count)."""
    from scipy.stats import qmc

    if not (isinstance(points, int) and not isinstance(points, bool) and points >= 2):
        raise ConfigError(f"points: expected an integer >= 2, got {points!r}")
    if kind == "sobol":
        m = round(math.log2(points))
        if 2 ** m != points:
            raise ConfigError(f"points: a Sobol design takes a power of 2, got {points} "
                              f"(try {2 ** m} or {2 ** (m + 1)})")
        return qmc.Sobol(dims, scramble=True, seed=seed).random_base2(m)
    return qmc.LatinHypercube(dims, seed=seed).random(points)


def point_rows(rows: list[dict], controller: str, metric: str, keys: tuple[str, ...]
               ) -> dict[tuple, list[dict]]:
    """The ok rows of a controller grouped by design point (their axes' values)."""
    out: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("status") == "ok" and r["controller"] == controller:
            out.setdefault(tuple(str(r.get(k)) for k in keys), []).append(r)
    return out


def crossed_summary(campaign, rows: list[dict], limit_mark: float) -> list[str]:
    """Median and worst per controller over the whole design; against each baseline the
    ratio of the medians and the points HEOL loses (its worst over the seeds above the
    campaign's threshold and above the baseline's worst, with no limit held for over
    `limit_mark` of the window)."""
    keys = tuple(a.key for a in campaign.axes)
    lines = [f"Crossed design ({campaign.design}): {campaign.points} points over "
             f"{len(keys)} axes at once ({', '.join(f'`{k}`' for k in keys)}), each at "
             f"seeds {list(campaign.seeds)}.", ""]
    for metric in campaign.metrics:
        lines += [f"## {metric} over the design", "",
                  "| controller | median | worst | runs at a limit over "
                  f"{100 * limit_mark:.0f} % |", "|---|---|---|---|"]
        for c in campaign.controllers:
            vals = [r for r in rows if r.get("status") == "ok" and r["controller"] == c]
            if not vals:
                lines.append(f"| {c} | - | - | - |")
                continue
            at_limit = sum(float(r.get("limit_share", 0.0)) > limit_mark for r in vals)
            lines.append(f"| {c} | {np.median([r[metric] for r in vals]):.4g} | "
                         f"{max(r[metric] for r in vals):.4g} | {at_limit} of {len(vals)} |")
        lines.append("")
    if "heol" not in campaign.controllers:
        return lines
    metric = campaign.metrics[0]
    limit = campaign.thresholds.get(metric, 0.0)
    heol = point_rows(rows, "heol", metric, keys)
    lines += [f"## Verdict on {metric}", ""]
    for base in (c for c in campaign.controllers if c != "heol"):
        other = point_rows(rows, base, metric, keys)
        lost = []
        for point, mine in heol.items():
            theirs = other.get(point)
            if not theirs:
                continue
            worst = max(mine, key=lambda r: r[metric])
            if (worst[metric] > limit and worst[metric] > max(r[metric] for r in theirs)
                    and float(worst.get("limit_share", 0.0)) <= limit_mark):
                lost.append(worst)
        h = [r[metric] for v in heol.values() for r in v]
        b = [r[metric] for v in other.values() for r in v]
        ratio = float(np.median(b)) / float(np.median(h)) if h and b else math.nan
        lines.append(f"- against {base}: median {base} / median HEOL = {ratio:.2f}; points "
                     f"where HEOL's worst is above {limit:g} and above {base}'s worst with no "
                     f"limit held: {len(lost)}"
                     + (" (" + ", ".join(r["id"] for r in lost) + ")" if lost else ""))
    return lines + [""]


def crossed_figure(campaign, rows: list[dict], out) -> None:
    """crossed.png: each point's worst over the seeds, HEOL against each baseline."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if "heol" not in campaign.controllers:
        return
    keys = tuple(a.key for a in campaign.axes)
    metric = campaign.metrics[0]
    heol = point_rows(rows, "heol", metric, keys)
    fig, ax = plt.subplots(figsize=(5.5, 5))
    for base in (c for c in campaign.controllers if c != "heol"):
        other = point_rows(rows, base, metric, keys)
        pts = [(max(r[metric] for r in other[p]), max(r[metric] for r in v))
               for p, v in heol.items() if p in other]
        if pts:
            xs, ys = zip(*pts)
            ax.scatter(xs, ys, s=10, label=f"against {base}")
    lims = ax.get_xlim()
    ax.plot(lims, lims, "k:", lw=0.8, label="equal")
    ax.plot(lims, [v / 2 for v in lims], "k--", lw=0.8, label="HEOL half")
    ax.set(xscale="log", yscale="log", xlabel=f"baseline worst {metric}",
           ylabel=f"HEOL worst {metric}", title=f"{campaign.name}: one point per case")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "crossed.png", dpi=110)
    plt.close(fig)
