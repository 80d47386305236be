"""A surveyor's run, offline: a lawnmower behind a 10 Hz receiver in S3's weather, re-tasked
mid-run, paused 15 s and resumed, held at the end; HEOL against LOS + PID and flatness + PID.

Run: .venv/bin/python bench/survey.py [--seeds 21 22 23] [--vessel 3dof|full|both]
     [--workers 2]
The run is S5 (config/s5_otter_survey_mission.yaml): survey A (60 m x 40 m, 10 m lanes)
for a boat powered on 5 m from its first waypoint and drifting with the current; at 200 s
survey B (the same box, lanes 5 m over) replaces it; at 420 s a 15 s pause, then resume;
the end held 60 s. The mission layer plans each step from the reference's own state then
(the boat tracks it within centimetres; on the graph the trajectory node plans from the
odometry); only the noise seed changes between runs. Printed per controller, median /
worst over the seeds:
- cross-track off the planned lines over the legs' middles (10 % of each line cut at both
  ends) [cm], RMS and max;
- the reference's furthest from the lines (extended) outside the joins [m];
- joins (start, re-task, resume: from the plan's start to where the first line's lead-in
  starts): the largest surge force as a share of the limit, and the most reverse [N]
  (at the cruise speed into S5's wind and current the boat needs about 55 % of it);
- the hold: mean distance to the last waypoint over its 60 s [m], share of the time the
  yaw moment sits at its limit.
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.tools.compare import controller_setup
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline

SCENARIO = "s5_otter_survey_mission"
CONTROLLERS = ("heol", "los-pid", "flatness-pid")


def s5_run(seed: int, vessel: str):
    """S5 with the noise of `seed`, on the 3-DOF or the full Otter (`vessel` full)."""
    s = load_scenario(SCENARIO)
    env = s.environment
    s = s.with_plant(environment=replace(env, noise=replace(env.noise, seed=seed)))
    if vessel == "full":
        s = s.with_plant(vessel=replace(s.vessel, dynamics="otter_6dof"))
    return s


def run(args):
    controller, seed, vessel = args
    s = s5_run(seed, vessel)
    mission = s.reference
    s, guidance = controller_setup(s, controller)
    t0 = time.perf_counter()
    log = run_offline(s, guidance=guidance)
    # Cross-track over the legs' middles, against the planned lines.
    along = mission.line_cross_track(log.t, log.position)
    on = np.isfinite(along)
    cross = along[on]
    t_pause = next(p.t0 for p in mission.plans if p.kind == "hold")
    before = log.t[on] < t_pause
    # Joins: surge force from each plan's start to where its first lead-in starts.
    joins = []
    for t_start, plan in mission.joins:
        first = plan.spans[0].s_lead
        t_on = next(t for t in np.arange(t_start, plan.t0 + plan.duration_s, 0.1)
                    if plan.arc_length(t) >= first)
        m = (log.t >= t_start) & (log.t <= t_on)
        joins.append((np.max(log.tau_u[m]) / s.limits.surge_force_max,
                      min(0.0, float(np.min(log.tau_u[m])))))
    hold = log.t >= mission.end_s
    goal = mission.plans[-1].goal
    hold_mean = float(np.mean(np.abs(log.position[hold] - goal)))
    yaw_limit = np.mean(np.abs(log.tau_r[hold]) >= 0.999 * s.limits.yaw_moment_max)
    return (controller, seed, vessel, float(np.sqrt(np.mean(cross ** 2))),
            float(cross.max()), max(j[0] for j in joins), min(j[1] for j in joins),
            hold_mean, float(yaw_limit), float(np.sqrt(np.mean(cross[before] ** 2))),
            time.perf_counter() - t0)


def reference_off_lines() -> float:
    """The reference's furthest [m] from the nearer of its survey's lines (extended),
    after each survey's join (a property of the plans: the same for every controller)."""
    worst = 0.0
    for plan in load_scenario(SCENARIO).reference.plans:
        if plan.kind != "survey":
            continue
        s = np.linspace(plan.spans[0].s_lead, plan.path.length, 20001)
        p, _, _ = plan.path.frames(s)
        lanes = [(sp.a, (sp.b - sp.a) / abs(sp.b - sp.a)) for sp in plan.spans]
        off = np.min([np.abs(((p - a) * d.conjugate()).imag) for a, d in lanes], axis=0)
        worst = max(worst, float(off.max()))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[21, 22, 23])
    parser.add_argument("--vessel", choices=("3dof", "full", "both"), default="both")
    parser.add_argument("--workers", type=int, default=2)
    a = parser.parse_args()
    vessels = ("3dof", "full") if a.vessel == "both" else (a.vessel,)
    jobs = [(c, s, v) for v in vessels for c in CONTROLLERS for s in a.seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as pool:
        results = list(pool.map(run, jobs))
    print(f"reference furthest from its lines outside the joins: {reference_off_lines():.2f} m "
          f"(mission_turn_allowance_m {MissionLimits().mission_turn_allowance_m:g})")
    print(f"seeds {a.seeds}; median / worst")
    print("| vessel | controller | cross-track RMS [cm] | before the pause | cross-track max "
          "[cm] | joins: surge share of limit | joins: most reverse [N] | hold mean [m] | "
          "hold yaw at limit |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v in vessels:
        for c in CONTROLLERS:
            r = np.array([x[3:10] for x in results if x[0] == c and x[2] == v])
            med = np.median(r, axis=0)
            worst = [r[:, 0].max(), r[:, 1].max(), r[:, 2].max(), r[:, 3].min(),
                     r[:, 4].max(), r[:, 5].max(), r[:, 6].max()]
            print(f"| {v} | {c} | {med[0] * 100:.2f} / {worst[0] * 100:.2f} | "
                  f"{med[6] * 100:.2f} / {worst[6] * 100:.2f} | "
                  f"{med[1] * 100:.2f} / {worst[1] * 100:.2f} | {med[2]:.0%} / {worst[2]:.0%} | "
                  f"{med[3]:.1f} / {worst[3]:.1f} | {med[4]:.3f} / {worst[4]:.3f} | "
                  f"{med[5]:.0%} / {worst[5]:.0%} |")
    print(f"{len(jobs)} runs in {time.perf_counter() - t0:.0f} s wall, {a.workers} workers")


if __name__ == "__main__":
    main()
