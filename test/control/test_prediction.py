"""Heading predictor over a known latency: exact against an ODE solver, and what it buys
the heading loop."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from heol_usv_ros.control.actuators import FirstOrderLag
from heol_usv_ros.control.autopilot import AutopilotParams, HeadingAutopilot
from heol_usv_ros.control.prediction import HeadingPredictor


def test_lag_integrals_match_quadrature():
    tau, d, x0, w = 0.1, 0.07, 0.3, -1.2
    lag = FirstOrderLag(tau, 0.01)
    lag.state = x0
    first, second = lag.integrals(w, d)

    def x(s):
        return w + (x0 - w) * math.exp(-s / tau)

    assert first.real == pytest.approx(quad(x, 0.0, d, epsabs=0)[0], rel=1e-12)
    assert second.real == pytest.approx(quad(lambda s: (d - s) * x(s), 0.0, d, epsabs=0)[0],
                                        rel=1e-10)
    assert lag.state.real == pytest.approx(w + (x0 - w) * math.exp(-d / tau), rel=1e-14)


@pytest.mark.parametrize("lag_s", [0.0, 0.1])
def test_prediction_is_exact_without_damping(lag_s):
    # ṙ = Γ_d, Γ_d the command through the lag; commands computed from the sample stamped
    # t_k act from t_k + L. Uneven stamps: the prediction uses the actual times.
    L, rng = 0.137, np.random.default_rng(4)
    stamps = np.cumsum(rng.uniform(0.005, 0.015, 200))
    commands = rng.normal(0.0, 1.0, stamps.size)
    acts = stamps + L

    def rhs(t, s):
        k = np.searchsorted(acts, t, side="right") - 1
        G = commands[k] if k >= 0 else 0.0
        psi, r, g = s
        dg = (G - g) / lag_s if lag_s > 0 else 0.0
        return [r, g if lag_s > 0 else G, dg]

    bounds = np.concatenate([[0.0], acts, [acts[-1] + 1.0]])
    state, truth = [0.2, -0.1, 0.0], {}
    for a, b in zip(bounds[:-1], bounds[1:]):
        sol = solve_ivp(rhs, (a, b), state, rtol=1e-12, atol=1e-13, dense_output=True)
        for t in np.concatenate([stamps, acts]):
            if a <= t <= b:
                truth[float(t)] = sol.sol(t)[:2]
        state = sol.y[:, -1]
    pred = HeadingPredictor(L, lag_s)
    worst = 0.0
    for k, t in enumerate(stamps):
        psi, r = truth[float(t)]
        psi_p, r_p = pred.predict(float(t), psi, r)
        if k > 30:
            worst = max(worst, abs(psi_p - truth[float(acts[k])][0]),
                        abs(r_p - truth[float(acts[k])][1]))
        pred.applied(float(acts[k]), float(commands[k]))
    assert worst < 1e-9


def test_no_latency_is_the_identity():
    pred = HeadingPredictor(0.0, 0.1)
    pred.applied(0.0, 5.0)
    assert pred.predict(0.01, 0.3, 0.2) == (0.3, 0.2)


def heading_loop_error(latency_s: float, declared_s: float) -> float:
    """Largest |ψ − ψ*| over the last 5 s of a PD heading loop (double pole at −3) with
    odometry `latency_s` old, propellers lagging 0.1 s, step of 0.5 rad at t = 0."""
    h, T, lag_s = 0.001, 0.01, 0.1
    ap = HeadingAutopilot(AutopilotParams(k_psi=9.0, k_r=6.0, odom_latency_s=declared_s,
                                          actuator_lag_s=lag_s))
    delay = round(latency_s / h)
    history = [(0.0, 0.0)] * (delay + 1)
    psi = r = g = 0.0
    G_cmd, pending, errors = 0.0, [], []
    for k in range(int(20.0 / h)):
        t = k * h
        history.append((psi, r))
        if k % round(T / h) == 0 and k * h >= latency_s:
            psi_m, r_m = history[-1 - delay]
            pending.append((t, ap.step(t - latency_s, psi_m, r_m, 0.5)))
        while pending and pending[0][0] <= t:
            G_cmd = pending.pop(0)[1]
        g += h * (G_cmd - g) / lag_s
        r += h * g
        psi += h * r
        if t > 15.0:
            errors.append(abs(psi - 0.5))
        if not math.isfinite(psi) or abs(psi) > 1e3:
            return math.inf
    return max(errors)


def test_declared_latency_keeps_the_heading_loop_stable():
    # 0.3 s of latency undeclared: the double pole at −3 loop oscillates and grows; the
    # prediction makes it the loop without latency again.
    assert heading_loop_error(0.3, 0.0) > 0.1
    assert heading_loop_error(0.3, 0.3) < 1e-3


def test_the_history_stays_bounded_on_a_long_run():
    # 100 Hz for six minutes of stamps: what is kept is the latency's worth, not the run.
    for latency in (0.0, 0.2):
        ap = HeadingAutopilot(AutopilotParams(k_psi=9.0, k_r=6.0, odom_latency_s=latency))
        for k in range(360_000 // 10):
            ap.step(k * 0.01, 0.0, 0.0, 0.1)
        assert len(ap._predictor._segments) <= 25


@pytest.mark.parametrize("law", ["pd", "heol"])
def test_guidance_predicts_the_position_over_the_latency_exactly(law):
    # ζ̈ = w_d + F, w_d the flat input through the 0.1 s lag, acting from stamp + L, uneven
    # stamps. The guidance's e is ζ*(t + L) − ζ(t + L) as predicted; against solve_ivp.
    # pd: F = 0 (it has no F̂); heol (velocity estimator): F constant, F̂ exact once live.
    from heol_usv_ros.control.controller import make_guidance

    L, lag_s, rng = 0.137, 0.1, np.random.default_rng(7)
    F = 0j if law == "pd" else 0.3 - 0.2j
    stamps = np.cumsum(rng.uniform(0.005, 0.015, 300))
    g = make_guidance(law, odom_latency_s=L, actuator_lag_s=lag_s, estimator="velocity",
                      window_s=0.2, Kp=1.0, Kd=2.0)

    def ref(t):
        return complex(2.0 * t, math.sin(t)), complex(2.0, math.cos(t)), complex(0, -math.sin(t))

    acts, commands = [], []

    def rhs(t, s):
        k = np.searchsorted(acts, t, side="right") - 1
        w = commands[k] if k >= 0 else 0j
        wx, wy = s[4:]
        return [s[2], s[3], wx + F.real, wy + F.imag, (w.real - wx) / lag_s,
                (w.imag - wy) / lag_s]

    state, t0, predicted, truth_at = np.array([0.1, -0.2, 1.0, 0.3, 0.0, 0.0]), 0.0, {}, {}
    for t in stamps:
        sol = solve_ivp(rhs, (t0, t), state, rtol=1e-12, atol=1e-13, dense_output=True)
        for ta in [a for a in acts if t0 <= a <= t]:
            truth_at[ta] = complex(*sol.sol(ta)[:2])
        state, t0 = sol.y[:, -1], float(t)
        x, y, vx, vy = state[:4]
        p_ref, v_ref, a_ref = ref(t + L)
        cmd = g.step(float(t), x, y, 0.0, vx, vy, p_ref, v_ref, a_ref, 0.0)
        predicted[float(t + L)] = p_ref - cmd.error
        acts.append(float(t + L))
        commands.append(cmd.w)
    worst = max(abs(predicted[ta] - truth_at[ta]) for ta in truth_at if ta > stamps[60])
    assert len(truth_at) > 200
    assert worst < 1e-9
