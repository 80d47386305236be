"""The ROS graph of a simulated run: which nodes, in which namespaces, with which
parameters on top of the scenario's params file.

One description for the two launchers: `heol-usv run` turns it into command lines
(`--ros-args --params-file F -p key:=value`), the launch file into `launch_ros` Node
actions (`parameters=[F, overrides]`). Start order matters: the recorder first (it must
have discovered every publisher before the simulator starts), the simulator last.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from heol_usv_ros.contract import topics
from heol_usv_ros.contract.controllers import REGISTRY
from heol_usv_ros.contract.fleet import VESSEL_SPACING, fleet_namespaces, vessel_offset


@dataclass(frozen=True)
class NodeSpec:
    """One process: executable, node name, namespace ('' = root) and the parameters that
    override the params file for it."""

    executable: str
    name: str
    namespace: str = ""
    overrides: dict[str, Any] = field(default_factory=dict)

    @property
    def label(self) -> str:
        """`ns/name`, or `name` in the root namespace (log file and process names)."""
        return f"{self.namespace}/{self.name}" if self.namespace else self.name


def simulated_graph(vessels: int = 1, thrusters: bool = False, mode: str = "lockstep",
                    guidance: str = "heol", record: bool = True, bag: str = "",
                    ready_file: str = "", autopilot: dict[str, Any] | None = None,
                    composed: bool = False) -> list[NodeSpec]:
    """The nodes of a simulated run of `vessels` vessels, in start order.

    `thrusters`: the vessel is driven through the allocator (twin-thruster scenarios).
    `autopilot`: parameters over the params file's for the autopilots (default: the
    registry's for the controller: the LOS baseline's heading loop with `los-pid`).
    `composed`: every vessel's guidance, autopilot and allocator in one process (the
    `controllers` executable; HEOL only).
    `bag`: the recorder's output directory ('' = its default name). `ready_file`: the
    recorder creates it once it has discovered the command publishers (for a launcher
    that waits on it; the simulator itself waits for the recorder's subscriptions)."""
    if guidance not in REGISTRY:
        raise ValueError(f"guidance: {guidance!r} is not one of {', '.join(REGISTRY)}")
    names = fleet_namespaces(vessels)
    nodes = []
    if record:
        rec_topics = topics.recorded(names, thrusters)
        # Publishers started before the simulator: the recorder must have found them all.
        early = [t for t in rec_topics
                 if any(k in t for k in ("/cmd/", "/heol/", "/reference/"))
                 or ("/thrusters/" in t and thrusters)]
        nodes.append(NodeSpec("recorder", "recorder", "", {
            "output": bag, "topics": rec_topics, "ready_topics": early,
            "ready_file": ready_file}))
    controller = REGISTRY[guidance]
    exe, node = controller.executable, controller.node
    if autopilot is None:
        autopilot = controller.autopilot_overrides()
    if composed and guidance != "heol":
        raise ValueError(f"composed: the controllers executable runs HEOL, not {guidance}")
    for i, ns in enumerate(names):
        nodes.append(NodeSpec("trajectory", "trajectory", ns, {"offset": vessel_offset(i)}))
        if composed:
            continue
        nodes.append(NodeSpec(exe, node, ns))
        nodes.append(NodeSpec("autopilot", "autopilot", ns, dict(autopilot)))
        if thrusters:
            nodes.append(NodeSpec("allocator", "allocator", ns))
    if composed:
        nodes.append(NodeSpec("controllers", "controllers", "", {
            "vessels": [n or "" for n in names], "allocator": thrusters}))
    # Odometry readers per vessel: guidance and autopilot (in the controllers process they
    # share one), and the recorder's.
    readers = (1 if composed else 2) + (1 if record else 0)
    nodes.append(NodeSpec("sim", "sim", "", {
        "mode": mode, "vessels": names, "vessel_offset": list(VESSEL_SPACING),
        "wait_for_subscribers": readers, "wait_for_recorder": record}))
    return nodes


def ros_arg(value: Any) -> str:
    """A parameter value as `-p key:=VALUE` takes it: YAML, lists in brackets, strings
    quoted (so that 'true' or '' stay strings)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(ros_arg(v) for v in value) + "]"
    return repr(value)
