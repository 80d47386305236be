"""A surveyor's run, offline: a lawnmower behind a 10 Hz receiver in S3's weather, re-tasked
mid-run, paused 15 s and resumed, held at the end; HEOL against LOS + PID and flatness + PID.

Run: .venv/bin/python bench/survey.py [--seeds 21 22 23] [--vessel 3dof|full|both]
     [--workers 2]
The timeline (mission time): survey A (60 m x 40 m, 10 m lanes) sent to a boat powered on
5 m from its first waypoint and drifting with the current; at 200 s survey B (the same box,
lanes 5 m over) replaces it from where the boat is; at 420 s a 15 s pause, then resume; the
end held 60 s. The mission layer plans each step from the reference's own state then (the
boat tracks it within centimetres; on the graph the trajectory node plans from the
odometry). Printed per controller, median / worst over the seeds:
- cross-track off the planned lines over the legs' middles (10 % of each line cut at both
  ends) [cm], RMS and max;
- the reference's furthest from the lines (extended) outside the joins [m];
- joins (start, re-task, resume: from the plan's start to the first line's start): the
  largest surge force as a share of the limit, and the most reverse [N];
- the hold: mean distance to the last waypoint over its 60 s [m], share of the time the
  yaw moment sits at its limit.
"""

from __future__ import annotations

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np

from heol_usv_ros.mission.inputs import survey_lines
from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.plan import Boat
from heol_usv_ros.mission.session import MissionSession
from heol_usv_ros.tools.compare import controller_setup
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline
from sim_node.environment import Noise

RTK = {"position_std": 0.02, "heading_std": math.radians(0.3), "velocity_std": 0.03,
       "yaw_rate_std": 0.01}
SURVEY_A = [0j, 60 + 0j, 60 + 10j, 10j, 20j, 60 + 20j, 60 + 30j, 30j, 40j, 60 + 40j]
SURVEY_B = [5j, 60 + 5j, 60 + 15j, 15j, 25j, 60 + 25j, 60 + 35j, 35j]
START = -3 - 4j  # powered on 5 m from the first waypoint
T_RETASK, T_PAUSE, PAUSE_S, HOLD_S = 200.0, 420.0, 15.0, 60.0
CONTROLLERS = ("heol", "los-pid", "flatness-pid")


class Timeline:
    """The mission's reference over the run: each plan from its start time on."""

    def __init__(self, heading: float, drift: complex):
        session = MissionSession(MissionLimits())
        self.plans = [session.start(SURVEY_A, Boat(START, drift, heading), 0.0)]
        self.joins = [(0.0, self.plans[0])]

        def boat_at(t: float) -> Boat:
            p, v, _ = self.sample(t)
            return Boat(p, v, float(np.angle(v)) if abs(v) > 1e-9 else heading)

        self.plans.append(session.start(SURVEY_B, boat_at(T_RETASK), T_RETASK))
        self.joins.append((T_RETASK, self.plans[-1]))
        self.plans.append(session.pause(boat_at(T_PAUSE), T_PAUSE))
        self.plans.append(session.resume(boat_at(T_PAUSE + PAUSE_S), T_PAUSE + PAUSE_S))
        self.joins.append((T_PAUSE + PAUSE_S, self.plans[-1]))
        last = self.plans[-1]
        self.end_s = last.t0 + last.duration_s
        self.duration_s = self.end_s + HOLD_S

    def plan_at(self, t: float):
        return [p for p in self.plans if p.t0 <= t][-1] if t >= 0 else self.plans[0]

    def sample(self, t: float):
        return self.plan_at(t).sample(t)

    def line_samples(self, t: np.ndarray) -> tuple[np.ndarray, list]:
        """For each time, the (a, d) of the line whose middle the reference is on (None
        elsewhere)."""
        out = [None] * len(t)
        for i, ti in enumerate(t):
            plan = self.plan_at(ti)
            if not plan.spans or ti >= plan.t0 + plan.duration_s:
                continue
            s = plan.arc_length(ti)
            for sp in plan.spans:
                cut = 0.1 * (sp.s_end - sp.s_start)
                if sp.s_start + cut <= s <= sp.s_end - cut:
                    out[i] = (sp.a, (sp.b - sp.a) / abs(sp.b - sp.a))
                    break
        return t, out


def run(args):
    controller, seed, vessel = args
    s = load_scenario("s3_otter_figure8")
    x, y, psi = START.real, START.imag, s.initial_state[2]
    drift = complex(s.environment.current)
    body = drift * complex(math.cos(psi), -math.sin(psi))
    env = replace(s.environment, noise=Noise(**RTK, fix_period_s=0.1, seed=seed))
    timeline = Timeline(psi, drift)
    s = s.with_plant(environment=env, period_s=0.02, integration_step_s=0.01,
                     initial_state=(x, y, psi, body.real, body.imag, 0.0),
                     duration_s=timeline.duration_s)
    if vessel == "full":
        s = s.with_plant(vessel=replace(s.vessel, dynamics="otter_6dof"))
    s = s.with_controller(period_s=0.02, velocity_period_s=0.1)
    s = replace(s, reference=timeline)
    s, guidance = controller_setup(s, controller)
    t0 = time.perf_counter()
    log = run_offline(s, guidance=guidance)
    # Cross-track over the legs' middles, against the planned lines.
    _, lines = timeline.line_samples(log.t)
    on = np.array([ln is not None for ln in lines])
    cross = np.array([abs(((z - ln[0]) * ln[1].conjugate()).imag)
                      for z, ln in zip(log.position[on], [ln for ln in lines if ln])])
    before = log.t[on] < T_PAUSE
    # Joins: surge force from each plan's start to its first line's start.
    joins = []
    for t_start, plan in timeline.joins:
        first = plan.spans[0].s_start
        t_on = next(t for t in np.arange(t_start, plan.t0 + plan.duration_s, 0.1)
                    if plan.arc_length(t) >= first)
        m = (log.t >= t_start) & (log.t <= t_on)
        joins.append((np.max(log.tau_u[m]) / s.limits.surge_force_max,
                      min(0.0, float(np.min(log.tau_u[m])))))
    hold = log.t >= timeline.end_s
    goal = timeline.plans[-1].goal
    hold_mean = float(np.mean(np.abs(log.position[hold] - goal)))
    yaw_limit = np.mean(np.abs(log.tau_r[hold]) >= 0.999 * s.limits.yaw_moment_max)
    return (controller, seed, vessel, float(np.sqrt(np.mean(cross ** 2))),
            float(cross.max()), max(j[0] for j in joins), min(j[1] for j in joins),
            hold_mean, float(yaw_limit), float(np.sqrt(np.mean(cross[before] ** 2))),
            time.perf_counter() - t0)


def reference_off_lines() -> float:
    """The reference's furthest [m] from the nearer of its survey's lines (extended),
    outside the joins (plan property: the same for every controller)."""
    tl = Timeline(math.radians(45.0), 0j)
    worst = 0.0
    for plan, pts in ((tl.plans[0], SURVEY_A), (tl.plans[1], SURVEY_B)):
        s = np.linspace(plan.spans[0].s_lead, plan.path.length, 20001)
        p, _, _ = plan.path.frames(s)
        lanes = np.array(sorted({a.imag for a, _ in survey_lines(pts)}))
        worst = max(worst, float(np.max(np.min(np.abs(p.imag[:, None] - lanes), axis=1))))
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
