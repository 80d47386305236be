"""gnss_odometry's covariances (issue 38, REP-145): what the receiver and the IMU give, and
where a source gives none (VRX's Vector3Stamped velocity, a fix of unknown covariance) the
declared noise; zero, unknown, where nothing is declared. `heol-usv params --boat --adapter
gnss_odometry` declares the scenario's sensors."""

from __future__ import annotations

import numpy as np
import pytest
from test_frozen_stamps import rclpy_args  # noqa: F401 - the fixture

from heol_usv_ros.contract import parameters
from heol_usv_ros.nodes.gnss_odometry import odometry_covariances
from heol_usv_ros.tools.params_files import scenario_params
from heol_usv_ros.tools.scenario import load_scenario

DECLARED = {"fix_std_m": 0.02, "heading_std_rad": 0.005, "velocity_std_mps": 0.03,
            "yaw_rate_std_rps": 0.01}


def _diag(flat):
    return np.diag(np.reshape(flat, (6, 6)))


def test_a_source_without_covariance_gets_the_declared_noise():
    pose, twist = odometry_covariances(np.zeros((3, 3)), 0.0, np.zeros((2, 2)), 0.0, DECLARED)
    assert _diag(pose)[[0, 1, 5]] == pytest.approx([0.02 ** 2, 0.02 ** 2, 0.005 ** 2])
    assert _diag(twist)[[0, 1, 5]] == pytest.approx([0.03 ** 2, 0.03 ** 2, 0.01 ** 2])
    assert np.count_nonzero(pose) == 3 and np.count_nonzero(twist) == 3


def test_what_the_sources_give_is_kept_and_nothing_declared_stays_unknown():
    pos = np.diag([4e-4, 9e-4, 1e-2])
    vel = np.array([[1e-3, 2e-4], [2e-4, 3e-3]])
    pose, twist = odometry_covariances(pos, 1e-4, vel, 4e-4, DECLARED)
    assert np.reshape(pose, (6, 6))[:3, :3] == pytest.approx(pos)
    assert np.reshape(twist, (6, 6))[:2, :2] == pytest.approx(vel)
    assert _diag(pose)[5] == 1e-4 and _diag(twist)[5] == 4e-4
    undeclared = dict.fromkeys(DECLARED, 0.0)
    pose, twist = odometry_covariances(np.zeros((3, 3)), 0.0, np.zeros((2, 2)), 0.0,
                                       undeclared)
    assert not any(pose) and not any(twist)  # REP-145: 0 is "unknown", never invented


def test_the_published_odometry_carries_the_declared_velocity_noise(rclpy_args):  # noqa: F811
    from heol_usv_ros.nodes.gnss_odometry import GnssOdometryNode

    rclpy_args("velocity_std_mps:=0.05", "fix_std_m:=0.1")
    node = GnssOdometryNode()
    try:
        sent = []
        node.pub.publish = sent.append
        from builtin_interfaces.msg import Time

        node._publish(Time(sec=1), 1.0, 2.0, 0.0, 1.0, 0.0, np.zeros((2, 2)), np.zeros((3, 3)),
                      (0.0, 0.0, 0.0, 1.0), 0.0, 1e-4, 0.0)
        (msg,) = sent
        assert _diag(msg.twist.covariance)[:2] == pytest.approx([0.05 ** 2] * 2)
        assert _diag(msg.pose.covariance)[:2] == pytest.approx([0.1 ** 2] * 2)
        assert _diag(msg.pose.covariance)[5] == 1e-4  # the IMU's own
    finally:
        node.destroy_node()


def test_params_boat_adapter_declares_the_scenarios_sensors():
    params = scenario_params(load_scenario("s5_otter_survey_mission"), "s5", boat=True,
                             adapter="gnss_odometry")
    section = params["/**/gnss_odometry"]["ros__parameters"]
    noise = load_scenario("s5_otter_survey_mission").environment.noise
    assert section["velocity_std_mps"] == 0.03 and section["fix_std_m"] == noise.position_std
    assert section["heading_std_rad"] == noise.heading_std
    assert section["yaw_rate_std_rps"] == noise.yaw_rate_std
    declared = {p.name for p in parameters.GNSS_ODOMETRY} | {"use_sim_time"}
    assert set(section) <= declared  # the node takes every one of them
    assert "/**/ned_odometry" not in params
    ned = scenario_params(load_scenario("s5_otter_survey_mission"), "s5", boat=True,
                          adapter="ned_odometry")["/**/ned_odometry"]["ros__parameters"]
    assert set(ned) <= {p.name for p in parameters.NED_ODOMETRY} | {"use_sim_time"}
