"""ROS-free helpers on message fields (rclpy and rosbags messages alike): stamps, yaw."""

from __future__ import annotations

import math
from typing import Any


def stamp_to_ns(stamp: Any) -> int:
    """builtin_interfaces/Time (or Duration) as integer nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def stamp_to_s(stamp: Any) -> float:
    """Seconds, correctly rounded from the nanoseconds (110 s stays 110.0)."""
    return (stamp.sec * 1_000_000_000 + stamp.nanosec) / 1e9


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Yaw [rad] of a quaternion (ZYX convention), in (−π, π]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
