"""Curves of the mission layer against closed forms: a clothoid against scipy's Fresnel
integrals, an arc against its circle, a quintic join against its end conditions, a chain
against its own derivatives."""

import math

import numpy as np
import pytest
from scipy.special import fresnel

from heol_usv_ros.mission.curves import Path, Segment, chain


def test_a_clothoid_from_zero_curvature_is_fresnel():
    # κ = c s: θ = c s²/2; ζ(s) = √(π/c) (C(s√(c/π)) + i S(s√(c/π))).
    c, length = 0.05, 12.0
    seg = Segment(0j, 0.0, length, 0.0, c * length)
    s = np.linspace(0.0, length, 25)
    S, C = fresnel(s * math.sqrt(c / math.pi))
    expect = math.sqrt(math.pi / c) * (C + 1j * S)
    assert np.max(np.abs(seg.position(s) - expect)) < 1e-13


def test_an_arc_lies_on_its_circle_and_a_straight_on_its_line():
    arc = Segment(1 + 2j, 0.3, 7.0, 0.25, 0.25)
    centre = 1 + 2j + 1j * np.exp(0.3j) / 0.25
    assert np.allclose(np.abs(arc.position(np.linspace(0, 7, 50)) - centre), 4.0, atol=1e-13)
    line = Segment(1j, 0.7, 5.0)
    assert line.end()[0] == pytest.approx(1j + 5.0 * np.exp(0.7j), abs=1e-15)


def test_a_chain_is_continuous_and_its_tangent_is_the_derivative_of_its_position():
    segs = chain(0j, 0.0, [(3.0, 0.0, 0.0), (2.0, 0.0, 0.3), (4.0, 0.3, 0.3), (2.0, 0.3, -0.2),
                           (5.0, -0.2, 0.0)])
    for a, b in zip(segs, segs[1:]):
        pa, ta = a.end()
        assert b.start == pa and b.theta0 == ta
        assert a.k1 == b.k0  # curvature continuous
    path = Path(segs)
    s = np.linspace(0.01, path.length - 0.01, 300)
    h = 1e-5
    p, t, k = path.frames(s)
    dp = (path.frames(s + h)[0] - path.frames(s - h)[0]) / (2 * h)
    assert np.max(np.abs(dp - t)) < 1e-8
    dt = (path.frames(s + h)[1] - path.frames(s - h)[1]) / (2 * h)
    assert np.max(np.abs(dt - 1j * k * t)) < 1e-6  # T' = κ N


def test_kinematics_are_the_travelled_path():
    path = Path(chain(0j, 0.0, [(2.0, 0.0, 0.2), (3.0, 0.2, 0.2)]))
    p, v, a = path.kinematics(3.0, 1.5, 0.1)
    _, t, k = path.frames(np.array([3.0]))
    assert v == pytest.approx(1.5 * t[0]) and a == pytest.approx(0.1 * t[0] + 2.25 * 0.2j * t[0])
