"""A mission, then a second one mid-run, flown by the shipped S3 controller on its Otter with
RTK-grade odometry (issue 21's acceptance, offline: the node builds the second mission from
the boat's odometry; here from the first reference at that time, which the boat tracks
within centimetres). Each is within 5 cm 30 s after it came, and tracked within 5 cm RMS
to its end; the second joins without a full-thrust chase (surge below 80 % of its limit).
The first, from rest with the bow 45° off the path and the current from behind, does not:
the boat turns round against the current (4 m behind at worst) and catches up at full
thrust; measured, not asserted (doc/real-vessel.md). Sent to a boat drifting with the
current, as after power-on, it joins within 80 % too (the last test)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from heol_usv_ros.mission.limits import MissionLimits
from heol_usv_ros.mission.plan import Boat, plan_route
from heol_usv_ros.tools.scenario import load_scenario
from heol_usv_ros.tools.simulate import run_offline
from sim_node.environment import Noise

T_SECOND = 90.0


class _TwoMissions:
    """Mission A from the boat's start at t = 0 (position, world velocity); at T_SECOND,
    mission B from where A's reference is then (position and velocity)."""

    def __init__(self, start: complex, velocity: complex = 0j, heading: float = 0.0):
        limits = MissionLimits()
        self.a = plan_route([30 + 0j, 30 + 30j], Boat(start, velocity, heading), limits, 0.0)
        p, v, _ = self.a.sample(T_SECOND)
        self.b = plan_route([0j, -10 + 5j], Boat(p, v, float(np.angle(v))), limits, T_SECOND)

    def sample(self, t: float):
        return self.a.sample(t) if t < T_SECOND else self.b.sample(t)


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_two_missions_join_gently_and_track_within_5_cm(seed):
    # Three noise seeds: the stop at a mission's last waypoint is a regime where one seed
    # can pass and the next fail (ψ* = arg q itself gave 4.47 / 5.31 cm on seeds 11 / 12).
    s = load_scenario("s3_otter_figure8")
    start = complex(*s.initial_state[:2])
    noise = Noise(position_std=0.02, heading_std=np.radians(0.3), velocity_std=0.03,
                  yaw_rate_std=0.01, seed=seed)
    s = replace(s, reference=_TwoMissions(start, heading=s.initial_state[2])).with_plant(
        environment=replace(s.environment, noise=noise))
    s = s.with_plant(duration_s=T_SECOND + 80.0)
    log = run_offline(s)
    err = np.abs(log.position - log.reference)
    limit = s.limits.surge_force_max
    missions = s.reference.a, s.reference.b
    for m in missions:
        at_30 = np.searchsorted(log.t, m.t0 + 30.0)
        after = (log.t >= m.t0 + 30.0) & (log.t < m.t0 + m.duration_s)
        assert err[at_30] < 0.05, (m.t0, err[at_30])
        assert np.sqrt(np.mean(err[after] ** 2)) < 0.05, (m.t0, np.sqrt(np.mean(err[after]**2)))
    joining = (log.t >= T_SECOND) & (log.t < T_SECOND + 30.0)
    assert np.max(log.tau_u[joining]) < 0.8 * limit, np.max(log.tau_u[joining])


def test_a_mission_sent_to_a_drifting_boat_joins_without_a_chase():
    # Powered on and left alone, the boat drifts with the current (S3's: 0.3 m/s toward
    # 30°, from behind the path): the mission comes then. It starts with the boat's
    # velocity and never slows below the drift along the path, so the boat need not turn
    # round against the current as it does from rest.
    s = load_scenario("s3_otter_figure8")
    x, y, psi = s.initial_state[:3]
    drift = complex(s.environment.current)
    body = drift * complex(np.cos(psi), -np.sin(psi))
    noise = Noise(position_std=0.02, heading_std=np.radians(0.3), velocity_std=0.03,
                  yaw_rate_std=0.01, seed=13)
    s = s.with_plant(initial_state=(x, y, psi, body.real, body.imag, 0.0),
                     environment=replace(s.environment, noise=noise), duration_s=80.0)
    s = replace(s, reference=_TwoMissions(complex(x, y), drift, psi))
    log = run_offline(s)
    err = np.abs(log.position - log.reference)
    joining = log.t < 30.0
    assert np.max(log.tau_u[joining]) < 0.8 * s.limits.surge_force_max, np.max(log.tau_u)
    assert err[np.searchsorted(log.t, 30.0)] < 0.05
    assert np.max(err[joining]) < 0.5, np.max(err[joining])
