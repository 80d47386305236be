"""SROS2 for the boat's graph (issue 36): `ros2 run heol_usv_ros sros2_policy` writes one
enclave per node allowing exactly what the node creates (read off the ROS graph, not a table kept by
hand), in sros2's policy format 0.2.0; boat.launch.py keystore:=DIR puts each node in its
enclave with security enforced. Security is compiled out of the wheels' Fast DDS: the
policy and the launch are checked here, a secured graph only on a full install."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

from test_launch_registry import RecordedNode, _boat_nodes  # noqa: F401

from heol_usv_ros.contract.enclaves import enclave


def _policy(ros_env, *args: str) -> ET.Element:
    out = subprocess.run([sys.executable, "-m", "heol_usv_ros.nodes.sros2_policy",
                          *args], capture_output=True, text=True, timeout=120, env=ros_env)
    assert out.returncode == 0, out.stderr
    return ET.fromstring(out.stdout.split("\n", 1)[1])


def _allowed(root: ET.Element, node: str) -> dict[str, set[str]]:
    (e,) = [e for e in root.iter("enclave") if e.get("path") == enclave(node)]
    (profile,) = e.iter("profile")
    got: dict[str, set[str]] = {}
    for block in profile:
        (rule, value), = block.attrib.items()
        assert value == "ALLOW"
        got.setdefault(rule, set()).update(x.text for x in block)
    return got


def test_each_node_is_allowed_what_it_uses_and_no_more(ros_env):
    root = _policy(ros_env, "--namespace", "usv1")
    # sros2's schema (policy.xsd 0.2.0): policy > enclaves > enclave[path] > profiles >
    # profile[ns, node] > topics[publish|subscribe] / services[reply|request] /
    # actions[execute|call] > topic / service / action.
    assert root.tag == "policy" and root.get("version") == "0.2.0"
    (enclaves,) = list(root)
    assert enclaves.tag == "enclaves"
    names = set()
    for e in enclaves:
        assert e.tag == "enclave" and e.get("path").startswith("/heol_usv/")
        (profiles,) = list(e)
        (profile,) = list(profiles)
        assert profile.get("ns") == "/usv1"
        names.add(profile.get("node"))
        for block in profile:
            assert block.tag in ("topics", "services", "actions")
            item = block.tag[:-1]
            assert set(block.attrib) <= {"publish", "subscribe", "reply", "request", "execute",
                                         "call"} and len(block.attrib) == 1
            assert all(x.tag == item and x.text.startswith("/") for x in block)
    assert names == {"guidance", "autopilot", "trajectory", "allocator", "gnss_odometry",
                     "ned_odometry", "recorder", "viewer", "vessel_status"}
    g = _allowed(root, "guidance")
    assert {"/usv1/cmd/surge_force", "/usv1/cmd/heading", "/rosout"} <= g["publish"]
    assert {"/usv1/odom", "/usv1/reference/trajectory", "/usv1/estop"} <= g["subscribe"]
    assert "/usv1/guidance/arm" in g["reply"]
    assert not any("thrusters" in t for t in g["publish"])  # least privilege
    a = _allowed(root, "allocator")
    assert {"/usv1/manual/wrench", "/usv1/joy"} <= a["subscribe"]
    assert "/usv1/thrusters/left/thrust" in a["publish"] and "/usv1/allocator/manual" in \
        a["reply"]
    assert "/tf_static" in _allowed(root, "gnss_odometry")["publish"]


def test_a_controller_and_the_nodes_left_out_as_the_launch_starts_them(ros_env):
    root = _policy(ros_env, "--guidance", "los-pid", "--without", "recorder", "viewer",
                   "ned_odometry", "gnss_odometry", "allocator", "vessel_status")
    nodes = {p.get("node") for p in root.iter("profile")}
    assert nodes == {"los_guidance", "autopilot", "trajectory"}
    assert {p.get("ns") for p in root.iter("profile")} == {"/"}


def test_the_boat_launch_puts_each_node_in_its_enclave(tmp_path):
    plain = _boat_nodes()
    assert all("--enclave" not in n.kwargs["ros_arguments"] for n in plain.values())
    secured = _boat_nodes(keystore=str(tmp_path))
    for name, n in secured.items():
        args = n.kwargs["ros_arguments"]
        assert args[args.index("--enclave") + 1] == enclave(name)
        env = n.kwargs["additional_env"]
        assert env == {"ROS_SECURITY_KEYSTORE": str(tmp_path), "ROS_SECURITY_ENABLE": "true",
                       "ROS_SECURITY_STRATEGY": "Enforce"}
