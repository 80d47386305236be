"""Both launch files take their controllers from the registry (contract/controllers.py):
`boat.launch.py guidance:=los-pid` once started the LOS guidance beside HEOL's heading
loop, since it listed the controllers itself and forgot `los_heading_loop`."""

from __future__ import annotations

import importlib.util
import sys

import pytest
from conftest import REPO
from test_launch import RUNNER, pytestmark  # noqa: F401 - skipped where launch is absent

from heol_usv_ros.contract.controllers import REGISTRY, los_heading_loop
from heol_usv_ros.contract.graph import simulated_graph


class RecordedNode:
    """Stands in for launch_ros' Node: what the launch file asked for."""

    def __init__(self, **kwargs):
        self.kwargs = kwargs
        self.name = kwargs["name"]
        self.overrides = {k: v for p in kwargs["parameters"] if isinstance(p, dict)
                          for k, v in p.items()}


def _boat_launch():
    """launch/boat.launch.py as a module, its launch_ros Node recorded instead."""
    sys.path.insert(0, str(RUNNER.parent))  # where ros2-launch finds launch, launch_ros
    try:
        spec = importlib.util.spec_from_file_location("boat_launch", REPO / "launch" /
                                                      "boat.launch.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.pop(0)
    mod.Node = RecordedNode
    return mod


def _boat_nodes(**args: str) -> dict[str, RecordedNode]:
    mod = _boat_launch()  # first: it puts the real launch in sys.modules (not ./launch)
    from launch.actions import DeclareLaunchArgument

    from launch import LaunchContext

    context = LaunchContext()
    for entity in mod.generate_launch_description().entities:
        if isinstance(entity, DeclareLaunchArgument):
            default = "".join(s.perform(context) for s in entity.default_value)
            context.launch_configurations[entity.name] = default
    context.launch_configurations.update(args)
    context.launch_configurations["params_file"] = str(REPO / "config" /
                                                       "boat_otter.params.yaml")
    return {n.kwargs["name"]: n for n in mod._nodes(context) if isinstance(n, RecordedNode)}


@pytest.mark.parametrize("name", list(REGISTRY))
def test_boat_launch_starts_each_controller_as_the_simulated_graph_does(name):
    nodes = _boat_nodes(guidance=name)
    entry = REGISTRY[name]
    assert nodes[entry.node].kwargs["executable"] == entry.executable
    sim = {n.name: n for n in simulated_graph(guidance=name, record=False)}
    # The autopilot's overrides: the same as the simulated graph's, the LOS heading loop
    # for los-pid (and only there).
    ap = {k: v for k, v in nodes["autopilot"].overrides.items()
          if k not in ("use_sim_time", "autostart")}
    assert ap == sim["autopilot"].overrides
    assert (ap == los_heading_loop()) == (name == "los-pid") and (ap == {}) != (name == "los-pid")


def test_an_unknown_controller_is_refused_naming_the_choices():
    with pytest.raises(RuntimeError, match="is not one of heol, flatness-pid, los-pid"):
        _boat_nodes(guidance="pid-los")


def test_the_drivers_topic_names_reach_every_node_as_remappings():
    # A VRX WAM-V's thrust topics and a MAVROS odometry: every node reads and writes them.
    nodes = _boat_nodes(odom_topic="/mavros/local_position/odom",
                        left_thrust_topic="/wamv/thrusters/left/thrust",
                        right_thrust_topic="/wamv/thrusters/right/thrust")
    want = [("odom", "/mavros/local_position/odom"),
            ("thrusters/left/thrust", "/wamv/thrusters/left/thrust"),
            ("thrusters/right/thrust", "/wamv/thrusters/right/thrust")]
    assert "allocator" in nodes
    for node in nodes.values():
        assert node.kwargs["remappings"] == want, node.kwargs["name"]
    assert all(n.kwargs["remappings"] == [] for n in _boat_nodes().values())  # by default


def test_an_adapters_inputs_are_its_parameters_and_checked_against_the_adapter():
    nodes = _boat_nodes(adapter="gnss_odometry", fix_topic="/wamv/sensors/gps/gps/fix",
                        imu_topic="/wamv/sensors/imu/imu/data",
                        velocity_topic="/wamv/sensors/gps/gps/fix_velocity")
    assert {k: v for k, v in nodes["gnss_odometry"].overrides.items()
            if k.endswith("_topic")} == {"fix_topic": "/wamv/sensors/gps/gps/fix",
                                         "imu_topic": "/wamv/sensors/imu/imu/data",
                                         "velocity_topic": "/wamv/sensors/gps/gps/fix_velocity"}
    assert _boat_nodes(adapter="ned_odometry", input_topic="/d/ned")[
        "ned_odometry"].overrides["input_topic"] == "/d/ned"
    with pytest.raises(RuntimeError, match="fix_topic: an input of gnss_odometry"):
        _boat_nodes(adapter="ned_odometry", fix_topic="/gps/fix")
    with pytest.raises(RuntimeError, match="odom_topic: the adapter publishes odom"):
        _boat_nodes(adapter="gnss_odometry", odom_topic="/driver/odom")


def test_the_views_start_under_the_vessels_namespace(tmp_path, monkeypatch):
    # foxglove:=true starts foxglove_view on the port asked; rviz:=true the viewer it shows
    # and rviz2 with the config for the namespace, or one ERROR line where rviz2 is absent
    # (the PyPI wheels: here).
    import os

    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setenv("AMENT_PREFIX_PATH", os.pathsep.join(
        [str(REPO / "install" / "heol_usv_ros"), sys.prefix]))
    nodes = _boat_nodes(namespace="usv1", foxglove="true", foxglove_port="9001")
    assert nodes["foxglove_view"].overrides["port"] == 9001
    assert nodes["foxglove_view"].kwargs["namespace"] == "usv1"
    assert "viewer" not in nodes
    nodes = _boat_nodes(namespace="usv1", rviz="true")
    assert "viewer" in nodes and "foxglove_view" not in nodes
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        get_package_share_directory("rviz2")
    except PackageNotFoundError:
        assert "rviz2" not in nodes  # said in one ERROR line, the rest started
    else:
        config = (tmp_path / ".ros" / "heol_usv_ros" / "usv1.rviz").read_text()
        assert "/usv1/viewer/markers" in config
        assert nodes["rviz2"].kwargs["arguments"][-1].endswith("usv1.rviz")


def test_every_registry_executable_has_its_guidance_and_entry_point():
    # The controller names are written once (the registry); the guidance module and the
    # package's entry points follow its executables.
    from heol_usv_ros.nodes.guidance import BY_EXECUTABLE

    assert set(BY_EXECUTABLE) == {c.executable for c in REGISTRY.values()}
    setup = (REPO / "setup.py").read_text()
    for c in REGISTRY.values():
        assert f'"{c.executable} = heol_usv_ros.nodes.guidance:main' in setup
        assert BY_EXECUTABLE[c.executable].name == c.node
