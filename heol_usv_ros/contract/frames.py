"""NED / FRD (marine convention) to ENU / FLU (REP-103), and normalised wrenches.

World: NED (x north, y east, z down) -> ENU (x east, y north, z up): swap x and y, negate
z. Body: FRD (x forward, y right, z down) -> FLU (x forward, y left, z up): negate y and z.
So the yaw from north clockwise ψ_NED becomes ψ_ENU = π/2 − ψ_NED, the body velocities
(u, v, r)_FRD become (u, −v, −r), and a yaw moment (about z down) changes sign.
"""

from __future__ import annotations

import math

import numpy as np

#: Rotations as quaternions (x, y, z, w): ENU from NED (a rotation by π about the axis
#: (1, 1, 0)/√2), and FRD from FLU (π about x); each is its own inverse.
_H = math.sqrt(0.5)
Q_ENU_NED = (_H, _H, 0.0, 0.0)
Q_FRD_FLU = (1.0, 0.0, 0.0, 0.0)


def quaternion_product(a, b):
    """a ⊗ b for quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def enu_of_ned(x: float, y: float, z: float) -> tuple[float, float, float]:
    """A point or vector given in NED, in ENU."""
    return y, x, -z


def flu_of_frd(x: float, y: float, z: float) -> tuple[float, float, float]:
    """A body vector given in FRD, in FLU."""
    return x, -y, -z


def orientation_enu_flu(q_ned_frd):
    """The attitude of FLU in ENU from that of FRD in NED (quaternions x, y, z, w)."""
    return quaternion_product(quaternion_product(Q_ENU_NED, q_ned_frd), Q_FRD_FLU)


#: Axis maps: world NED -> ENU and body FRD -> FLU (3 × 3, each its own inverse).
M_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
M_FLU_FRD = np.diag([1.0, -1.0, -1.0])


def covariance_in(cov6, M: np.ndarray) -> np.ndarray:
    """A 6 × 6 covariance of (x, y, z, rx, ry, rz) with both halves mapped by M:
    B C Bᵀ, B = diag(M, M). (A rotation vector maps like a vector under a proper rotation;
    NED -> ENU is one, FRD -> FLU too.)"""
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = M
    return B @ np.reshape(np.asarray(cov6, dtype=float), (6, 6)) @ B.T


def normalised(value: float, limit: float) -> float:
    """value / limit clipped to [−1, 1] (0 for a non-finite value)."""
    if not math.isfinite(value):
        return 0.0
    return max(-1.0, min(1.0, value / limit))
