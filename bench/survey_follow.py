"""S5 with the trajectory node's loop, offline: every step planned from the boat's odometry
(not from the reference's own state, as `bench/survey.py` and `type: script` do), the plan
checked against the boat once a second and re-planned as the node does
(`MissionSession.follow`). What the wall-clock boat-survey test measures, in seconds.

Run: .venv/bin/python bench/survey_follow.py [--seeds 21 22 23] [--vessel 3dof|full]
     [--controller heol] [--trace]
Printed per seed: cross-track off the planned lines over the legs' middles (RMS, max [cm]),
the largest surge force in each join (share of the limit) and the most reverse [N],
re-plans, the hold's mean distance [m] and the yaw moment's time at its limit.
"""

from __future__ import annotations

import argparse

import numpy as np
from survey import s5_run  # bench/survey.py, beside this script

from heol_usv_ros.control.autopilot import HeadingAutopilot
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import VesselController
from heol_usv_ros.mission.plan import Boat
from heol_usv_ros.mission.session import MissionSession, line_middle, start_boat
from heol_usv_ros.tools.compare import controller_setup
from sim_node.otter_full import make_simulator
from sim_node.timeline import SAMPLE, events

SCENARIO = "s5_otter_survey_mission"
FOLLOW_PERIOD_S = 1.0  # the trajectory node's


def _boat_of(state) -> Boat:
    x, y, psi, u, v = (float(c) for c in state[:5])
    return Boat(complex(x, y), complex(u, v) * complex(np.cos(psi), np.sin(psi)), psi)


#: The wall-clock test's (test/nodes/test_boat_survey.py, short): 40 m lines; the boat
#: powered on at rest at (0, 0) heading 45 deg and drifting, the mission 20 s later, the
#: re-task at 90 s, the pause at 160 s.
SHORT_A = [5 + 0j, 45 + 0j, 45 + 10j, 5 + 10j, 5 + 20j, 45 + 20j]
SHORT_B = [5 + 5j, 45 + 5j, 45 + 15j, 5 + 15j]


def run(seed: int, vessel: str, controller: str, trace: bool = False,
        short: bool = False, pause_at_x: float | None = None) -> dict:
    s = s5_run(seed, vessel)
    script = s.reference
    s, guidance = controller_setup(s, controller)
    first = script.plans[0]
    session = MissionSession(first.limits)
    pts_a = _points_of(first)
    ev_b, ev_pause = 200.0, 420.0
    pts_b = _points_of(next(p for p in script.plans if p.t0 >= ev_b - 1e-9))
    if short:
        pts_a, pts_b, ev_b, ev_pause = SHORT_A, SHORT_B, 90.0, 160.0
        s = s.with_plant(initial_state=(0.0, 0.0, 0.785398, 0.0, 0.0, 0.0))
    t_mission = 20.0 if short else 0.0
    if not short:
        session.start(pts_a, start_boat(list(s.initial_state)), 0.0)
    sim = make_simulator(s.vessel, s.initial_state, s.environment, s.limits)
    th = s.vessel.thrusters
    allocator = th if s.vessel.through_allocator else None
    ctl = VesselController(guidance or s.controller.make(), HeadingAutopilot(s.autopilot),
                           allocator)
    commands = (0.0, 0.0)
    measured: dict[int, tuple] = {}
    t_next_follow = FOLLOW_PERIOD_S
    log = []  # t, true position, tau_u, tau_r, lines in force, event
    joins = {"mission": 0.0}
    paused_until = None
    for t_ev, kind, k, stamp in events(s.environment.odometry, s.period_s, s.duration_s):
        sim.advance(t_ev, commands, s.plant.integration_step_s, allocator is not None)
        if kind == SAMPLE:
            if k == 0 or not sim.odom_dropped():
                measured[k] = sim.measure()
            continue
        state = measured.pop(k, None)
        if state is None:
            continue
        boat = _boat_of(state)
        if session.plan is None:
            if stamp < t_mission:
                continue  # no reference yet: nothing commanded, the boat drifts
            plan = session.start(pts_a, boat, stamp)
            joins["mission"] = stamp
            if trace:
                print(f"{stamp:7.1f} s  mission from ({boat.position.real:.1f}, "
                      f"{boat.position.imag:.1f}): {plan.duration_s:.0f} s, line 1 from "
                      f"{plan.spans[0].s_start:.0f} m")
        if ev_b is not None and stamp >= ev_b:
            plan = session.start(pts_b, boat, stamp)
            ev_b = None
            if trace:
                print(f"{stamp:7.1f} s  re-tasked from ({boat.position.real:.1f}, "
                      f"{boat.position.imag:.1f}) heading {np.degrees(boat.heading):.0f} deg: "
                      f"{plan.duration_s:.0f} s, line 1 from {plan.spans[0].s_start:.0f} m")
            joins["re-task"] = stamp
        elif ev_pause is not None and (stamp >= ev_pause if pause_at_x is None else
                                       ev_b is None and boat.position.real >= pause_at_x
                                       and abs(boat.position.imag - 5.0) < 0.5):
            session.pause(boat, stamp)
            paused_until, ev_pause = stamp + 15.0, None
            if trace:
                print(f"{stamp:7.1f} s  paused at ({boat.position.real:.1f}, "
                      f"{boat.position.imag:.1f})")
        elif paused_until is not None and stamp >= paused_until:
            plan = session.resume(boat, stamp)
            paused_until = None
            if trace:
                starts = [f"({sp.a.real:.1f}, {sp.a.imag:.1f})" for sp in plan.spans[:2]]
                print(f"{stamp:7.1f} s  resumed from ({boat.position.real:.1f}, "
                      f"{boat.position.imag:.1f}): lines from {', '.join(starts)}, "
                      f"{plan.duration_s:.0f} s")
            joins["resume"] = stamp
        elif stamp >= t_next_follow:
            t_next_follow += FOLLOW_PERIOD_S
            why = session.follow(boat, stamp)
            if why and trace:
                print(f"{stamp:7.1f} s  {why}  boat ({boat.position.real:.1f}, "
                      f"{boat.position.imag:.1f})")
        plan = session.plan
        out = ctl.step(OdometrySample(stamp, *state), plan.sample)
        commands = out.thrust if out.thrust is not None else (out.guidance.tau_u, out.tau_r)
        x, y = sim.state[:2]
        reach_err = abs(np.angle(np.exp(1j * (out.guidance.psi_ref - state[2]))))
        log.append((stamp, complex(x, y), out.guidance.tau_u, out.tau_r, line_middle(plan, stamp),
                    reach_err))
    return _metrics(s, session, log, joins, plan)


def _points_of(plan) -> list[complex]:
    pts = []
    for sp in plan.spans:
        pts += [sp.a, sp.b]
    return pts


def _metrics(s, session, log, joins, last_plan) -> dict:
    t = np.array([r[0] for r in log])
    z = np.array([r[1] for r in log])
    tau_u = np.array([r[2] for r in log])
    tau_r = np.array([r[3] for r in log])
    off = np.array([abs(((p - ln[0]) * ln[1].conjugate()).imag)
                    for (_, p, _, _, ln, _) in log if ln is not None])
    lim = s.limits.surge_force_max
    beyond = np.array([r[5] > 0.2 for r in log])
    out = {"rms_cm": 100 * float(np.sqrt(np.mean(off ** 2))), "max_cm": 100 * float(off.max()),
           "psi_beyond_0.2": float(np.mean(beyond)),
           "samples": len(off), "replans": session.replans}
    for name, t0 in joins.items():
        m = (t >= t0) & (t <= t0 + 40.0)
        out[f"{name}_share"] = float(tau_u[m].max() / lim)
        out[f"{name}_reverse_n"] = min(0.0, float(tau_u[m].min()))
    plan = session.plan
    t_rest = plan.t0 + plan.duration_s
    hold = t >= max(t_rest, t[-1] - 60.0)
    out["hold_m"] = float(np.mean(np.abs(z[hold] - plan.goal)))
    out["yaw_at_limit"] = float(np.mean(np.abs(tau_r[hold]) >= 0.999 * s.limits.yaw_moment_max))
    out["rested_s"] = float(t_rest)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[21, 22, 23])
    parser.add_argument("--vessel", choices=("3dof", "full"), default="3dof")
    parser.add_argument("--controller", default="heol")
    parser.add_argument("--trace", action="store_true", help="print every re-plan")
    parser.add_argument("--short", action="store_true",
                        help="the wall-clock test's survey and events instead of S5's")
    parser.add_argument("--pause-at-x", type=float, default=None,
                        help="pause when the boat reaches this x [m] on the second "
                             "survey's first line (y = 5 m) instead of at a time")
    args = parser.parse_args()
    for seed in args.seeds:
        m = run(seed, args.vessel, args.controller, args.trace, args.short, args.pause_at_x)
        print(f"seed {seed} {args.vessel} {args.controller}: "
              + ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                          for k, v in m.items()))


if __name__ == "__main__":
    main()
