"""Offline closed loop: simulator, guidance and autopilot stepped in one process.

Each control period: measure, guidance (F_u*, ψ*), autopilot (τ_r), then the vessel
integrates over the period with both commands held. The nodes do the same over topics,
and the reference is the one they get: sampled as the trajectory node publishes it and
evaluated between samples by the same quintic Hermite. A dropped odometry message
(scenario `disturbances.dropout`) skips both loops for that period, as in the ROS graph
where the message never arrives.
"""

from __future__ import annotations

import numpy as np

from heol_usv_ros.control.autopilot import HeadingAutopilot
from heol_usv_ros.control.reference import END_MARGIN_S, SAMPLE_PERIOD_S, sample_reference
from heol_usv_ros.tools.metrics import RunLog
from heol_usv_ros.tools.scenario import Scenario
from sim_node.dynamics import VesselSimulator


def published_reference(scenario: Scenario):
    """The scenario's reference as the `trajectory` node publishes it (`heol-usv run`)."""
    return sample_reference(scenario.reference, scenario.duration_s + END_MARGIN_S,
                            SAMPLE_PERIOD_S)


def run_offline(scenario: Scenario, guidance=None, autopilot=None) -> RunLog:
    """Simulate the scenario for its duration; one log row per control step.

    `guidance` replaces the scenario's own (another law, LOS, another estimator);
    `autopilot` likewise.
    """
    sim = VesselSimulator(scenario.vessel, scenario.initial_state, scenario.environment,
                          scenario.limits)
    guidance = guidance or scenario.controller.make()
    autopilot = autopilot or HeadingAutopilot(scenario.autopilot)
    ref = published_reference(scenario).sample
    h = scenario.period_s
    steps = int(round(scenario.duration_s / h)) + 1
    rows = []
    append = rows.append
    cmd = tau_r = None
    for k in range(steps):
        t = k * h
        sim.t = t  # no drift from summing h
        true_x, true_y, true_psi = sim.state[:3]
        x, y, psi, u, v, r = sim.measure()
        p_ref, v_ref, a_ref = ref(guidance.reference_time(t))
        # A lost odometry message: neither loop runs and the vessel holds its commands.
        if cmd is None or not sim.odom_dropped():
            cmd = guidance.step(t, x, y, psi, u, v, p_ref, v_ref, a_ref, r)
            tau_r = autopilot.step(t, psi, r, cmd.psi_ref)
        dist = sim.disturbance_world(t)
        sim.step(cmd.tau_u, tau_r, h)  # on a thruster vessel, sets the thrust commands
        append((t, true_x, true_y, p_ref, true_psi, cmd.psi_ref, cmd.tau_u, tau_r, cmd.F_hat,
                dist, *sim.thrust_command))
    return log_from_rows(rows, thrusters=scenario.vessel.thrusters is not None)


def log_from_rows(rows: list[tuple], thrusters: bool = False) -> RunLog:
    cols = list(zip(*rows))
    f = lambda i: np.asarray(cols[i], dtype=float)  # noqa: E731
    c = lambda i: np.asarray(cols[i], dtype=complex)  # noqa: E731
    return RunLog(t=f(0), position=f(1) + 1j * f(2), reference=c(3), psi=f(4), psi_ref=f(5),
                  tau_u=f(6), tau_r=f(7), F_hat=c(8), disturbance=c(9),
                  thrust=np.column_stack([f(10), f(11)]) if thrusters else None)
