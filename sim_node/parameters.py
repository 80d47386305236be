"""The `sim` node's parameter declarations (ROS-free: doc/parameters.md is made from them)."""

from __future__ import annotations

from heol_usv_ros.contract.fleet import VESSEL_SPACING
from heol_usv_ros.contract.messages import CMD_LEAD
from heol_usv_ros.declare import Param

PARAMS = (
    Param("scenario", "s2_otter_circle", "scenario YAML (path or name under config/): vessel, "
          "limits, environment, initial state", read_only=True),
    Param("mode", "lockstep", "lockstep (wait for the commands of each step) or realtime "
          "(wall clock, commands held)", read_only=True),
    Param("period_s", 0.0, "integration and odometry period [s] (0: the scenario's)",
          0.0, 10.0, read_only=True),
    Param("duration_s", 0.0, "simulated time before the node exits [s] (0: the scenario's, "
          "< 0: forever)", -1.0, 1e9, read_only=True),
    Param("vessels", [""], "vessel namespaces relative to the node ([''] = the node's own)",
          read_only=True),
    Param("vessel_offset", list(VESSEL_SPACING), "start offset [dx, dy] [m] between vessel i "
          "and i+1",
          read_only=True),
    Param("reply_timeout_s", 2.0, "lockstep: wall time to wait for the commands of a step [s]",
          0.001, 60.0),
    Param("cmd_timeout_s", 0.5, "commands older than this (simulated time) are zeroed [s]",
          0.01, 60.0),
    CMD_LEAD,
    Param("wait_for_subscribers", 2, "odometry subscribers per vessel to wait for before the "
          "first step (0: start at once)", 0, 100, read_only=True),
    Param("wait_for_recorder", False, "also wait for a subscriber on every other topic of "
          "the simulator (ground truth, disturbance, /clock) before the first step",
          read_only=True),
    Param("recorder_lag_s", 2.0, "lockstep, with a recorder that reports its progress "
          "(/recorder/recorded_until): hold simulated time while the bag is more than this "
          "behind it [s, simulated]; in either mode, the last step is waited for (up to "
          "recorder_timeout_s) before exiting",
          0.01, 1e3, read_only=True),
    Param("recorder_timeout_s", 30.0, "wall time to wait for a recorder that is behind [s]; "
          "then a WARN and the run goes on without waiting for it again", 0.1, 3600.0,
          read_only=True),
    Param("command_input", "wrench", "wrench (cmd/surge_force + cmd/yaw_moment; a thruster "
          "vessel allocates them itself) or thrusters (thrusters/command from the "
          "allocator: both thrusts, stamped with the odometry they answer)", read_only=True),
    Param("frame_id", "odom", "world frame", read_only=True),
    Param("child_frame_id", "base_link", "body frame, before the vessel's prefix (its "
          "namespace: usv1/base_link for /usv1, as /tf names it)", read_only=True),
)
