"""`trajectory` node: publishes a time-parametrized reference (latched).

`reference/trajectory` (MultiDOFJointTrajectory: header.stamp = start time, points every
`sample_period_s` with position, velocity, acceleration) and `reference/path` (nav_msgs/Path,
for display). The guidance evaluates it at each odometry stamp. Republished when a
parameter changes.
"""

from __future__ import annotations

from nav_msgs.msg import Path
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from heol_usv_ros.contract import parameters, topics
from heol_usv_ros.control.reference import Offset, reference_from_dict, sample_reference
from heol_usv_ros.nodes.diagnostics import OK, WARN, DiagnosticsPublisher, Status
from heol_usv_ros.nodes.reference_msgs import path_msg, trajectory_msg
from heol_usv_ros.nodes.runtime import NODE_OPTIONS, QOS_LATCHED, declare_all, result, run_node
from heol_usv_ros.validation import ConfigError

PARAMS = parameters.TRAJECTORY


def _pair(values, key: str) -> list[float]:
    v = list(values[key])
    if len(v) != 2:
        raise ConfigError(f"{key}: expected [x, y], got {v}")
    return v


def reference_spec(values: dict) -> dict:
    """The core's reference mapping from the node's parameter values."""
    kind = values["type"]
    if kind == "line":
        return {"type": kind, "start": _pair(values, "start"),
                "velocity": _pair(values, "velocity")}
    if kind == "circle":
        return {"type": kind, "centre": _pair(values, "centre"), "radius": values["radius"],
                "omega": values["omega"], "phase": values["phase"]}
    if kind == "figure8":
        return {"type": kind, "centre": _pair(values, "centre"), "length": values["length"],
                "width": values["width"], "speed": values["speed"]}
    if kind == "waypoints":
        pts = list(values["points"])
        if len(pts) % 2:
            raise ConfigError(f"points: expected an even number of values, got {len(pts)}")
        return {"type": kind, "points": [pts[i:i + 2] for i in range(0, len(pts), 2)],
                "speed": values["speed"]}
    raise ConfigError(f"type: {kind!r} is not one of line, circle, figure8, waypoints")


class TrajectoryNode(Node):
    def __init__(self) -> None:
        super().__init__("trajectory", **NODE_OPTIONS)
        self.values = declare_all(self, PARAMS)
        self.pub_traj = self.create_publisher(MultiDOFJointTrajectory, topics.TRAJECTORY.name,
                                              QOS_LATCHED)
        self.pub_path = self.create_publisher(Path, topics.PATH.name, QOS_LATCHED)
        try:
            self._publish(self.values)
        except ConfigError as exc:
            raise ConfigError(f"{self.get_fully_qualified_name()}: {exc}") from None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.diagnostics = DiagnosticsPublisher(self, self._status)

    def _status(self) -> Status:
        s = self._sampled
        values = {"type": self.values["type"], "points": str(len(s.times)),
                  "t_start_s": f"{s.times[0]:.3f}", "t_end_s": f"{s.t_end:.3f}"}
        now = self.get_clock().now().nanoseconds * 1e-9
        if now > s.t_end:
            return WARN, f"reference ended at t={s.t_end:.1f} s (now {now:.1f} s)", values
        return OK, f"publishing a {self.values['type']} reference", values

    def _build(self, values: dict):
        ref = reference_from_dict(reference_spec(values), prefix="")
        off = _pair(values, "offset")
        if off != [0.0, 0.0]:
            ref = Offset(ref, complex(*off))
        if values["start_now"]:
            t0 = self.get_clock().now().nanoseconds * 1e-9
        else:
            t0 = values["start_time_s"]
        return sample_reference(ref, values["duration_s"], values["sample_period_s"], t0)

    def _publish(self, values: dict) -> None:
        sampled = self._build(values)
        self._sampled = sampled
        frame = values["frame_id"]
        self.pub_traj.publish(trajectory_msg(sampled, frame))
        self.pub_path.publish(path_msg(sampled, frame))
        self.get_logger().info(
            f"published {values['type']} reference: {len(sampled.times)} points, "
            f"t = {sampled.times[0]:.3f} .. {sampled.t_end:.3f} s")

    def _on_set_parameters(self, params):
        values = dict(self.values)
        values.update({p.name: p.value for p in params})
        try:
            self._publish(values)
        except (ConfigError, ValueError, TypeError) as exc:
            return result(False, str(exc))
        self.values = values
        return result(True)


def main(args: list[str] | None = None) -> int:
    return run_node(TrajectoryNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
