"""`controllers` executable: guidance, autopilot and allocator of one or several vessels in
one process, on one executor (a Raspberry-Pi-class board runs a fleet where six processes
per vessel would not fit).

    ros2 run heol_usv_ros controllers --ros-args --params-file F.params.yaml \
        -p vessels:="['usv1', 'usv2']" -p allocator:=true

`vessels`: the namespaces of the vessels (empty: one vessel in the process's namespace,
`-r __ns:=/usv1`); `allocator`: start each vessel's allocator (twin-thruster vessels). The
nodes are the separate executables' own (same names, topics, parameters, lifecycle), so a
params file written for those applies as is. What one of them publishes for another reaches
it in-process, and each vessel's odometry is read once (`in_process.share`); everything is
still published on DDS.
"""

from __future__ import annotations

from rclpy.node import Node

from heol_usv_ros.contract import parameters
from heol_usv_ros.nodes.allocator import AllocatorNode
from heol_usv_ros.nodes.autopilot import AutopilotNode
from heol_usv_ros.nodes.guidance import HEOL, GuidanceNode
from heol_usv_ros.nodes.in_process import share
from heol_usv_ros.nodes.runtime import NODE_OPTIONS, declare_all, run_nodes


def controller_nodes() -> list[Node]:
    """The container (it holds `vessels` and `allocator`), then each vessel's nodes."""
    container = Node("controllers", **NODE_OPTIONS)
    values = declare_all(container, parameters.CONTROLLERS)
    names = [n.strip("/") for n in values["vessels"] if n.strip("/")] or [None]
    nodes: list[Node] = [container]
    for ns in names:
        nodes.append(GuidanceNode(HEOL, namespace=ns))
        nodes.append(AutopilotNode(namespace=ns))
        if values["allocator"]:
            nodes.append(AllocatorNode(namespace=ns, message_info=False))
    replaced = share(nodes)
    container.get_logger().info(
        f"{len(nodes) - 1} nodes for {len(names)} vessel(s) in one process: "
        + ", ".join(n.get_fully_qualified_name() for n in nodes[1:])
        + f"; {sum(replaced.values())} subscription(s) served in-process")
    return nodes


def main(args: list[str] | None = None) -> int:
    return run_nodes(controller_nodes, args)


if __name__ == "__main__":
    raise SystemExit(main())
