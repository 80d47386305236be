"""Turns between survey lines: they end on the next line's pose, keep the curvature and
its rate within the limits, stay beyond the lines' ends, and go round the outside of the
lanes (an omega turn) when the lanes are narrower than a quarter turn."""

import math

import numpy as np
import pytest

from heol_usv_ros.mission.curves import Path
from heol_usv_ros.mission.turns import corner_tangent_m, smooth_turn_shape, u_turn

KAPPA, SHARP = 0.3, 0.2


@pytest.mark.parametrize("lane", [10.0, -10.0, 30.0, 6.0, -4.0, 2.0, 1.0])
def test_a_u_turn_lands_on_the_next_line_and_stays_beyond_the_ends(lane):
    segs = u_turn(5 + 1j, 0.0, lane, KAPPA, SHARP)
    end, theta = segs[-1].end()
    assert abs(end - (5 + 1j + 1j * lane)) < 1e-9
    assert math.cos(theta) == pytest.approx(-1.0, abs=1e-12)
    path = Path(segs)
    p, _, k = path.frames(np.linspace(0, path.length, 4001))
    assert np.min(p.real) >= 5.0 - 1e-9  # never back over the lines' ends
    assert np.max(np.abs(k)) <= KAPPA + 1e-12
    for a, b in zip(segs, segs[1:]):
        assert a.k1 == pytest.approx(b.k0)  # continuous curvature
        assert abs(b.k1 - b.k0) / b.length <= SHARP * (1 + 1e-9)
    assert segs[0].k0 == 0.0 and segs[-1].k1 == 0.0  # straight on both lines


def test_narrow_lanes_turn_away_first_wide_ones_do_not():
    def lowest(lane):
        path = Path(u_turn(0j, 0.0, lane, KAPPA, SHARP))
        return float(np.min(path.frames(np.linspace(0, path.length, 2001))[0].imag))

    assert lowest(10.0) >= -1e-9  # within the lanes' strip
    assert lowest(2.0) < -1.0  # the bulb outside the first lane


def test_a_smooth_turn_turns_by_its_angle():
    for angle in (0.3, -1.2, math.pi / 2, 3.0):
        shape = smooth_turn_shape(angle, KAPPA, SHARP)
        turned = sum(length * 0.5 * (k0 + k1) for length, k0, k1 in shape)
        assert turned == pytest.approx(angle, abs=1e-12)


def test_corner_tangent_of_a_circular_corner_is_r_tan_half_angle():
    # With a very sharp clothoid the turn is nearly an arc: t = R tan(Δ/2).
    for angle in (0.5, math.pi / 2, 2.5):
        t = corner_tangent_m(angle, 0.25, 1e6)
        assert t == pytest.approx(4.0 * math.tan(angle / 2), rel=1e-4)
