"""`heol-usv compare`: HEOL against the controllers marine users already have, offline.

Controllers (same vessel, disturbances and heading autopilot loop):
- ``heol``: the scenario's own (flatness + iPD with F̂);
- ``flatness-pid``: flatness + PID tuned to the same bandwidth (triple pole at −1);
- ``los-pid``: line-of-sight path following with PID surge-speed and PID heading loops.

Per scenario and controller: RMS and max position error, RMS cross-track error (distance to
the reference's track), control effort ∫τ_u² dt and ∫τ_r² dt, time at an actuator limit,
all after `settle_after_s`, with the wall time and real-time factor of the run.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from heol_usv_ros.contract.controllers import REGISTRY
from heol_usv_ros.control.defaults import los_autopilot, los_defaults
from heol_usv_ros.control.los import LosGuidance
from heol_usv_ros.control.names import controller_name, law_of
from heol_usv_ros.mission.session import ScriptedMission
from heol_usv_ros.tools.metrics import (
    RunLog,
    cross_track_errors,
    effort_metrics,
    json_safe,
    tracking_metrics,
)
from heol_usv_ros.tools.scenario import Scenario, load_scenario
from heol_usv_ros.tools.simulate import published_reference, run_offline

#: What `heol-usv compare` runs unless told otherwise.
CONTROLLERS = tuple(REGISTRY)  # HEOL and the baselines the graph runs too
SCENARIOS = ("s1_hovercraft_line", "s2_otter_circle", "s3_otter_figure8", "s4_otter_survey")


def los_guidance(scenario: Scenario) -> LosGuidance:
    """The LOS baseline on the scenario's track (as the `guidance_los` node samples it)."""
    params = los_defaults(scenario.vessel, scenario.controller.guidance)
    ref = published_reference(scenario)
    return LosGuidance(params, ref, ref.times[0], ref.t_end)


def controller_setup(scenario: Scenario, controller: str):
    """(scenario as run, guidance object or None for the scenario's own) of a controller
    of the vocabulary (`control.names`)."""
    name = controller_name(controller)
    if name == "los-pid":
        return replace(scenario, autopilot=los_autopilot(scenario.autopilot)), \
            los_guidance(scenario)
    return scenario.with_law(law_of(name)), None


def run_metrics(scenario: Scenario, controller: str, log: RunLog) -> dict:
    settle = scenario.settle_after_s
    track = tracking_metrics(log, settle, scenario.name, controller)
    sel = log.t >= settle - 1e-9
    xte = cross_track_errors(log.position[sel], log.reference)
    th = scenario.vessel.thrusters
    lim = scenario.limits
    eff = effort_metrics(log, settle,
                         thrust_limits=(th.thrust_min_n, th.thrust_max_n) if th else None,
                         yaw_moment_max=lim.yaw_moment_max,
                         surge_limits=(lim.surge_force_min, lim.surge_force_max),
                         heading_error_max=scenario.autopilot.heading_error_max)
    return {"scenario": scenario.name, "controller": controller,
            "rms_error_m": track["rms_error_m"], "max_error_m": track["max_error_m"],
            "rms_cross_track_m": float(np.sqrt(np.mean(xte**2))), **eff,
            **line_metrics(scenario, log)}


def line_metrics(scenario: Scenario, log: RunLog) -> dict[str, float]:
    """Off the lines the user planned (a mission scenario, S5): RMS and max cross-track [m]
    over the survey legs' middles, the whole run (joins, turns and the hold are not on a
    line's middle); NaN for a scenario without planned lines."""
    if not isinstance(scenario.reference, ScriptedMission):
        return {"rms_line_cross_track_m": math.nan, "max_line_cross_track_m": math.nan}
    along = scenario.reference.line_cross_track(log.t, log.position)
    along = along[np.isfinite(along)]
    if not along.size:
        return {"rms_line_cross_track_m": math.nan, "max_line_cross_track_m": math.nan}
    return {"rms_line_cross_track_m": float(np.sqrt(np.mean(along**2))),
            "max_line_cross_track_m": float(along.max())}


def compare(scenarios: list[str | Scenario], controllers: list[str]) -> list[dict]:
    """One row per scenario (a name, or a Scenario as loaded) and controller."""
    rows = []
    for item in scenarios:
        base = load_scenario(item) if isinstance(item, str) else item
        for controller in controllers:
            scenario, guidance = controller_setup(base, controller)
            t0 = time.perf_counter()
            log = run_offline(scenario, guidance)
            wall = time.perf_counter() - t0
            row = run_metrics(base, controller, log)
            row.update(wall_s=wall, realtime_factor=scenario.duration_s / wall)
            row["_log"] = log
            rows.append(row)
    return rows


_COLUMNS = (("controller", "controller", "{}"), ("rms_error_m", "RMS error [m]", "{:.4g}"),
            ("max_error_m", "max error [m]", "{:.4g}"),
            ("rms_cross_track_m", "RMS cross-track [m]", "{:.4g}"),
            ("effort_tau_u", "∫τ_u² dt", "{:.4g}"), ("effort_tau_r", "∫τ_r² dt", "{:.4g}"),
            ("time_at_limit_s", "at a limit [s]", "{:.2f}"), ("wall_s", "wall [s]", "{:.2f}"),
            ("realtime_factor", "× real time", "{:.0f}"))


def markdown(rows: list[dict]) -> str:
    out = []
    for name in dict.fromkeys(r["scenario"] for r in rows):
        out += [f"### {name}", "", "| " + " | ".join(c[1] for c in _COLUMNS) + " |",
                "|" + "---|" * len(_COLUMNS)]
        for r in rows:
            if r["scenario"] == name:
                out.append("| " + " | ".join(fmt.format(r[k]) for k, _, fmt in _COLUMNS) + " |")
        out.append("")
    return "\n".join(out)


def figure(rows: list[dict], path: Path) -> None:
    """Per scenario: the reference and every controller's track (top), and the position
    error over time on a log scale (bottom: the tracks of good controllers overlap)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(r["scenario"] for r in rows))
    fig, axes = plt.subplots(2, len(names), figsize=(5.5 * len(names), 8.5), squeeze=False,
                             gridspec_kw={"height_ratios": [3, 2]})
    for ax, err_ax, name in zip(axes[0], axes[1], names):
        mine = [r for r in rows if r["scenario"] == name]
        ref = mine[0]["_log"].reference
        ax.plot(ref.real, ref.imag, "k--", lw=1.0, label="reference")
        for r in mine:
            p = r["_log"].position
            ax.plot(p.real, p.imag, lw=1.0, label=f"{r['controller']} "
                    f"(RMS {r['rms_error_m']:.3g} m)")
            log = r["_log"]
            err_ax.semilogy(log.t, np.maximum(np.abs(log.error), 1e-6), lw=0.8,
                            label=r["controller"])
        err_ax.set_xlabel("t [s]")
        err_ax.set_ylabel("|position error| [m]")
        err_ax.grid(True, which="both", alpha=0.3)
        ax.set_title(name)
        ax.set_xlabel("x (east) [m]")
        ax.set_ylabel("y (north) [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(rows: list[dict], out: Path, figures: bool = True) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    table = out / "compare.md"
    table.write_text(markdown(rows) + "\n")
    data = out / "compare.json"
    data.write_text(json.dumps(json_safe([{k: v for k, v in r.items() if k != "_log"}
                                          for r in rows]), indent=2) + "\n")
    written = [table, data]
    if figures:
        fig = out / "compare.png"
        figure(rows, fig)
        written.append(fig)
    return written
