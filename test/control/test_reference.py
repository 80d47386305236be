"""References: derivatives consistent with positions, closed forms, the waypoint spline."""

import math

import numpy as np
import pytest

from heol_usv_ros.control.reference import (
    Circle,
    FigureEight,
    Line,
    WaypointPath,
    reference_from_dict,
)
from heol_usv_ros.validation import ConfigError


def _check_derivatives(ref, times, tol):
    # Central differences of p and v must match v and a (step 1e-4: error ~1e-8 |p'''|).
    h = 1e-4
    for t in times:
        p0, v0, a0 = ref.sample(t)
        pp, vp, _ = ref.sample(t + h)
        pm, vm, _ = ref.sample(t - h)
        assert abs((pp - pm) / (2 * h) - v0) < tol * (1 + abs(v0))
        assert abs((vp - vm) / (2 * h) - a0) < tol * (1 + abs(a0))


def test_line():
    ref = Line(1 + 2j, 2 + 0j)
    assert ref.sample(3.0) == (7 + 2j, 2 + 0j, 0j)


def test_circle_closed_form():
    ref = Circle(0j, 20.0, 0.1)
    for t in np.linspace(0, 100, 7):
        p, v, a = ref.sample(t)
        assert p == pytest.approx(20 * complex(math.cos(0.1 * t), math.sin(0.1 * t)))
        assert abs(v) == pytest.approx(2.0) and abs(a) == pytest.approx(0.2)
        assert (p.conjugate() * v).real == pytest.approx(0.0, abs=1e-12)  # tangent
    _check_derivatives(ref, np.linspace(0, 60, 13), 1e-6)


def test_figure_eight_size_and_top_speed():
    ref = FigureEight(0j, 60.0, 30.0, 1.5)
    t = np.linspace(0, ref.lap_s, 20001)
    s = [ref.sample(x) for x in t]
    p = np.array([a[0] for a in s])
    speed = np.abs([a[1] for a in s])
    assert p.real.max() - p.real.min() == pytest.approx(60.0, rel=1e-6)
    assert p.imag.max() - p.imag.min() == pytest.approx(30.0, rel=1e-6)
    assert speed.max() == pytest.approx(1.5, rel=1e-6)
    _check_derivatives(ref, np.linspace(0, ref.lap_s, 17), 1e-6)


def test_waypoint_path_passes_through_waypoints_at_constant_speed():
    pts = [0j, 40 + 0j, 40 + 20j, 0 + 20j, 0 + 40j, 40 + 40j]
    ref = WaypointPath(pts, 1.5)
    t = np.linspace(1e-3, ref.duration_s - 1e-3, 4001)
    samples = [ref.sample(x) for x in t]
    speeds = np.abs([s[1] for s in samples])
    np.testing.assert_allclose(speeds, 1.5, rtol=1e-9)
    path = np.array([s[0] for s in samples])
    for wp in pts[1:-1]:
        assert np.min(np.abs(path - wp)) < 0.6 * 1.5 * (t[1] - t[0])  # within one sample
    assert ref.sample(0.0)[0] == pts[0]
    assert abs(ref.sample(ref.duration_s + 5)[0] - pts[-1]) < 1e-9
    _check_derivatives(ref, np.linspace(1, ref.duration_s - 1, 23), 1e-5)


def test_waypoint_path_is_c2_across_knots():
    pts = [0j, 10 + 0j, 10 + 10j, 20 + 10j]
    ref = WaypointPath(pts, 1.0)
    # acceleration has no jump: compare just before and after each knot's arc position
    t = np.linspace(0.5, ref.duration_s - 0.5, 20001)
    acc = np.array([ref.sample(x)[2] for x in t])
    jumps = np.abs(np.diff(acc))
    assert jumps.max() < 50 * np.median(jumps) + 1e-6


@pytest.mark.parametrize("data,key", [
    ({"type": "spiral"}, "reference.type"),
    ({"type": "circle", "radius": -1, "omega": 0.1}, "reference.radius"),
    ({"type": "circle", "radius": 10}, "reference.omega"),
    ({"type": "line", "velocity": [1]}, "reference.velocity"),
    ({"type": "line", "velocity": [1, 0], "speed": 3}, "reference.speed"),
    ({"type": "waypoints", "points": [[0, 0], [1, "a"]], "speed": 1}, "reference.points\\[1\\]"),
    ({"type": "waypoints", "points": [[0, 0], [0, 0]], "speed": 1}, "reference.type"),
])
def test_invalid_references_name_the_key(data, key):
    with pytest.raises(ConfigError, match=f"^{key}"):
        reference_from_dict(data)


def test_sampled_reference_scalar_and_vectorized_are_one_interpolation():
    from heol_usv_ros.control.reference import FigureEight, sample_reference

    ref = sample_reference(FigureEight(0j, 60.0, 30.0, 1.5), 30.0, 0.1)
    t = np.linspace(-1.0, 31.0, 2001)
    scalar = np.array([ref.sample(float(x))[0] for x in t])
    assert np.array_equal(ref.positions(t), scalar)


def test_sampled_reference_is_exact_for_a_quintic():
    from heol_usv_ros.control.reference import SampledReference

    c = [0.3, -1 + 2j, 0.5j, 0.2, -0.05 + 0.01j, 0.003j]  # ζ(t) = Σ c_k t^k

    def pva(t):
        p = sum(ck * t**k for k, ck in enumerate(c))
        v = sum(k * ck * t ** (k - 1) for k, ck in enumerate(c) if k >= 1)
        a = sum(k * (k - 1) * ck * t ** (k - 2) for k, ck in enumerate(c) if k >= 2)
        return p, v, a

    times = [0.0, 0.4, 1.0]
    samples = [pva(t) for t in times]
    ref = SampledReference(0.0, times, *zip(*samples))
    for t in np.linspace(0.0, 1.0, 37):
        for got, want in zip(ref.sample(float(t)), pva(float(t))):
            assert abs(got - want) < 1e-12


def test_waypoint_path_starts_moving_so_its_samples_do_too():
    # At t = 0 the path already moves at its speed: the sampled reference (what the nodes
    # get) must not start from rest, or ζ̈* jumps by ~speed/0.1 s over the first sample.
    from heol_usv_ros.control.reference import WaypointPath, sample_reference

    path = WaypointPath([0j, 10 + 0j, 10 + 10j, 0 + 10j], 1.0)
    p0, v0, _ = path.sample(0.0)
    assert abs(v0) == pytest.approx(1.0, rel=1e-9)
    assert path.sample(-0.01)[1] == 0j  # before the start it stands still
    ref = sample_reference(path, 10.0, 0.1)
    worst_p = worst_a = 0.0
    for t in np.linspace(0.0, 0.2, 41):
        (p, _, a), (pe, _, ae) = ref.sample(float(t)), path.sample(float(t))
        worst_p, worst_a = max(worst_p, abs(p - pe)), max(worst_a, abs(a - ae))
    assert worst_p < 1e-6 and worst_a < 1e-3
