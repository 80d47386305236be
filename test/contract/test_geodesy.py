"""GNSS conversions: round trips, a metre on the ground, frames and covariances."""

import math

import numpy as np
import pytest

from heol_usv_ros.contract.geodesy import (
    Datum,
    body_velocity,
    enu_of_fix,
    fix_of_enu,
    fix_out_of_range,
    rotated_covariance,
)

DATUM = Datum(-33.7228, 150.6740, 12.0)


@pytest.mark.parametrize("enu", [(0.0, 0.0, 0.0), (370.0, -310.5, 2.0), (-5e3, 2e4, -1.0)])
def test_round_trip_enu_fix_enu(enu):
    back = enu_of_fix(*fix_of_enu(*enu, DATUM), DATUM)
    assert np.allclose(back, enu, atol=1e-6)


def test_datum_is_the_origin_and_north_is_y():
    assert np.allclose(enu_of_fix(*DATUM, DATUM), 0.0, atol=1e-9)
    # One arc-second of latitude north of the datum: about 30.8 m north, no east.
    e, n, _ = enu_of_fix(DATUM.lat_deg + 1 / 3600, DATUM.lon_deg, DATUM.alt_m, DATUM)
    assert abs(e) < 1e-6 and 30.7 < n < 30.9


def test_body_velocity_inverts_the_world_rotation():
    psi, u, v = 0.7, 1.2, -0.3
    ve, vn = u * math.cos(psi) - v * math.sin(psi), u * math.sin(psi) + v * math.cos(psi)
    assert np.allclose(body_velocity(ve, vn, psi), (u, v), atol=1e-15)


def test_rotated_covariance_keeps_its_eigenvalues():
    C = np.array([[4.0, 1.0], [1.0, 2.0]])
    R = rotated_covariance(C, 1.1)
    assert np.allclose(np.linalg.eigvalsh(R), np.linalg.eigvalsh(C))
    assert np.allclose(rotated_covariance(R, -1.1), C)
    # A variance along world x seen from a vessel heading north lies along body −y.
    assert np.allclose(rotated_covariance(np.diag([1.0, 0.0]), -math.pi / 2), np.diag([0, 1.0]),
                       atol=1e-15)


@pytest.mark.parametrize("lat, lon, alt, why", [
    (123.0, 0.0, 0.0, "latitude 123"), (-90.5, 0.0, 0.0, "latitude -90.5"),
    (0.0, 180.01, 0.0, "longitude 180.01"), (0.0, -181.0, 0.0, "longitude -181"),
    # Found by the property test: an altitude of 1.8e308 overflowed the ENU conversion
    # and gnss_odometry published a non-finite odometry.
    (0.0, -1.0, 1.7976931348623157e308, "altitude 1.79769e+308 m"),
    (0.0, 0.0, -2e4, "altitude -20000 m")])
def test_a_fix_off_the_earth_is_named(lat, lon, alt, why):
    assert why in fix_out_of_range(lat, lon, alt)


@pytest.mark.parametrize("lat, lon", [(90.0, 180.0), (-90.0, -180.0), DATUM[:2]])
def test_limit_latitudes_and_longitudes_are_fixes(lat, lon):
    assert fix_out_of_range(lat, lon) is None
    assert fix_out_of_range(lat, lon, -1e4) is None and fix_out_of_range(lat, lon, 1e5) is None
