"""The simulator ends a run whose plant diverges with one line naming the vessel, instead
of a traceback (found with six S2 vessels in realtime: no declared limits, late commands,
ψ became infinite in the RK4)."""

from __future__ import annotations

import pytest


def test_a_diverging_plant_stops_the_run_with_its_reason(ros_env):
    import rclpy

    from sim_node.node import PlantDiverged, SimNode

    rclpy.init(args=["--ros-args", "-p", "scenario:=s2_otter_circle"])
    try:
        node = SimNode()
        vessel = node.vessels[0]
        # A finite but absurd command, fresh at every step (S2 declares no limits).
        with pytest.raises(PlantDiverged, match="not finite at t=.*declare the vessel's"):
            for k in range(1, 2000):
                ns = round(vessel.sim.t * 1e9)
                vessel.surge = (ns, 1e150)
                vessel.yaw = (ns, 1e150)
                node._advance_all(k * 0.01)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
