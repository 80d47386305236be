"""The velocity estimator (ν = 1, SPEC §8): exact for constant F on any grid, with the input
the actuators deliver (lag, latency), and its noise as SPEC §8 states."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from heol_usv_ros.control.velocity_estimator import (
    VelocityEstimator,
    auto_window,
    velocity_noise_of_window,
)


class _Plant:
    """d/dt ζ̇ = w_f + F integrated exactly: w piecewise constant from each segment's
    start, w_f its first-order lag (time constant lag_s)."""

    def __init__(self, F, lag_s):
        self.F, self.lag_s = F, lag_s
        self.v, self.wf, self.w, self.t = 0.3 - 0.1j, 0j, 0j, 0.0
        self.pending = []

    def _step(self, d):
        if d <= 0.0:
            return
        w, F = self.w, self.F
        if self.lag_s > 0.0:
            decay = math.exp(-d / self.lag_s)
            self.v += (w + F) * d + (self.wf - w) * self.lag_s * (1.0 - decay)
            self.wf = w + (self.wf - w) * decay
        else:
            self.v += (w + F) * d
        self.t += d

    def advance(self, t_to):
        while self.pending and self.pending[0][0] <= t_to:
            start, w = self.pending.pop(0)
            self._step(start - self.t)
            self.w = w
        self._step(t_to - self.t)


def _run(times, F, w_of, lag_s=0.0, latency_s=0.0, window_s=0.3):
    """The estimator after samples of the exact plant at `times`, commands acting from
    each stamp plus `latency_s`."""
    est = VelocityEstimator(window_s, 0.01, lag_s)
    plant = _Plant(F, lag_s)
    plant.t = times[0]
    for k, t in enumerate(times):
        plant.advance(t)
        est.update(t, plant.v)
        w = w_of(k)
        est.apply(t + latency_s, w)
        plant.pending.append((t + latency_s, w))
    return est


@pytest.mark.parametrize("lag_s,latency_s", [(0.0, 0.0), (0.1, 0.0), (0.0, 0.1), (0.1, 0.2)])
def test_exact_for_constant_F_on_an_uneven_grid(lag_s, latency_s):
    rng = np.random.default_rng(4)
    times = np.cumsum(0.01 + rng.uniform(-0.005, 0.005, 300))
    times[120:] += 0.03  # a 30 ms stall
    times = np.delete(times, [200, 201])  # two lost ones
    F = 0.4 - 0.25j
    est = _run(list(times), F, lambda k: complex(math.sin(0.3 * k), 0.5 * math.cos(0.1 * k)),
               lag_s, latency_s)
    assert est.live and abs(est.F_hat - F) < 1e-9


def test_matches_the_continuous_kernel_of_spec_8_on_a_fine_grid():
    # F̂ = 6/T³ ∫ (2σ − T) ζ̇ dσ − 6/T³ ∫ σ(T − σ) w dσ with ζ̇, w smooth (w acting on a
    # double integrator with a time-varying disturbance): the discrete slope converges to it.
    T, h = 0.5, 0.001
    w = lambda s: 0.3 * math.sin(2.0 * s)  # noqa: E731
    F = lambda s: 0.2 + 0.1 * s * s  # noqa: E731
    v = lambda s: quad(lambda x: w(x) + F(x), 0.0, s)[0]  # noqa: E731
    t_end = 2.0
    cont = 6 / T**3 * quad(lambda sg: (2 * sg - T) * v(t_end - T + sg), 0, T)[0] \
        - 6 / T**3 * quad(lambda sg: sg * (T - sg) * w(t_end - T + sg), 0, T)[0]
    est = VelocityEstimator(T, h)
    n = round(t_end / h)
    for k in range(n + 1):
        t = k * h
        est.update(t, complex(v(t)))
        est.apply(t, complex(0.5 * (w(t) + w(t + h))))  # the mean over the interval
    assert est.F_hat.real == pytest.approx(cont, abs=2e-4)


def test_noise_follows_spec_8_and_the_automatic_window():
    rng = np.random.default_rng(0)
    T, h, sigma = 0.3, 0.01, 0.03
    est = VelocityEstimator(T, h)
    out = []
    for k in range(6000):
        t = k * h
        est.update(t, complex(*rng.normal(0.0, sigma, 2)))
        est.apply(t, 0j)
        if est.live and k % 31 == 0:  # samples far enough apart to be nearly independent
            out.append(est.F_hat.real)
    predicted = velocity_noise_of_window(T, h, sigma)
    assert np.std(out) == pytest.approx(predicted, rel=0.15)
    # The automatic window is the shortest one meeting the target, on the period grid.
    Ta = auto_window(h, sigma, predicted)
    assert Ta == pytest.approx(T, abs=h) and round(Ta / h) % 2 == 0
    assert velocity_noise_of_window(Ta, h, sigma) <= predicted * (1 + 1e-9)
    assert auto_window(h, 0.0, 0.01) == pytest.approx(0.1)  # no noise: the shortest
    assert auto_window(h, 10.0, 0.01) == pytest.approx(2.0)  # capped


def test_a_velocity_held_between_fixes_counts_once_per_fix():
    # gnss_odometry with publish_on: imu carries a 10 Hz receiver's velocity over five 50 Hz
    # samples: the window holds T / 0.1 independent values, not T / 0.02. The noise formula
    # with velocity_period_s bounds what the estimator gives (it is the continuous-limit
    # slope noise, a little above the staircase's), √5 above the per-sample formula.
    T, h, T_v, sigma = 0.76, 0.02, 0.1, 0.03
    rng = np.random.default_rng(3)
    est = VelocityEstimator(T, h)
    out, hold = [], round(T_v / h)
    for k in range(40000):
        if k % hold == 0:
            z = complex(*rng.normal(0.0, sigma, 2))
        est.update(k * h, z)
        est.apply(k * h, 0j)
        if est.live and k % 97 == 0:
            out.append(est.F_hat.real)
    held = velocity_noise_of_window(T, h, sigma, T_v)
    assert held == pytest.approx(velocity_noise_of_window(T, h, sigma) * 5 ** 0.5)
    assert 0.75 * held < np.std(out) < 1.02 * held
    # The automatic window for that receiver meets the target on the control grid, and a
    # velocity period shorter than the control period is the control period.
    Ta = auto_window(h, sigma, 0.05, velocity_period_s=T_v)
    assert Ta == pytest.approx(0.76) and round(Ta / h) % 2 == 0
    assert velocity_noise_of_window(Ta, h, sigma, T_v) <= 0.05
    assert auto_window(h, sigma, 0.05, velocity_period_s=0.001) == auto_window(h, sigma, 0.05)


def test_gaps_restart_only_beyond_the_window_and_time_going_back_restarts():
    est = VelocityEstimator(0.2, 0.01)
    for k in range(40):
        est.update(k * 0.01, complex(k * 0.01))
        est.apply(k * 0.01, 0j)
    assert est.live and est.F_hat == pytest.approx(1.0)
    est.update(0.39 + 0.1, 0.49 + 0j)  # a 0.1 s gap, shorter than the window
    assert est.restarts == 0 and est.live
    assert est.update(0.49 + 0.3, 0.79 + 0j) is not None  # longer than the window
    assert est.restarts == 1 and not est.live
    assert est.update(0.5, 0j) is not None and est.restarts == 2


def test_live_through_stamp_jitter_of_half_a_period():
    # Samples k·T ± T/2: consecutive ones from 0 to 2T apart. The window keeps the newest
    # sample at or before t − T, so it always spans T and F̂ never drops out.
    rng = np.random.default_rng(1)
    times = [k * 0.01 + (0.005 * (2 * rng.random() - 1) if k else 0.0) for k in range(3000)]
    F = 0.5 - 0.3j
    est = _run(times, F, lambda k: complex(math.sin(0.3 * k), math.cos(0.1 * k)))
    assert est.live and abs(est.F_hat - F) < 1e-9
    # ... at every sample after the first window, not only the last one.
    est = VelocityEstimator(0.3, 0.01)
    v, t_prev, w, worst = 0j, 0.0, 0j, 0.0
    for k, t in enumerate(times):
        v += (w + F) * (t - t_prev)
        t_prev = t
        est.update(t, v)
        w = complex(math.sin(0.3 * k), math.cos(0.1 * k))
        est.apply(t, w)
        if t > 0.32:
            assert est.live
            worst = max(worst, abs(est.F_hat - F))
    assert worst < 1e-9


def test_the_guidance_hands_the_velocity_period_to_its_law():
    from heol_usv_ros.control.guidance import FlatnessGuidance, GuidanceParams
    from heol_usv_ros.control.laws import IpdParams, make_law
    from heol_usv_ros.validation import ConfigError

    def window(**sensors) -> float:
        params = GuidanceParams(period_s=0.02, velocity_std=0.03, **sensors)
        law = make_law("heol", IpdParams(estimator="velocity", window_s=0.0, fhat_std=0.05),
                       0.02)
        return FlatnessGuidance(params, law).law.window_s

    assert window() == pytest.approx(auto_window(0.02, 0.03, 0.05))
    assert window(velocity_period_s=0.1) == pytest.approx(0.76)
    g = FlatnessGuidance(GuidanceParams(period_s=0.02, velocity_std=0.03),
                         make_law("heol", IpdParams(estimator="velocity", window_s=0.0,
                                                    fhat_std=0.05), 0.02))
    g.set_params(GuidanceParams(period_s=0.02, velocity_std=0.03, velocity_period_s=0.1))
    assert g.law.window_s == pytest.approx(0.76)  # a new receiver: the window follows
    for bad in (-0.1, math.inf, math.nan):
        with pytest.raises(ConfigError, match="velocity_period_s"):
            GuidanceParams(velocity_period_s=bad).validated()
