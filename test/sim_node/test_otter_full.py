"""The full Otter plant against Fossen's own otter.py: accelerations at 40 random states
(currents from every direction, propellers ahead and astern) and a 20 s response to
propeller steps, both computed by otter.py itself (bench/otter_reference.py wrote the
values). The frame conversion ENU/FLU <-> NED/FRD is checked by its round trip."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sim_node.otter_full import FullOtter, enu_of_ned, ned_of_enu

REF = json.loads((Path(__file__).parent / "otter_reference.json").read_text())
K_POS, K_NEG = 0.02216 / 2, 0.01289 / 2
N_MAX, N_MIN = math.sqrt(0.5 * 24.4 * 9.81 / K_POS), -math.sqrt(0.5 * 13.6 * 9.81 / K_NEG)


def thrust(n: float) -> float:
    n = min(max(n, N_MIN), N_MAX)  # otter.py saturates the propeller speed first
    return (K_POS if n > 0 else K_NEG) * n * abs(n)


def current(case) -> complex:
    b = math.radians(case["beta_c_deg"])
    return case["V_c"] * complex(math.cos(b), math.sin(b))


@pytest.mark.parametrize("i", range(len(REF["accelerations"])))
def test_accelerations_match_otter_py(i):
    case = REF["accelerations"][i]
    otter = FullOtter()
    n = case["n"]
    got = otter.accelerations(np.array(case["eta"]), np.array(case["nu"]),
                              otter.propeller_wrench(thrust(n[0]), thrust(n[1])),
                              current(case))
    want = np.array(case["nu_dot"])
    assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * (1.0 + np.abs(want).max())), \
        (got - want)


def test_response_to_propeller_steps_matches_otter_py():
    # otter.py's own loop: forward Euler of ν, then of η with the new ν; propellers lag.
    r = REF["response"]
    otter, h = FullOtter(), r["h"]
    cur = current(r)
    eta, nu, n = np.zeros(6), np.zeros(6), np.zeros(2)
    rows = iter(r["rows"])
    row = next(rows)
    for k in range(2001):
        t = k * h
        if math.isclose(t, row["t"]):
            assert np.allclose(eta, row["eta"], atol=1e-7), (t, eta - row["eta"])
            assert np.allclose(nu, row["nu"], atol=1e-8)
            row = next(rows, {"t": math.inf})
        n_cmd = np.array(r["n_cmd"][0] if t < r["switch_s"] else r["n_cmd"][1])
        nu_dot = otter.accelerations(eta, nu, otter.propeller_wrench(thrust(n[0]),
                                                                     thrust(n[1])), cur)
        n_sat = np.clip(n, N_MIN, N_MAX)
        n = n_sat + h * (n_cmd - n_sat) / 0.1
        nu = nu + h * nu_dot
        eta = eta + h * otter.kinematics(eta, nu)
    assert row["t"] == math.inf  # every reference row was compared
    assert abs(r["rows"][-1]["eta"][5]) > 0.5  # the steps turned the boat


@pytest.mark.parametrize("state", [(1.0, -2.0, 0.3, 1.2, -0.1, 0.05),
                                   (-40.0, 7.0, -2.9, 0.0, 0.4, -0.3)])
def test_enu_ned_round_trip(state):
    back = enu_of_ned(*ned_of_enu(*state))
    assert np.allclose(back, state, atol=1e-15)
    eta, nu = ned_of_enu(*state)
    # North is ENU's y; a heading of 0 (east) is 90 deg in NED.
    assert eta[0] == state[1] and math.isclose(eta[5], math.pi / 2 - state[2])


def _full_otter(driver: str = "yaw_first"):
    from heol_usv_ros.model.vessel import vessel_from_dict

    return vessel_from_dict({"model": "otter_fossen_6dof", "payload_kg": 25.0,
                             "driver": driver})


def test_the_scenario_model_picks_the_plant():
    from heol_usv_ros.model.vessel import otter_fossen
    from sim_node.dynamics import VesselSimulator
    from sim_node.otter_full import FullOtterSimulator, make_simulator

    full = make_simulator(_full_otter(), (0.0,) * 6)
    assert isinstance(full, FullOtterSimulator) and full.otter.mp == 25.0
    assert type(make_simulator(otter_fossen(), (0.0,) * 6)) is VesselSimulator


def test_a_bad_driver_is_named():
    from heol_usv_ros.model.vessel import vessel_from_dict
    from heol_usv_ros.validation import ConfigError

    with pytest.raises(ConfigError, match="vessel.driver"):
        vessel_from_dict({"model": "otter_fossen_6dof", "driver": "yaw-first"})


def test_straight_run_top_speed_as_the_reduction_and_the_boat_settles_level():
    # Ahead at full thrust both models reach about 6 knots (surge damping from the top
    # speed); the full one trims (heave and pitch settle, roll stays zero), and its trim
    # lets the payload's weight push it 4 % faster (3.22 against 3.09 m/s).
    from heol_usv_ros.model.vessel import otter_fossen
    from sim_node.otter_full import make_simulator

    v6, v3 = _full_otter(), otter_fossen()
    s6, s3 = make_simulator(v6, (0.0,) * 6), make_simulator(v3, (0.0,) * 6)
    T = v3.thrusters.thrust_max_n
    for _ in range(4000):
        s6.step_thrusters(T, T, 0.01)
        s3.step_thrusters(T, T, 0.01)
    assert s3.state[3] == pytest.approx(6 * 0.5144, rel=1e-6)
    assert s6.state[3] == pytest.approx(s3.state[3], rel=0.06)
    assert abs(s6.state[4]) < 1e-6 and abs(s6.state[5]) < 1e-6  # symmetric: no turn
    eta_dot = s6.otter.kinematics(s6.eta, s6.nu)
    assert abs(s6.eta[3]) < 1e-9 and np.abs(eta_dot[2:5]).max() < 1e-4  # settled, level
    assert 0.0 < s6.eta[2] < 0.2  # floats (a few cm sunk by the payload), not sinking


def test_the_full_otter_turns_otherwise_than_its_reduction():
    # The couplings the controller is not told (CG offset, Munk moment, cross-flow drag):
    # the same differential thrust gives another turn rate; the sign is the same.
    from heol_usv_ros.model.vessel import otter_fossen
    from sim_node.otter_full import make_simulator

    s6, s3 = make_simulator(_full_otter(), (0.0,) * 6), make_simulator(otter_fossen(),
                                                                       (0.0,) * 6)
    for _ in range(2000):
        s6.step_thrusters(40.0, 100.0, 0.01)  # right propeller stronger: bow to port
        s3.step_thrusters(40.0, 100.0, 0.01)
    r6, r3 = s6.state[5], s3.state[5]
    assert r6 > 0.0 and r3 > 0.0
    assert abs(r6 - r3) > 0.05 * r3


def test_plain_driver_gives_the_wrench_ahead_and_a_weaker_one_astern():
    from heol_usv_ros.model.thrusters import allocate, thrust_of_speed, wrench
    from sim_node.dynamics import plain_driver_speeds

    th = _full_otter().thrusters
    n = plain_driver_speeds(120.0, 10.0, th)  # both ahead, feasible: exact
    got = wrench(thrust_of_speed(n[0], th), thrust_of_speed(n[1], th), th)
    assert got == pytest.approx((120.0, 10.0), rel=1e-12)
    n = plain_driver_speeds(-60.0, 0.0, th)  # astern: the k_pos curve inverted, k_neg acts
    assert thrust_of_speed(n[0], th) == pytest.approx(-30.0 * th.k_neg / th.k_pos)
    # Beyond the limits: no yaw priority (the yaw-first allocation keeps all 40 N m).
    n = plain_driver_speeds(230.0, 40.0, th)
    plain = wrench(thrust_of_speed(n[0], th), thrust_of_speed(n[1], th), th)
    assert plain[1] < 0.8 * 40.0
    assert wrench(*allocate(230.0, 40.0, th), th)[1] == pytest.approx(40.0)
    assert plain_driver_speeds(math.nan, 1.0, th) == (0.0, 0.0)


def test_the_simulator_takes_the_wrench_as_a_plain_driver_does():
    from sim_node.dynamics import plain_driver_speeds
    from sim_node.otter_full import make_simulator

    plain = make_simulator(_full_otter("plain"), (0.0,) * 6)
    plain.step(230.0, 40.0, 0.01)
    th = plain.params.thrusters
    n = plain_driver_speeds(230.0, 40.0, th)
    assert plain.thrust_command == pytest.approx(tuple(th.k_pos * x * abs(x) for x in n))
    yaw_first = make_simulator(_full_otter(), (0.0,) * 6)
    yaw_first.step(230.0, 40.0, 0.01)
    assert yaw_first.applied_wrench[1] == pytest.approx(40.0)
    assert plain.applied_wrench[1] < 0.8 * 40.0


@pytest.mark.parametrize("payload", [0.0, 25.0, 45.0])
def test_the_declared_cg_is_the_plants_and_zero_on_the_reduction(payload):
    # The vessel's cg_x_m (what the controller is told by default) is the x of the plant's
    # own r_g, computed there from otter.py's masses; the 3-DOF reduction holds at base_link.
    from heol_usv_ros.model.vessel import vessel_from_dict

    full = vessel_from_dict({"model": "otter_fossen_6dof", "payload_kg": payload})
    assert full.cg_x_m == pytest.approx(FullOtter(payload).r_g[0], rel=1e-12)
    assert vessel_from_dict({"model": "otter_fossen", "payload_kg": payload}).cg_x_m == 0.0
    if payload == 25.0:
        assert full.cg_x_m == pytest.approx((55 * 0.2 + 25 * 0.05) / 80, rel=1e-12)
