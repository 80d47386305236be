"""NED/FRD -> ENU/FLU: headings, vectors, attitudes, covariances; normalised commands."""

import math

import numpy as np
import pytest

from heol_usv_ros.contract.frames import (
    M_ENU_NED,
    M_FLU_FRD,
    covariance_in,
    enu_of_ned,
    flu_of_frd,
    normalised,
    orientation_enu_flu,
    quaternion_product,
)
from heol_usv_ros.contract.messages import yaw_of_quaternion


def _yaw_q(psi):
    return (0.0, 0.0, math.sin(psi / 2), math.cos(psi / 2))


@pytest.mark.parametrize("psi_ned", [0.0, 0.3, math.pi / 2, -2.0, 3.0])
def test_heading_from_north_clockwise_becomes_from_east_counterclockwise(psi_ned):
    psi_enu = yaw_of_quaternion(*orientation_enu_flu(_yaw_q(psi_ned)))
    assert math.isclose(math.remainder(psi_enu - (math.pi / 2 - psi_ned), 2 * math.pi), 0.0,
                        abs_tol=1e-12)


def test_attitude_maps_body_vectors_consistently():
    # The bow (body x) points the same way in both conventions; so does the keel.
    rng = np.random.default_rng(3)
    q = rng.normal(size=4)
    q = tuple(q / np.linalg.norm(q))

    def rotate(q, v):
        p = quaternion_product(quaternion_product(q, (*v, 0.0)), (-q[0], -q[1], -q[2], q[3]))
        return np.array(p[:3])

    q_enu = orientation_enu_flu(q)
    for v_body_frd in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]):
        world_ned = rotate(q, v_body_frd)
        world_enu = rotate(q_enu, flu_of_frd(*v_body_frd))
        assert np.allclose(world_enu, enu_of_ned(*world_ned), atol=1e-12)


def test_points_and_body_velocities():
    assert enu_of_ned(10.0, 3.0, -1.0) == (3.0, 10.0, 1.0)
    # Turning right (r > 0 about z down) is turning clockwise: r < 0 about z up.
    assert flu_of_frd(1.5, 0.2, 0.1) == (1.5, -0.2, -0.1)


def test_covariances_keep_their_spectrum_and_move_their_axes():
    C = np.diag([1.0, 4.0, 9.0, 0.1, 0.2, 0.3])
    E = covariance_in(C, M_ENU_NED)
    assert np.allclose(np.diag(E), [4.0, 1.0, 9.0, 0.2, 0.1, 0.3])
    A = np.random.default_rng(1).normal(size=(6, 6))
    S = A @ A.T
    for M in (M_ENU_NED, M_FLU_FRD):
        assert np.allclose(np.linalg.eigvalsh(covariance_in(S, M)), np.linalg.eigvalsh(S))
        assert np.allclose(covariance_in(covariance_in(S, M), M), S)


def test_normalised_is_clipped_and_finite():
    assert normalised(100.0, 200.0) == 0.5
    assert normalised(-500.0, 200.0) == -1.0 and normalised(500.0, 200.0) == 1.0
    assert normalised(float("nan"), 1.0) == 0.0
