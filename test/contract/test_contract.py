"""The contract's conversions, fleet layout and topic lists."""

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from heol_usv_ros.contract import topics
from heol_usv_ros.contract.fleet import fleet_namespaces, topic_in, vessel_offset
from heol_usv_ros.contract.messages import (
    odometry_state,
    set_yaw_quaternion,
    stamp_to_ns,
    stamp_to_s,
    thrust_command,
    yaw_of_quaternion,
)


@pytest.mark.parametrize("psi", [0.0, 0.3, -2.0, math.pi, -math.pi + 1e-9, 3.0])
def test_yaw_quaternion_round_trip(psi):
    q = NS()
    set_yaw_quaternion(q, psi)
    assert math.hypot(q.z, q.w) == pytest.approx(1.0, abs=1e-15) and q.x == q.y == 0.0
    back = float(yaw_of_quaternion(q.x, q.y, q.z, q.w))
    assert math.remainder(back - psi, math.tau) == pytest.approx(0.0, abs=1e-12)


def test_yaw_of_quaternion_is_one_definition_for_scalars_and_arrays():
    rng = np.random.default_rng(0)
    q = rng.normal(size=(4, 200))
    q /= np.linalg.norm(q, axis=0)
    vec = yaw_of_quaternion(*q)
    # The same formula: math.atan2 and np.arctan2 agree to an ulp.
    np.testing.assert_allclose(vec, [yaw_of_quaternion(*col) for col in q.T], rtol=0,
                               atol=1e-15)
    # A pure yaw plus a roll about x leaves ZYX yaw unchanged (closed form).
    psi, phi = 0.7, 0.2
    w = math.cos(psi / 2) * math.cos(phi / 2)
    x = math.cos(psi / 2) * math.sin(phi / 2)
    y = math.sin(psi / 2) * math.sin(phi / 2)
    z = math.sin(psi / 2) * math.cos(phi / 2)
    assert float(yaw_of_quaternion(x, y, z, w)) == pytest.approx(psi, abs=1e-12)


def test_odometry_state_reads_pose_in_odom_and_twist_in_base_link():
    q = NS()
    set_yaw_quaternion(q, 1.2)
    msg = NS(pose=NS(pose=NS(position=NS(x=3.0, y=-4.0, z=0.0), orientation=q)),
             twist=NS(twist=NS(linear=NS(x=1.5, y=-0.1, z=0.0), angular=NS(z=0.05))))
    x, y, psi, u, v, r = odometry_state(msg)
    assert (x, y, u, v, r) == (3.0, -4.0, 1.5, -0.1, 0.05)
    assert psi == pytest.approx(1.2, abs=1e-12)


def test_stamps_are_exact_nanoseconds():
    st = NS(sec=110, nanosec=0)
    assert stamp_to_ns(st) == 110_000_000_000 and stamp_to_s(st) == 110.0
    assert stamp_to_s(NS(sec=0, nanosec=300_000_000)) == 0.3


@pytest.mark.parametrize("names, effort, why", [
    (["right", "left"], [1.0, 2.0], "joints ['right', 'left']"),
    (["left"], [1.0], "joints ['left']"),
    (["left", "right"], [1.0], "two finite thrusts"),
    (["left", "right"], [1.0, math.nan], "two finite thrusts"),
    (["left", "right"], [math.inf, 0.0], "two finite thrusts"),
])
def test_a_thrust_command_that_is_not_two_finite_thrusts_is_refused_with_its_reason(
        names, effort, why):
    msg = NS(header=NS(stamp=NS(sec=0, nanosec=0)), name=names, effort=effort)
    got = thrust_command(msg)
    assert isinstance(got, str) and why in got and "\n" not in got


def test_fleet_layout_and_recorded_topics():
    assert fleet_namespaces(1) == [""] and fleet_namespaces(3) == ["usv1", "usv2", "usv3"]
    with pytest.raises(ValueError):
        fleet_namespaces(0)
    assert vessel_offset(0) == [0.0, 0.0] and vessel_offset(2) == [120.0, 0.0]
    assert topic_in("usv1", "odom") == "/usv1/odom" and topic_in("", "odom") == "/odom"
    assert topic_in("usv1", "/clock") == "/clock"
    one = topics.recorded([""], thrusters=False)
    assert "/odom" in one and "/clock" in one and "/thrusters/left/thrust" not in one
    two = topics.recorded(["usv1", "usv2"], thrusters=True)
    assert "/usv2/thrusters/right/thrust" in two and two.count("/diagnostics") == 1
    assert "/usv1/thrusters/command" in two and "/thrusters/command" not in one
    # Every vessel topic of the table, once per vessel, plus the global ones but the
    # recorder's own progress.
    per_vessel = [t for t in topics.ALL if not t.name.startswith("/")]
    assert topics.RECORDED.name not in two
    assert len(two) == 2 * len(per_vessel) + (len(topics.ALL) - len(per_vessel)) - 1
