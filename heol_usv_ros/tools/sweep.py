"""`heol-usv sweep`: robustness campaigns, many offline runs of the same `simulate` path.

A campaign file names base scenarios, controllers, axes (a dotted scenario key and its
values, or a seeded random distribution), seeds, fixed settings and the metrics to
report. The cases are the product of scenarios × axes × seeds × controllers; each is one
offline run (`simulate.run_offline`, the compare tool's controller setups), identified by
a stable hash of its resolved scenario. Results are appended to DIR/results.jsonl as
they finish, so a rerun skips the cases already there; a failing case is recorded with
its one-line reason and the campaign goes on.

Parallel on a local process pool, or on an existing Dask cluster (`--dask ADDRESS`, the
optional dask.distributed): the same cases, the same results.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import signal
import sys
import time
from collections.abc import Mapping
from concurrent.futures import InvalidStateError, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from heol_usv_ros.config_files import read_yaml, resolve_scenario_path
from heol_usv_ros.control.names import CONTROLLERS, controller_name
from heol_usv_ros.tools.design import (
    CROSSED,
    axis_values,
    crossed_figure,
    crossed_summary,
    dimensions,
    sample,
)
from heol_usv_ros.validation import ConfigError, section

METRICS = ("rms_error_m", "max_error_m", "rms_cross_track_m", "effort_tau_u", "effort_tau_r",
           "time_at_limit_s", "limit_share", "rms_line_cross_track_m",
           "max_line_cross_track_m")
#: The limit shares every row records (`metrics.effort_metrics`): any limit the nodes'
#: diagnostics report, the actuator outputs alone, the yaw authority.
LIMIT_SHARES = ("limit_share", "actuator_limit_share", "yaw_limit_share")
#: A case at a limit (one the diagnostics report) for more of the metrics window than this
#: is marked in the summary ("beyond what the boat can do"), not hidden in a median.
LIMIT_SHARE_MARK = 0.10
DESIGNS = ("product", "one_at_a_time", *CROSSED)
#: The stochastic parts of a scenario a case's seed sets.
SEED_KEYS = ("disturbances.noise.seed", "disturbances.odometry.seed",
             "disturbances.dropout.seed")
_KEYS = {"name", "scenarios", "controllers", "axes", "seeds", "set", "metrics", "thresholds",
         "timeout_s", "design", "points", "design_seed"}


@dataclass(frozen=True)
class Axis:
    """One axis: a dotted scenario key (several joined by `+` take the same level, e.g.
    controller.actuator_lag_s+autopilot.actuator_lag_s) and its levels. `scale`: each level
    multiplies the value the base scenario resolves for the key (the controller told a
    number wrong: `controller.m_u: {scale: [0.5, 2]}`). `labels`: how the summary shows the
    levels (a polar axis's vectors)."""

    key: str  # dotted scenario key, e.g. disturbances.noise.velocity_std
    values: tuple[Any, ...]
    scale: bool = False
    labels: tuple[str, ...] | None = None

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(self.key.split("+"))

    def label(self, i: int) -> str:
        if self.labels is not None:
            return self.labels[i]
        return f"x{self.values[i]:g}" if self.scale else str(self.values[i])


def _polar(where: str, key: str, spec: Mapping[str, Any]) -> Axis:
    """[x, y] levels (ENU, toward) of each norm along each direction; norm 0 is one level."""
    norms, dirs = spec.get("norm"), spec.get("toward_deg")
    if not (isinstance(norms, list) and norms and isinstance(dirs, list) and dirs
            and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                    for v in norms + dirs)) or min(norms) < 0:
        raise ConfigError(f"{where}: a polar axis needs norm (a list of numbers >= 0) and "
                          "toward_deg (a list of directions, degrees from east)")
    values, labels = [], []
    for n in norms:
        for d in ([0.0] if n == 0 else dirs):
            a = math.radians(d)
            values.append([round(n * math.cos(a), 12), round(n * math.sin(a), 12)])
            labels.append("0" if n == 0 else f"{n:g} toward {d:g} deg")
    return Axis(key, tuple(values), labels=tuple(labels))


@dataclass(frozen=True)
class Campaign:
    name: str
    scenarios: tuple[str, ...]
    controllers: tuple[str, ...]
    axes: tuple[Axis, ...]
    seeds: tuple[int, ...]
    settings: Mapping[str, Any] = field(default_factory=dict)
    metrics: tuple[str, ...] = ("rms_error_m",)
    thresholds: Mapping[str, float] = field(default_factory=dict)
    timeout_s: float = 600.0
    #: product: every combination of the levels; one_at_a_time: the base scenario, then
    #: each axis's levels with the other axes at the base scenario's values.
    design: str = "product"
    #: label -> (scenario name or file, {dotted key: value}): a scenario with changes, e.g.
    #: S3 on Fossen's full Otter, listed in `scenarios` by its label.
    variants: Mapping[str, tuple[str, Mapping[str, Any]]] = field(default_factory=dict)
    #: a crossed design's number of points (each axis's values: one per point)
    points: int = 0

    @property
    def crossed(self) -> bool:
        return self.design in CROSSED

    def base_data(self, label: str) -> dict:
        """The scenario mapping of a `scenarios` entry, its variant's changes and the
        campaign's `set` applied."""
        file, changes = self.variants.get(label, (label, {}))
        data = copy.deepcopy(dict(section(read_yaml(resolve_scenario_path(file)),
                                          "scenario")))
        for key, value in {**changes, **self.settings}.items():
            _set(data, key, value)
        return data


def _axis(key: str, spec: Any) -> Axis:
    where = f"axes.{key}"
    if isinstance(spec, list) and spec:
        return Axis(key, tuple(spec))
    if isinstance(spec, Mapping) and "scale" in spec:
        factors = spec["scale"]
        if not (isinstance(factors, list) and factors and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 0
                for v in factors)):
            raise ConfigError(f"{where}.scale: expected a list of factors >= 0")
        return Axis(key, tuple(float(v) for v in factors), scale=True)
    if isinstance(spec, Mapping) and "toward_deg" in spec:
        return _polar(where, key, spec)
    if isinstance(spec, Mapping):
        kind = spec.get("distribution")
        count, seed = spec.get("count"), spec.get("seed", 0)
        if not (isinstance(count, int) and count > 0 and isinstance(seed, int)):
            raise ConfigError(f"{where}: a distribution needs count (an integer > 0) and an "
                              "integer seed")
        rng = np.random.default_rng(seed)
        try:
            if kind == "uniform":
                lo, hi = float(spec["low"]), float(spec["high"])
                values = rng.uniform(lo, hi, count)
            elif kind == "normal":
                values = rng.normal(float(spec["mean"]), float(spec["std"]), count)
            else:
                raise ConfigError(f"{where}.distribution: {kind!r} is not uniform or normal")
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"{where}: {kind} needs numbers ({exc})") from None
        return Axis(key, tuple(round(float(v), 12) for v in values))
    raise ConfigError(f"{where}: expected a non-empty list of values, "
                      "{distribution: uniform|normal, ..., count, seed}, {scale: [...]} or "
                      "{norm: [...], toward_deg: [...]}")


def campaign_from_dict(data: Mapping[str, Any], default_name: str = "campaign") -> Campaign:
    data = copy.deepcopy(dict(data))
    unknown = set(data) - _KEYS
    if unknown:
        raise ConfigError(f"{sorted(unknown)[0]}: unknown key (expected one of "
                          f"{', '.join(sorted(_KEYS))})")
    scenarios = data.get("scenarios")
    if not (isinstance(scenarios, list) and scenarios):
        raise ConfigError("scenarios: expected a non-empty list of scenario names or files")
    variants = {}
    for i, item in enumerate(scenarios):
        if isinstance(item, Mapping):
            label, file, changes = item.get("name"), item.get("scenario"), item.get("set", {})
            if not (isinstance(label, str) and isinstance(file, str)
                    and isinstance(changes, Mapping)) or set(item) - {"name", "scenario", "set"}:
                raise ConfigError(f"scenarios[{i}]: a variant is {{name: LABEL, scenario: "
                                  "NAME_OR_FILE, set: {dotted.key: value}}")
            variants[label] = (file, dict(changes))
            scenarios[i] = label
        elif not isinstance(item, str):
            raise ConfigError(f"scenarios[{i}]: expected a scenario name, a file or a variant")
    controllers = data.get("controllers", ["heol"])
    if not (isinstance(controllers, list) and controllers
            and all(isinstance(c, str) for c in controllers)):
        raise ConfigError(f"controllers: expected a non-empty list of {', '.join(CONTROLLERS)}"
                          f", got {controllers!r}")
    controllers = [controller_name(c, "controllers") for c in controllers]
    axes = section(data.get("axes"), "axes")
    seeds = data.get("seeds", [0])
    if not (isinstance(seeds, list) and seeds and all(isinstance(s, int) and s >= 0
                                                       for s in seeds)):
        raise ConfigError("seeds: expected a non-empty list of integers >= 0")
    metrics = data.get("metrics", ["rms_error_m"])
    if not (isinstance(metrics, list) and metrics and all(m in METRICS for m in metrics)):
        raise ConfigError(f"metrics: expected a list of {', '.join(METRICS)}")
    thresholds = section(data.get("thresholds"), "thresholds")
    for key, value in thresholds.items():
        if key not in METRICS or isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"thresholds.{key}: expected a metric name and a number")
    timeout = data.get("timeout_s", 600.0)
    if isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or timeout <= 0:
        raise ConfigError(f"timeout_s: expected a positive number of seconds, got {timeout!r}")
    design = data.get("design", "product")
    if design not in DESIGNS:
        raise ConfigError(f"design: {design!r} is not one of {', '.join(DESIGNS)}")
    if (design in CROSSED) != ("points" in data):
        raise ConfigError("points: a crossed design (sobol, latin_hypercube) needs points, "
                          "and only it")
    name = data.get("name", default_name)
    points = data.get("points", 0)
    if design in CROSSED:
        built = _crossed_axes(axes, design, points, data.get("design_seed", 0))
    else:
        built = tuple(_axis(k, v) for k, v in axes.items())
    return Campaign(str(name), tuple(scenarios), tuple(controllers), built, tuple(seeds),
                    dict(section(data.get("set"), "set")), tuple(metrics), dict(thresholds),
                    float(timeout), design, variants, points)


def _crossed_axes(axes: Mapping[str, Any], design: str, points: int, seed: Any
                  ) -> tuple[Axis, ...]:
    """Every axis's value at each point of a space-filling sample over all of them."""
    if not axes:
        raise ConfigError("axes: a crossed design needs at least one axis")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ConfigError(f"design_seed: expected an integer, got {seed!r}")
    dims = [dimensions(k, v) for k, v in axes.items()]
    u = sample(design, points, sum(dims), seed)
    out, col = [], 0
    for (key, spec), d in zip(axes.items(), dims):
        values, scale, labels = axis_values(key, spec, u[:, col:col + d])
        out.append(Axis(key, values, scale=scale, labels=labels))
        col += d
    return tuple(out)


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign; ConfigError (one line) names the file and the key."""
    path = Path(path)
    data = read_yaml(path, "campaign")
    try:
        return campaign_from_dict(section(data, "campaign"), path.stem)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def _set(data: dict, dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        child = node.get(k)
        if child is None:
            child = node[k] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"{dotted}: {k} is not a section")
        node = child
    node[keys[-1]] = value


@dataclass(frozen=True)
class Case:
    id: str
    scenario: str  # base scenario name
    controller: str
    seed: int
    levels: tuple[tuple[str, Any], ...]  # (axis key, value)
    data: Mapping[str, Any]  # the resolved scenario mapping


def _level_sets(campaign: Campaign) -> list[tuple[tuple[str, Any], ...]]:
    """The (axis key, level) tuples of each case, before seeds and controllers."""
    if campaign.design == "product":
        return [tuple(zip((a.key for a in campaign.axes), values))
                for values in itertools.product(*(a.values for a in campaign.axes))]
    if campaign.crossed:  # one level set per point
        return [tuple((a.key, a.values[i]) for a in campaign.axes)
                for i in range(campaign.points)]
    return [()] + [((a.key, v),) for a in campaign.axes for v in a.values]


def resolved_value(scenario, key: str) -> float:
    """The number the scenario resolves for a dotted controller/autopilot/vessel key (the
    default derived from the vessel where the file does not set it)."""
    section_name, _, name = key.partition(".")
    owners = {"controller": scenario.controller.guidance, "autopilot": scenario.autopilot,
              "vessel": scenario.vessel}
    value = getattr(owners.get(section_name), name, None)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"axes.{key}: scale needs a number the scenario resolves "
                          "(a controller., autopilot. or vessel. key)")
    return float(value)


def cases(campaign: Campaign) -> list[Case]:
    """Every case of the campaign, in a stable order."""
    from heol_usv_ros.tools.scenario import scenario_from_dict

    out = []
    axes = {a.key: a for a in campaign.axes}
    for name in campaign.scenarios:
        base = campaign.base_data(name)
        resolved = (scenario_from_dict(copy.deepcopy(base), name)
                    if any(a.scale for a in campaign.axes) else None)
        for levels in _level_sets(campaign):
            for seed in campaign.seeds:
                data = copy.deepcopy(base)
                for key, value in levels:
                    for one in axes[key].keys:
                        _set(data, one, value * resolved_value(resolved, one)
                             if axes[key].scale else value)
                for key in SEED_KEYS:
                    _set(data, key, seed)
                for controller in campaign.controllers:
                    what = {"scenario": data, "controller": controller}
                    if campaign.design != "product":  # the same run may be two axes' level
                        what["levels"] = levels
                    blob = json.dumps(what, sort_keys=True, default=str)
                    cid = hashlib.sha256(blob.encode()).hexdigest()[:16]
                    out.append(Case(cid, name, controller, seed, levels, data))
    return out


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def run_case(case: Case, metrics: tuple[str, ...], timeout_s: float) -> dict[str, Any]:
    """One offline run; a row with the metrics, or with the one-line reason it failed."""
    from heol_usv_ros.tools.compare import controller_setup, run_metrics
    from heol_usv_ros.tools.scenario import scenario_from_dict
    from heol_usv_ros.tools.simulate import run_offline

    row: dict[str, Any] = _identity(case)
    t0 = time.perf_counter()
    armed = False
    try:
        try:  # a per-case time limit where signals reach us (a pool's worker process)
            signal.signal(signal.SIGALRM, _alarm)
            signal.setitimer(signal.ITIMER_REAL, timeout_s)
            armed = True
        except ValueError:  # not the main thread (a Dask worker): no limit
            pass
        scenario = scenario_from_dict(case.data, case.scenario)
        run = controller_setup(scenario, case.controller)
        m = run_metrics(scenario, case.controller, run_offline(*run))
        values = {k: float(m[k]) for k in metrics}
        if not all(math.isfinite(v) for v in values.values()):
            raise FloatingPointError("diverged (a metric is not finite)")
        row.update(values, **{k: float(m[k]) for k in LIMIT_SHARES}, status="ok", reason="")
    except _Timeout:
        row.update(status="failed", reason=f"timeout after {timeout_s:g} s")
    except Exception as exc:  # noqa: BLE001 - one line per failing case, the campaign goes on
        text = str(exc).strip().splitlines()
        row.update(status="failed", reason=f"{type(exc).__name__}: "
                                           f"{text[0] if text else 'no message'}")
    finally:
        if armed:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
    row["wall_s"] = round(time.perf_counter() - t0, 3)
    return row


def _check_axes(campaign: Campaign, all_cases: list[Case]) -> None:
    """ConfigError before any run when an axis or `set` key is not a scenario key (every
    case would fail, and the summary would have nothing to show)."""
    from heol_usv_ros.tools.scenario import scenario_from_dict

    if not all_cases:
        return
    try:
        scenario_from_dict(all_cases[0].data, all_cases[0].scenario)
    except ConfigError as exc:
        if "unknown key" in str(exc):
            raise ConfigError(f"campaign {campaign.name}: {exc}") from None


def _identity(case: Case) -> dict[str, Any]:
    """What names a case in its row: id, scenario, controller, seed and its axes' levels."""
    return {"id": case.id, "scenario": case.scenario, "controller": case.controller,
            "seed": case.seed, **{k: v for k, v in case.levels}}


def _as_case(row: dict, case: Case) -> dict:
    """A kept row with its case's identity: the campaign says which case a row is (a row
    written by hand or by another tool may lack its levels, and would then read as the
    base case in the summary); the row keeps its metrics."""
    identity = _identity(case)
    return {**identity, **{k: v for k, v in row.items() if k not in identity}}


def _done(results: Path) -> dict[str, dict]:
    rows = {}
    if results.exists():
        for line in results.read_text().splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by an interruption: that case runs again
            if isinstance(row, dict) and isinstance(row.get("id"), str):
                rows[row["id"]] = row  # anything else is not a row of ours: ignored
    return rows


def sweep(campaign: Campaign, out: Path, workers: int = 2, dask: str | None = None,
          progress: bool = True) -> list[dict]:
    """Run the cases not yet in out/results.jsonl; returns every row, in case order."""
    out.mkdir(parents=True, exist_ok=True)
    results = out / "results.jsonl"
    todo_all = cases(campaign)
    done = _done(results)
    for c in todo_all:
        if c.id in done:
            done[c.id] = _as_case(done[c.id], c)
    # Rewrite what was complete: a line cut by an interruption must not swallow the next.
    results.write_text("".join(json.dumps(r) + "\n" for r in done.values()))
    todo = [c for c in todo_all if c.id not in done]
    _check_axes(campaign, todo_all)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(todo_all), initial=len(todo_all) - len(todo), unit="case",
                   desc=campaign.name, smoothing=0.1)
    with results.open("a") as fh:
        def record(row: dict) -> None:
            done[row["id"]] = row
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            if bar is not None:
                bar.update()

        if todo and dask:
            _run_dask(dask, todo, campaign, record)
        elif todo and workers <= 1:
            for c in todo:
                record(run_case(c, campaign.metrics, campaign.timeout_s))
        elif todo:
            _run_pool(workers, todo, campaign, record, results, len(todo_all), done)
    if bar is not None:
        bar.close()
    rows = [done[c.id] for c in todo_all]
    write_outputs(campaign, rows, out)
    return rows


def _ignore_sigint() -> None:
    """A pool worker's initializer: Ctrl-C is the parent's to handle (a worker that took
    it printed its own traceback and went on to the next case)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_pool(workers: int, todo: list[Case], campaign: Campaign, record, results: Path,
              total: int, done: dict) -> None:
    """The cases on a local process pool. Ctrl-C: the queued cases are dropped and the
    running ones stopped at once (their workers terminated), what finished is on disk,
    one line says so."""
    pool = ProcessPoolExecutor(workers, initializer=_ignore_sigint)
    try:
        futures = [pool.submit(run_case, c, campaign.metrics, campaign.timeout_s)
                   for c in todo]
        for fut in as_completed(futures):
            record(fut.result())
    except KeyboardInterrupt:
        _stop_pool(pool)
        print(f"heol-usv: sweep interrupted: {len(done)} of {total} cases are in {results}; "
              "run the same command again to do the rest", file=sys.stderr)
        raise
    pool.shutdown()


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a pool now: its workers terminated, its queue dropped. The executor's manager
    thread then marks the futures broken, and one it finds cancelled raised
    InvalidStateError from that thread (a traceback on Ctrl-C, 3 times in 7): that thread's
    errors are the stop's own, not reported."""
    import threading

    hook = threading.excepthook
    threading.excepthook = lambda args: None if issubclass(
        args.exc_type, (InvalidStateError, BrokenProcessPool)) else hook(args)
    try:
        # The executor has no public call to stop running work.
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
    finally:
        threading.excepthook = hook


def _run_dask(address: str, todo: list[Case], campaign: Campaign, record) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise ConfigError("--dask: dask.distributed is not installed (pip install "
                          "'dask[distributed]'); without --dask the local pool runs") from None
    try:
        client = Client(address, timeout="10s")
    except OSError as exc:
        raise ConfigError(f"--dask: no Dask scheduler at {address} ({exc})") from None
    try:
        futures = client.map(run_case, todo, metrics=campaign.metrics,
                             timeout_s=campaign.timeout_s, pure=False)
        for fut in dask_completed(futures):
            record(fut.result())
    finally:
        client.close()


# -- outputs -------------------------------------------------------------------------------
def table_columns(campaign: Campaign) -> list[str]:
    extra = [k for k in LIMIT_SHARES if k not in campaign.metrics]
    return (["id", "scenario", "controller", "seed", *(a.key for a in campaign.axes),
             *campaign.metrics, *extra, "status", "reason", "wall_s"])


def write_outputs(campaign: Campaign, rows: list[dict], out: Path) -> None:
    """results.csv (one row per case), summary.md and envelope figures."""
    import csv

    cols = table_columns(campaign)
    with (out / "results.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow(row)
    (out / "summary.md").write_text(summary(campaign, rows))
    figures(campaign, rows, out)


def _level_rows(rows: list[dict], axis: Axis, value: Any, controller: str) -> list[dict]:
    return [r for r in rows if r.get("status") == "ok" and r["controller"] == controller
            and r.get(axis.key) == value]


def _levels(campaign: Campaign, rows: list[dict], axis: Axis, controller: str, metric: str):
    """(level, median, worst, limit share of the worst case) per level of the axis."""
    out = []
    for value in axis.values:
        sel = _level_rows(rows, axis, value, controller)
        if not sel:
            out.append((value, math.nan, math.nan, {}))
            continue
        worst = max(sel, key=lambda r: r[metric])
        out.append((value, float(np.median([r[metric] for r in sel])), float(worst[metric]),
                    worst))
    return out


def _cell(median: float, worst: float, worst_row: dict) -> str:
    """"median / worst", and where the worst case was at a limit for over LIMIT_SHARE_MARK
    of the window, for how long and which limit held most (rows of older campaigns carry
    limit_share alone)."""
    share = float(worst_row.get("limit_share", 0.0))
    mark = ""
    if share > LIMIT_SHARE_MARK:
        kinds = {"actuators": worst_row.get("actuator_limit_share"),
                 "yaw authority": worst_row.get("yaw_limit_share")}
        kinds = {k: float(v) for k, v in kinds.items() if v not in (None, "")}
        which = f": {max(kinds, key=kinds.get)}" if kinds else ""
        mark = f" (at a limit {100 * share:.0f} %{which})"
    return f"{median:.4g} / {worst:.4g}{mark}"


def summary(campaign: Campaign, rows: list[dict]) -> str:
    """Per scenario and axis level: median and worst per controller (marked where a limit
    was held), breaking points and the verdict against each baseline."""
    failed = [r for r in rows if r.get("status") != "ok"]
    lines = [f"# Campaign {campaign.name}", "",
             f"{len(rows)} cases ({len(rows) - len(failed)} ok, {len(failed)} failed); "
             f"scenarios {', '.join(campaign.scenarios)}; seeds {list(campaign.seeds)}.", "",
             f"A cell reads median / worst; \"at a limit N %\": the worst case was at a limit "
             "the diagnostics report for N % of the window (over "
             f"{100 * LIMIT_SHARE_MARK:.0f} %: beyond what the boat can do there), and which "
             "held most: the actuators (a propeller's thrust, or the wrench, at its limit) or "
             "the yaw authority (the yaw moment at its limit, or the heading error beyond "
             "heading_error_max, where that limit holds the turn).", ""]
    older = sum(1 for r in rows if r.get("status") == "ok" and "yaw_limit_share" not in r)
    if older:
        lines += [f"{older} of the rows were recorded before the yaw authority counted as a "
                  "limit: their share is the actuators' alone.", ""]
    if campaign.design == "one_at_a_time":
        lines += ["Each axis moves alone; the others keep the base scenario's values.", ""]
    several = len(campaign.scenarios) > 1
    if campaign.crossed:
        lines += crossed_summary(campaign, rows, LIMIT_SHARE_MARK)
        several = False
    for name in campaign.scenarios if not campaign.crossed else ():
        if several:
            lines += [f"# Scenario {name}", ""]
        lines += _scenario_summary(campaign, [r for r in rows if r.get("scenario") == name]
                                   if several else rows)
    if several:
        lines += ["# All scenarios", "", *_verdict(campaign, rows)]
    if failed:
        lines += ["## Failed cases", "", "| id | scenario | controller | seed | levels | reason |",
                  "|---|---|---|---|---|---|"]
        for r in failed:
            levels = ", ".join(f"{a.key}={r[a.key]}" for a in campaign.axes if a.key in r)
            lines.append(f"| {r['id']} | {r.get('scenario')} | {r['controller']} | "
                         f"{r['seed']} | {levels} | {r['reason']} |")
        lines.append("")
    return "\n".join(lines)


def _scenario_summary(campaign: Campaign, rows: list[dict]) -> list[str]:
    lines: list[str] = []
    for metric in campaign.metrics if campaign.design == "one_at_a_time" else ():
        cells = []
        for c in campaign.controllers:
            sel = [r for r in rows if r.get("status") == "ok" and r["controller"] == c
                   and not any(a.key in r for a in campaign.axes)]
            cells.append(_cell(float(np.median([r[metric] for r in sel])),
                               max(r[metric] for r in sel),
                               max(sel, key=lambda r: r.get("limit_share", 0.0)))
                         if sel else "-")
        lines += [f"Base scenario, {metric} (median / worst over the seeds): "
                  + "; ".join(f"{c} {x}" for c, x in zip(campaign.controllers, cells)), ""]
    for metric in campaign.metrics:
        for axis in campaign.axes:
            lines += [f"## {metric} against `{axis.key}` (median / worst over the other axes "
                      "and the seeds)", "",
                      "| " + " | ".join([axis.key, *campaign.controllers]) + " |",
                      "|" + "---|" * (1 + len(campaign.controllers))]
            per = {c: _levels(campaign, rows, axis, c, metric) for c in campaign.controllers}
            for i in range(len(axis.values)):
                cells = [_cell(*per[c][i][1:]) for c in campaign.controllers]
                lines.append(f"| {axis.label(i)} | " + " | ".join(cells) + " |")
            lines += ["", *(_breaking(campaign, axis, metric, per)), ""]
    return lines + _verdict(campaign, rows)


def _breaking(campaign: Campaign, axis: Axis, metric: str, per: dict) -> list[str]:
    out = []
    if "heol" not in per:
        return out
    heol = per["heol"]
    for base in (c for c in campaign.controllers if c != "heol"):
        first = next((i for i, (h, b) in enumerate(zip(heol, per[base])) if h[2] > b[2]), None)
        out.append(f"- first level where HEOL's worst is worse than {base}'s: "
                   f"{'none' if first is None else axis.label(first)}")
    limit = campaign.thresholds.get(metric)
    if limit is not None:
        first = next((i for i, h in enumerate(heol) if h[2] > limit), None)
        out.append(f"- first level where HEOL's worst exceeds {limit:g}: "
                   f"{'none' if first is None else axis.label(first)}")
    return out


def _verdict(campaign: Campaign, rows: list[dict]) -> list[str]:
    """HEOL against each baseline over the whole campaign, on its first metric: the
    levels where HEOL's worst is worse, the HEOL runs over the threshold without a limit
    held for over LIMIT_SHARE_MARK of the window, and the ratio of the medians."""
    if "heol" not in campaign.controllers:
        return []
    metric = campaign.metrics[0]
    ok = [r for r in rows if r.get("status") == "ok"]
    heol = [r[metric] for r in ok if r["controller"] == "heol"]
    if not heol:
        return []
    lines = [f"## Verdict on {metric}", ""]
    for base in (c for c in campaign.controllers if c != "heol"):
        worse = []
        for axis in campaign.axes:
            h = _levels(campaign, rows, axis, "heol", metric)
            b = _levels(campaign, rows, axis, base, metric)
            worse += [f"`{axis.key}` = {axis.label(i)}" for i in range(len(axis.values))
                      if h[i][2] > b[i][2]]
        others = [r[metric] for r in ok if r["controller"] == base]
        ratio = float(np.median(others)) / float(np.median(heol)) if others else math.nan
        lines.append(f"- against {base}: HEOL's worst is worse at {len(worse)} level(s)"
                     + (f" ({'; '.join(worse)})" if worse else "")
                     + f"; median {base} / median HEOL = {ratio:.2f}")
    limit = campaign.thresholds.get(metric)
    if limit is not None:
        over = [r for r in ok if r["controller"] == "heol" and r[metric] > limit]
        hidden = [r for r in over if r.get("limit_share", 0.0) <= LIMIT_SHARE_MARK]
        lines.append(f"- HEOL runs over {limit:g}: {len(over)}, of which {len(hidden)} without "
                     f"a limit held for over {100 * LIMIT_SHARE_MARK:.0f} % of the "
                     "window" + (": " + ", ".join(r["id"] for r in hidden) if hidden else ""))
    return lines + [""]


def figures(campaign: Campaign, rows: list[dict], out: Path) -> None:
    """envelope_<axis>.png per axis and metric (envelope_<scenario>_<axis>.png with several
    scenarios): median line, median-to-worst band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if campaign.crossed:
        crossed_figure(campaign, rows, out)
        return
    several = len(campaign.scenarios) > 1
    for name, axis in itertools.product(campaign.scenarios if several else [""],
                                        campaign.axes):
        mine = [r for r in rows if r.get("scenario") == name] if several else rows
        tag = "".join(ch if ch.isalnum() else "_" for ch in f"{name}_{axis.key}".strip("_"))
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool)
                      for v in axis.values)
        fig, axs = plt.subplots(1, len(campaign.metrics), figsize=(5.5 * len(campaign.metrics),
                                                                   4), squeeze=False)
        for ax, metric in zip(axs[0], campaign.metrics):
            for c in campaign.controllers:
                lv = _levels(campaign, mine, axis, c, metric)
                xs = [v for v, *_ in lv] if numeric else list(range(len(lv)))
                med = [m for _, m, *_ in lv]
                worst = [w for _, _, w, _ in lv]
                ax.plot(xs, med, marker="o", label=c)
                ax.fill_between(xs, med, worst, alpha=0.2)
            if not numeric:
                ax.set_xticks(range(len(axis.values)),
                              [axis.label(i) for i in range(len(axis.values))],
                              rotation=60 if axis.labels else 0, fontsize=7)
            ax.set_xlabel(axis.key)
            ax.set_ylabel(metric)
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
        fig.suptitle(f"{campaign.name} {name}: median and worst")
        fig.tight_layout()
        fig.savefig(out / f"envelope_{tag}.png", dpi=110)
        plt.close(fig)
