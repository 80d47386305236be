"""The SROS2 access-control policy of a boat's graph (issue 36): `ros2 run heol_usv_ros
sros2_policy --namespace usv1 --out policy.xml` builds the boat's nodes in this process (as
boat.launch.py starts them, from a params file), reads every topic, service and action
each one publishes, subscribes, serves or calls off the ROS graph, and writes one enclave
per node (`/heol_usv/<node>`) allowing exactly those, in sros2's policy format 0.2.0.

On a full ROS 2 install with security compiled in (the PyPI wheels' Fast DDS has it out):

    ros2 security generate_artifacts -k ~/heol_keystore -p policy.xml
    ros2 launch heol_usv_ros boat.launch.py namespace:=usv1 keystore:=~/heol_keystore

The policy names what the nodes create, not what a driver remaps them to: generate it with
the topic names the boat uses (or edit them), and for every node the launch starts.
"""

from __future__ import annotations

import shutil
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from heol_usv_ros.contract.enclaves import enclave

#: what boat.launch.py can start, the controller by its registry name
BOAT_NODES = ("controller", "autopilot", "trajectory", "allocator", "gnss_odometry",
              "ned_odometry", "recorder", "viewer", "vessel_status")


#: The node class of each kind but the controller, as "module:class" under nodes/.
_CLASSES = {"autopilot": "autopilot:AutopilotNode", "trajectory": "trajectory:TrajectoryNode",
            "allocator": "allocator:AllocatorNode",
            "gnss_odometry": "gnss_odometry:GnssOdometryNode",
            "ned_odometry": "ned_odometry:NedOdometryNode",
            "recorder": "recorder:RecorderNode",  # its bag in the scratch folder
            "viewer": "viewer:ViewerNode", "vessel_status": "vessel_status:VesselStatusNode"}


def _make(kind: str, controller: str):
    """The node of `kind` (the controller: the registry's executable's), built here."""
    import importlib

    from heol_usv_ros.contract.controllers import REGISTRY
    from heol_usv_ros.nodes import guidance as g

    if kind == "controller":
        return g.GuidanceNode(g.BY_EXECUTABLE[REGISTRY[controller].executable])
    module, cls = _CLASSES[kind].split(":")
    return getattr(importlib.import_module(f"heol_usv_ros.nodes.{module}"), cls)()


def _endpoints(node) -> dict[str, set[str]]:
    """What the graph shows of one node: topics it publishes / subscribes, services it
    serves / calls (an action's hidden topics and services folded into the action)."""
    name, ns = node.get_name(), node.get_namespace()
    got = {"publish": set(), "subscribe": set(), "reply": set(), "request": set(),
           "execute": set(), "call": set()}
    for key, query in (("publish", node.get_publisher_names_and_types_by_node),
                       ("subscribe", node.get_subscriber_names_and_types_by_node),
                       ("reply", node.get_service_names_and_types_by_node),
                       ("request", node.get_client_names_and_types_by_node)):
        for topic, _types in query(name, ns):
            if "/_action/" in topic:
                action = topic.split("/_action/")[0]
                got["execute" if key in ("reply", "publish") else "call"].add(action)
            else:
                got[key].add(topic)
    return got


def graph_endpoints(namespace: str, params_file: Path, controller: str = "heol",
                    nodes: tuple[str, ...] = BOAT_NODES) -> dict[str, dict[str, set[str]]]:
    """{node name: endpoints} of the boat's nodes built here, in `namespace`."""
    import rclpy

    scratch = Path(tempfile.mkdtemp(prefix="heol_sros2_"))
    ns = "/" + namespace.strip("/") if namespace.strip("/") else "/"
    bag = scratch / "recorder.params.yaml"
    bag.write_text(f"/**/recorder:\n  ros__parameters:\n    output: {scratch / 'bag'}\n")
    args = ["--ros-args", "--params-file", str(params_file), "--params-file", str(bag),
            "-r", f"__ns:={ns}", "-p", "use_sim_time:=false"]
    rclpy.init(args=args)
    built = []
    try:
        for kind in nodes:
            built.append(_make(kind, controller))
        # The graph shows this process's own entities after its discovery round.
        seen: dict[str, dict[str, set[str]]] = {}
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            now = {n.get_name(): _endpoints(n) for n in built}
            if now == seen and all(v["publish"] for v in now.values()):
                break
            seen = now
            time.sleep(0.3)
        return seen
    finally:
        from heol_usv_ros.nodes.recorder import RecorderNode

        for n in built:
            if isinstance(n, RecorderNode):
                n.close()  # its scratch bag
            n.destroy_node()
        rclpy.try_shutdown()
        shutil.rmtree(scratch, ignore_errors=True)


def policy_xml(endpoints: dict[str, dict[str, set[str]]], namespace: str) -> str:
    """sros2's policy 0.2.0: one enclave per node, one profile allowing what it uses."""
    ns = "/" + namespace.strip("/") if namespace.strip("/") else "/"
    root = ET.Element("policy", version="0.2.0")
    enclaves = ET.SubElement(root, "enclaves")
    groups = (("topics", "topic", ("publish", "subscribe")),
              ("services", "service", ("reply", "request")),
              ("actions", "action", ("execute", "call")))
    for name in sorted(endpoints):
        e = ET.SubElement(enclaves, "enclave", path=enclave(name))
        profile = ET.SubElement(ET.SubElement(e, "profiles"), "profile", ns=ns, node=name)
        for tag, item, rules in groups:
            for rule in rules:
                names = sorted(endpoints[name][rule])
                if names:
                    block = ET.SubElement(profile, tag, {rule: "ALLOW"})
                    for n in names:
                        ET.SubElement(block, item).text = n
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def main(args: list[str] | None = None) -> int:
    """`sros2_policy`: the policy on standard output or in --out; one line and exit 2 on a
    bad argument."""
    import argparse
    import sys

    from heol_usv_ros.config_files import config_dir, writable_file
    from heol_usv_ros.contract.controllers import REGISTRY
    from heol_usv_ros.validation import ConfigError

    parser = argparse.ArgumentParser(
        prog="sros2_policy", description="the SROS2 access-control policy of a boat's "
        "graph: one enclave per node, what each one uses (doc/safety.md)")
    parser.add_argument("--namespace", default="", help="the vessel's namespace (usv1)")
    parser.add_argument("--params-file", help="the boat's params file (default the "
                        "installed config/boat_otter.params.yaml)")
    parser.add_argument("--guidance", default="heol", choices=list(REGISTRY),
                        help="the controller boat.launch.py runs")
    parser.add_argument("--without", nargs="*", default=[],
                        choices=("allocator", "gnss_odometry", "ned_odometry", "recorder",
                                 "viewer", "vessel_status"),
                        help="nodes the launch does not start")
    parser.add_argument("--out", help="write to this file instead of standard output")
    a = parser.parse_args(args)
    try:
        params = Path(a.params_file) if a.params_file else \
            config_dir() / "boat_otter.params.yaml"
        if not params.is_file():
            raise ConfigError(f"--params-file: {params} does not exist")
        nodes = tuple(n for n in BOAT_NODES if n not in a.without)
        text = policy_xml(graph_endpoints(a.namespace, params, a.guidance, nodes),
                          a.namespace)
        if a.out:
            writable_file(Path(a.out)).write_text(text)
            print(f"wrote {a.out}: {len(nodes)} enclaves")
        else:
            sys.stdout.write(text)
    except ConfigError as exc:
        print(f"sros2_policy: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
