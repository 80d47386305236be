"""Offline closed loop: simulator, guidance and autopilot stepped in one process.

The plant's timeline (`sim_node.timeline`) says when odometry samples are taken and when
they arrive: at each sample the sensor measures (noise drawn, loss decided); at each
arrival the guidance (F_u*, ψ*) and the autopilot (τ_r) run on it and their commands act
from then on; between events the vessel is integrated with RK4 steps of at most
`integration_step_s`. The nodes do the same over topics, and the reference is the one they
get: sampled as the trajectory node publishes it, evaluated between samples by the same
quintic Hermite. A lost odometry message (scenario `disturbances.dropout`) never arrives:
the vessel holds its commands.
"""

from __future__ import annotations

import numpy as np

from heol_usv_ros.control.autopilot import HeadingAutopilot
from heol_usv_ros.control.reference import END_MARGIN_S, SAMPLE_PERIOD_S, sample_reference
from heol_usv_ros.control.samples import OdometrySample
from heol_usv_ros.control.vessel_controller import VesselController
from heol_usv_ros.tools.metrics import RunLog
from heol_usv_ros.tools.scenario import Scenario
from sim_node.otter_full import make_simulator
from sim_node.timeline import SAMPLE, events


def published_reference(scenario: Scenario):
    """The scenario's reference as the `trajectory` node publishes it (`heol-usv run`)."""
    return sample_reference(scenario.reference, scenario.duration_s + END_MARGIN_S,
                            SAMPLE_PERIOD_S)


def run_offline(scenario: Scenario, guidance=None, autopilot=None) -> RunLog:
    """Simulate the scenario for its duration; one log row per odometry sample: the true
    state at its time and the commands computed from it (the held ones if it never
    arrived).

    `guidance` replaces the scenario's own (another law, LOS, another estimator);
    `autopilot` likewise.
    """
    sim = make_simulator(scenario.vessel, scenario.initial_state, scenario.environment,
                          scenario.limits)
    th = scenario.vessel.thrusters
    # The allocator's yaw-first allocation, unless the vessel's own driver takes the
    # wrench (`vessel.driver: plain`, as a plain Otter driver).
    allocator = th if scenario.vessel.through_allocator else None
    controller = VesselController(guidance or scenario.controller.make(),
                                  autopilot or HeadingAutopilot(scenario.autopilot), allocator)
    ref = published_reference(scenario).sample
    h_max = scenario.plant.integration_step_s
    rows: list[list] = []
    measured: dict[int, tuple] = {}
    held = [0.0, 0.0, 0.0, 0j, 0.0, 0.0]  # ψ*, τ_u, τ_r, F̂, T_L, T_R of the last command
    commands = (0.0, 0.0)  # nothing acts before the first arrival
    advance, measure = sim.advance, sim.measure
    on_thrusters = allocator is not None
    for t_ev, kind, k, stamp in events(scenario.environment.odometry, scenario.period_s,
                                       scenario.duration_s):
        advance(t_ev, commands, h_max, on_thrusters)
        if kind == SAMPLE:
            x, y, psi = sim.state[:3]
            state = measure()
            at_stamp = ref(t_ev)
            # The first sample is never lost: the loops need one to start.
            if k == 0 or not sim.odom_dropped():
                measured[k] = (state, at_stamp)
            p, u_, r_, f_, tl, tr = held
            rows.append([t_ev, x, y, at_stamp[0], psi, p, u_, r_, f_,
                         sim.disturbance_world(t_ev), tl, tr])
            continue
        sample = measured.pop(k, None)
        if sample is None:  # lost: the vessel holds its commands
            continue
        state, at_stamp = sample
        # The reference at the stamp was evaluated for the log already.
        out = controller.step(OdometrySample(stamp, *state),
                              lambda t, s=stamp, a=at_stamp: a if t == s else ref(t))
        cmd, tau_r = out.guidance, out.tau_r
        # A thruster vessel gets the allocator's thrusts (the graph's allocator node), or
        # its driver makes them of the wrench.
        if out.thrust is not None:
            thrust = commands = out.thrust
        else:
            commands = (cmd.tau_u, tau_r)
            thrust = sim.driver_thrusts(*commands) if th is not None else (0.0, 0.0)
        held = [cmd.psi_ref, cmd.tau_u, tau_r, cmd.F_hat, *thrust]
        row = rows[k]
        row[5:9], row[10:12] = held[:4], held[4:]
    return log_from_rows(rows, thrusters=th is not None)


def log_from_rows(rows: list[list], thrusters: bool = False) -> RunLog:
    """RunLog from rows (t, x, y, ζ*, ψ, ψ*, τ_u, τ_r, F̂, disturbance, T_L, T_R)."""
    cols = list(zip(*rows))
    f = lambda i: np.asarray(cols[i], dtype=float)  # noqa: E731
    c = lambda i: np.asarray(cols[i], dtype=complex)  # noqa: E731
    return RunLog(t=f(0), position=f(1) + 1j * f(2), reference=c(3), psi=f(4), psi_ref=f(5),
                  tau_u=f(6), tau_r=f(7), F_hat=c(8), disturbance=c(9),
                  thrust=np.column_stack([f(10), f(11)]) if thrusters else None)
