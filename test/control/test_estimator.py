"""Algebraic estimator: tap identities, exactness, conditioning, closed-form comparison."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from heol_usv_ros.control.estimator import (
    AlgebraicEstimator,
    estimate_naive,
    estimator_taps,
    kernel_w,
    kernel_zeta,
    window_samples,
)


@pytest.mark.parametrize("n", [2, 4, 10, 20, 50])
def test_tap_identities(n):
    h = 0.01
    tz, tw = estimator_taps(n * h, h)
    sigma = np.arange(n + 1) * h
    assert tz.size == n + 1 and tw.size == n
    scale = np.abs(tz).sum()
    assert abs(tz.sum()) < 1e-13 * scale
    assert abs((sigma * tz).sum()) < 1e-13 * scale * n * h
    assert (sigma**2 / 2 * tz).sum() == pytest.approx(1.0, abs=1e-11)
    assert tw.sum() == pytest.approx(1.0, abs=1e-13)
    # Both kernels are symmetric in σ <-> T − σ, so are the taps.
    np.testing.assert_allclose(tz, tz[::-1], rtol=1e-12, atol=1e-12 * scale)
    np.testing.assert_allclose(tw, tw[::-1], rtol=1e-12)


def test_kernel_matches_paper_form():
    T = 0.3
    s = np.linspace(0, T, 17)
    paper = 60 / T**5 * ((T - s) ** 2 - 4 * s * (T - s) + s**2)
    np.testing.assert_allclose(kernel_zeta(s, T), paper, rtol=1e-13, atol=1e-6)
    # Continuous identities: ∫k_ζ = 0, ∫σ k_ζ = 0, ∫σ²/2 k_ζ = 1, ∫k_w = 1.
    assert quad(lambda x: kernel_zeta(x, T), 0, T)[0] == pytest.approx(0, abs=1e-9)
    assert quad(lambda x: x * kernel_zeta(x, T), 0, T)[0] == pytest.approx(0, abs=1e-9)
    assert quad(lambda x: x * x / 2 * kernel_zeta(x, T), 0, T)[0] == pytest.approx(1, rel=1e-12)
    assert quad(lambda x: kernel_w(x, T), 0, T)[0] == pytest.approx(1, rel=1e-12)


def _feed(est, t0, h, steps, zeta_of_t, w_of_t):
    out = []
    for k in range(steps):
        t = t0 + k * h
        est.update(t, zeta_of_t(t))
        out.append(est.F_hat)
        est.push_input(w_of_t(t))
    return out


@pytest.mark.parametrize("offset,tol", [(0.0, 1e-9), (1000.0, 1e-9), (5.0e6, 1e-5)])
def test_exact_on_quadratic_with_constant_F_and_w(offset, tol):
    # ζ̈ = w + F with constant w and F: ζ is quadratic, F̂ must equal F to 1e-9.
    h, T = 0.01, 0.1
    F = complex(0.7, -50.0)
    w = complex(-2.5, 3.0)
    acc = w + F
    zeta = lambda t: complex(offset, -offset) + complex(1.5, -0.2) * t + 0.5 * acc * t * t
    est = AlgebraicEstimator(T, h)
    out = _feed(est, 0.0, h, 40, zeta, lambda t: w)
    assert all(v == 0 for v in out[:10])  # window not full yet
    for v in out[10:]:
        # At UTM northings (5e6 m) the samples themselves carry 1e-9 m of rounding.
        assert abs(v - F) < tol


def test_subtracting_newest_sample_conditions_far_from_origin():
    h, T = 0.01, 0.1
    tz, tw = estimator_taps(T, h)
    sigma = np.arange(11) * h
    z = 1000.0 + 2.0 * sigma + 0.5 * 3.0 * sigma**2
    plain = np.dot(tz, z)
    shifted = np.dot(tz, z - z[-1])
    assert abs(shifted - 3.0) < 1e-10
    assert abs(shifted - 3.0) <= abs(plain - 3.0) + 1e-15


def test_matches_continuous_estimator_on_a_sinusoid():
    # Closed form: the continuous ζ-integral by adaptive quadrature; the taps, at finer and
    # finer steps, converge to it at the order of piecewise-quadratic interpolation (h³).
    T, om, t_end = 0.2, 7.0, 1.0
    zeta = lambda t: math.sin(om * t)
    cont = quad(lambda s: kernel_zeta(s, T) * zeta(t_end - T + s), 0, T,
                epsabs=0, epsrel=1e-11)[0]
    errs = []
    for n in (4, 8, 16, 32):
        h = T / n
        est = AlgebraicEstimator(T, h)
        for k in range(int(round(t_end / h)) + 1):
            est.update(k * h, complex(zeta(k * h)))
            est.push_input(0j)
        errs.append(abs(est.F_hat.real - cont))
    assert errs[-1] < 1e-5 * abs(cont)
    for coarse, fine in zip(errs, errs[1:]):
        assert coarse / fine > 6.0  # third order: ideally 8


def test_naive_loop_gives_the_same_numbers():
    rng = np.random.default_rng(1)
    h, T = 0.01, 0.1
    est = AlgebraicEstimator(T, h)
    zs = rng.normal(size=30) + 1j * rng.normal(size=30)
    ws = rng.normal(size=30) + 1j * rng.normal(size=30)
    for k in range(30):
        est.update(k * h, zs[k])
        if k >= 10:
            ref = estimate_naive(zs[k - 10:k + 1], ws[k - 10:k], T, h)
            assert abs(est.F_hat - ref) < 1e-9 * abs(ref)
        est.push_input(ws[k])


def test_restart_on_gap_and_on_time_going_backwards():
    est = AlgebraicEstimator(0.1, 0.01, gap_policy="restart")
    _feed(est, 0.0, 0.01, 15, lambda t: complex(t * t), lambda t: 0j)
    assert est.full
    ev = est.update(0.14 + 0.02, 0j)  # 2 periods later: > 1.5 T_s
    assert ev is not None and "gap" in ev.reason
    assert est.F_hat == 0 and not est.full and est.restarts == 1
    est.push_input(0j)
    ev = est.update(0.10, 0j)
    assert ev is not None and "backwards" in ev.reason and est.restarts == 2


def test_missing_input_restarts_instead_of_misaligning():
    est = AlgebraicEstimator(0.1, 0.01)
    est.update(0.0, 0j)
    ev = est.update(0.01, 0j)  # no push_input in between
    assert ev is not None and "no input" in ev.reason


def _feed_skipping(est, h, steps, skip, zeta_of_t, w_of_k):
    """Feed samples k = 0..steps-1 except those in `skip`; the input of a skipped sample is
    the one before it (the vessel holds its commands). Returns {k: (F̂, event)}."""
    out = {}
    for k in range(steps):
        if k in skip:
            continue
        ev = est.update(k * h, zeta_of_t(k * h))
        out[k] = (est.F_hat, ev)
        est.push_input(w_of_k(k))
    return out


def test_bridge_fills_one_missed_sample_exactly_on_a_quadratic():
    # ζ̈ = w + F with w held over the missed period: ζ stays quadratic, so the filled
    # window must give F exactly, with no restart.
    h, T, F, w = 0.01, 0.1, complex(0.7, -50.0), complex(-2.5, 3.0)
    zeta = lambda t: complex(3.0, -1.0) + complex(1.5, -0.2) * t + 0.5 * (w + F) * t * t
    est = AlgebraicEstimator(T, h)  # default policy: bridge
    out = _feed_skipping(est, h, 60, {20, 31, 45}, zeta, lambda k: w)
    assert est.restarts == 0 and est.bridged == 3
    for k, (f_hat, ev) in out.items():
        if k >= 10:
            assert ev is None and abs(f_hat - F) < 1e-9, k


def test_bridge_uses_the_held_input_for_the_missed_period():
    # w changes at every sample: the missed period's input is the previous one (held).
    h, T, F = 0.01, 0.1, complex(0.3, 0.4)
    ws = {k: complex(math.sin(k), math.cos(3 * k)) for k in range(40)}
    held = dict(ws)
    held[21] = ws[20]  # sample 21 is lost: the vessel keeps w_20 until t_22
    # Exact trajectory under piecewise-constant inputs (ζ is piecewise quadratic).
    z, v, zs = 0j, 0j, {}
    for k in range(40):
        zs[k] = z
        a = held[k] + F
        z, v = z + v * h + 0.5 * a * h * h, v + a * h
    est = AlgebraicEstimator(T, h)
    est_ref = AlgebraicEstimator(T, h)
    out = _feed_skipping(est, h, 40, {21}, lambda t: zs[round(t / h)], lambda k: ws[k])
    ref = _feed_skipping(est_ref, h, 40, set(), lambda t: zs[round(t / h)], lambda k: held[k])
    # Only the filled ζ differs from the complete run (interpolated, not measured: the
    # input jumps by ~1 m/s² at every sample, so ζ is not one quadratic over three periods).
    # While it is in the window F̂ is off by a few % of |F| (a restart would lose all of it);
    # once it has left, F̂ is the complete run's.
    assert est.bridged == 1 and est.restarts == 0
    for k in range(22, 32):
        assert abs(out[k][0] - ref[k][0]) < 0.05 * abs(F), k
    for k in range(32, 40):
        assert abs(out[k][0] - ref[k][0]) < 1e-12, k


def test_hold_keeps_the_last_full_window_estimate_while_refilling():
    h, T, F, w = 0.01, 0.1, complex(0.0, -50.0), 0j
    zeta = lambda t: 0.5 * (w + F) * t * t
    for policy, expect in (("hold", F), ("bridge", F), ("restart", 0j)):
        est = AlgebraicEstimator(T, h, gap_policy=policy)
        out = _feed_skipping(est, h, 50, {20, 21}, zeta, lambda k: w)  # gap of 3 periods
        assert out[22][1] is not None and "gap" in out[22][1].reason  # reported
        for k in range(22, 32):  # refilling: N + 1 samples from k = 22
            assert abs(out[k][0] - expect) < 1e-9, (policy, k)
        assert abs(out[32][0] - F) < 1e-9  # full again: a fresh estimate


@pytest.mark.parametrize("policy", ["hold", "bridge"])
def test_nothing_is_held_across_a_long_gap_time_going_back_or_reset(policy):
    h, T, F = 0.01, 0.1, complex(1.0, 2.0)
    zeta = lambda t: 0.5 * F * t * t
    est = AlgebraicEstimator(T, h, gap_policy=policy)
    _feed_skipping(est, h, 20, set(), zeta, lambda k: 0j)
    assert abs(est.F_hat - F) < 1e-9
    est.update(0.19 + 0.2, zeta(0.39))  # 0.2 s gap > window: stale estimate
    assert est.F_hat == 0 and not est.live
    est = AlgebraicEstimator(T, h, gap_policy=policy)
    _feed_skipping(est, h, 20, set(), zeta, lambda k: 0j)
    est.update(0.05, zeta(0.05))  # time went back (a restarted simulator)
    assert est.F_hat == 0 and not est.live
    est = AlgebraicEstimator(T, h, gap_policy=policy)
    _feed_skipping(est, h, 20, set(), zeta, lambda k: 0j)
    est.reset()
    assert est.F_hat == 0 and not est.live


def test_unknown_gap_policy_is_refused():
    with pytest.raises(ValueError, match="gap_policy"):
        AlgebraicEstimator(0.1, 0.01, gap_policy="ignore")


@pytest.mark.parametrize("window,period,msg", [
    (0.05, 0.01, "even"), (0.01, 0.01, "even"), (0.105, 0.01, "whole number"),
    (0.1, 0.0, "positive"), (-1.0, 0.01, "positive"), (float("nan"), 0.01, "positive"),
])
def test_invalid_windows_are_rejected(window, period, msg):
    with pytest.raises(ValueError, match=msg):
        window_samples(window, period)
