"""A GNSS receiver slower than the odometry, as `gnss_odometry` (`publish_on: imu`) carries
it: position and velocity are measured once per fix, heading and yaw rate at every sample
(the IMU). Between fixes the position moves along the chord at the fix's velocity and the
velocity turns with the boat by the integrated measured yaw rate, so a controller sees
what that adapter would hand it. Planar complex world frame [m], [m/s].
"""

from __future__ import annotations

import cmath
import math


class CarriedFix:
    """The last fix, carried to each sample's time."""

    def __init__(self, fix_period_s: float):
        self.fix_period_s = fix_period_s
        self._fix: int | None = None  # index of the last fix
        self._t_fix = 0.0
        self._p = 0j  # measured position [m] and world velocity [m/s] at the fix
        self._v = 0j
        self._turn = 0.0  # ∫ r_measured dt since the fix [rad]
        self._t_last = 0.0
        self._r_last = 0.0

    def sample(self, t: float, position: complex, velocity: complex,
               r_measured: float) -> tuple[complex, complex]:
        """The position [m] and world velocity [m/s] reported at t [s]: `position` and
        `velocity` (already noisy) are what the receiver measures if a fix falls due."""
        k = math.floor(t / self.fix_period_s + 1e-9)
        if k != self._fix:
            self._fix, self._t_fix, self._p, self._v, self._turn = k, t, position, velocity, 0.0
        else:
            self._turn += 0.5 * (self._r_last + r_measured) * (t - self._t_last)
        self._t_last, self._r_last = t, r_measured
        dt, turn = t - self._t_fix, self._turn
        return (self._p + self._v * dt * cmath.exp(0.5j * turn),
                self._v * cmath.exp(1j * turn))
