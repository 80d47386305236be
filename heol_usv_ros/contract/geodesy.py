"""GNSS fixes and world-frame velocities as the contract's odometry quantities.

Geodetic (WGS-84 latitude, longitude [deg], ellipsoidal altitude [m]) to the local ENU
frame `odom` anchored at a datum: pymap3d's geodetic2enu (no hand-written ellipsoid). A
world-frame (ENU) velocity to the body velocities (u, v) of `base_link`, and the
covariance that goes with it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pymap3d


class Datum(NamedTuple):
    """Origin of the local ENU frame: latitude, longitude [deg], altitude [m] (WGS-84)."""

    lat_deg: float
    lon_deg: float
    alt_m: float


#: [m] Ellipsoidal altitudes a vessel's fix can have (the geoid lies within ±110 m of the
#: ellipsoid; a lake sits below 5 km): beyond them a fix is a receiver's garbage, and an
#: altitude of 1e308 overflows the ENU conversion.
ALTITUDE_RANGE_M = (-1e4, 1e5)


def fix_out_of_range(lat_deg: float, lon_deg: float, alt_m: float = 0.0) -> str | None:
    """Why a WGS-84 latitude / longitude [deg] and altitude [m] is not a position on the
    Earth's surface, or None."""
    if not -90.0 <= lat_deg <= 90.0:
        return f"latitude {lat_deg:g} deg is outside [-90, 90]"
    if not -180.0 <= lon_deg <= 180.0:
        return f"longitude {lon_deg:g} deg is outside [-180, 180]"
    lo, hi = ALTITUDE_RANGE_M
    if not lo <= alt_m <= hi:
        return f"altitude {alt_m:g} m is outside [{lo:g}, {hi:g}]"
    return None


def enu_of_fix(lat_deg: float, lon_deg: float, alt_m: float, datum: Datum
               ) -> tuple[float, float, float]:
    """(east, north, up) [m] of a fix in the ENU frame at `datum`."""
    e, n, u = pymap3d.geodetic2enu(lat_deg, lon_deg, alt_m, *datum)
    return float(e), float(n), float(u)


def fix_of_enu(east: float, north: float, up: float, datum: Datum
               ) -> tuple[float, float, float]:
    """The inverse of `enu_of_fix`: (latitude, longitude [deg], altitude [m])."""
    lat, lon, alt = pymap3d.enu2geodetic(east, north, up, *datum)
    return float(lat), float(lon), float(alt)


def body_velocity(v_east: float, v_north: float, psi: float) -> tuple[float, float]:
    """(u, v) [m/s] in `base_link` of a world (ENU) velocity, for heading ψ [rad]."""
    c, s = math.cos(psi), math.sin(psi)
    return c * v_east + s * v_north, -s * v_east + c * v_north


def rotated_covariance(cov_xy: np.ndarray, angle: float) -> np.ndarray:
    """R(angle) C R(angle)ᵀ for a 2 × 2 covariance (R the planar rotation by `angle`)."""
    c, s = math.cos(angle), math.sin(angle)
    R = np.array([[c, -s], [s, c]])
    return R @ cov_xy @ R.T


def base_of_antenna(east: float, north: float, v_east: float, v_north: float, psi: float,
                    r: float, offset_x: float, offset_y: float
                    ) -> tuple[float, float, float, float]:
    """Position [m] and world velocity [m/s] (ENU) of `base_link` from the antenna's, the
    antenna at (offset_x, offset_y) [m] in `base_link` (x forward, y left), for heading ψ
    [rad] and yaw rate r [rad/s]: p = p_a − R(ψ) d, v = v_a − r k × R(ψ) d (a rigid body
    in the plane; roll and pitch left out)."""
    c, s = math.cos(psi), math.sin(psi)
    dx, dy = c * offset_x - s * offset_y, s * offset_x + c * offset_y  # R(ψ) d, world
    return east - dx, north - dy, v_east + r * dy, v_north - r * dx
