"""Launch a scenario's graph on a full ROS 2 Jazzy install (what `heol-usv run` does).

    ros2 launch heol_usv_ros heol_usv.launch.py scenario:=s2_otter_circle \
        mode:=lockstep vessels:=1 record:=true

The params file is the installed config/<scenario>.params.yaml; with vessels > 1 the stacks
run in namespaces usv1..usvN, 60 m apart. The launch ends when the simulator exits.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from heol_usv_ros.contract import topics
from heol_usv_ros.contract.fleet import VESSEL_SPACING, fleet_namespaces, vessel_offset
from launch import LaunchDescription

PACKAGE = "heol_usv_ros"


def _has_allocator(params_file: str) -> bool:
    """A twin-thruster scenario's params file has an allocator section (and the simulator
    then takes thrust commands only)."""
    import yaml

    with open(params_file) as f:
        return "/**/allocator" in (yaml.safe_load(f) or {})


def _graph(context):
    scenario = LaunchConfiguration("scenario").perform(context)
    mode = LaunchConfiguration("mode").perform(context)
    n = int(LaunchConfiguration("vessels").perform(context))
    record = LaunchConfiguration("record").perform(context).lower() in ("1", "true", "yes")
    params = os.path.join(get_package_share_directory(PACKAGE), "config",
                          f"{scenario}.params.yaml")
    namespaces = fleet_namespaces(n)
    thrusters = _has_allocator(params)
    actions = []
    if record:
        actions.append(Node(package=PACKAGE, executable="recorder", name="recorder",
                            parameters=[params, {"topics": topics.recorded(namespaces,
                                                                           thrusters),
                                                 "output": LaunchConfiguration("bag")}],
                            output="screen"))
    for i, ns in enumerate(namespaces):
        offset = vessel_offset(i)
        actions += [
            Node(package=PACKAGE, executable="trajectory", name="trajectory", namespace=ns,
                 parameters=[params, {"offset": offset}], output="screen"),
            Node(package=PACKAGE, executable="guidance", name="guidance", namespace=ns,
                 parameters=[params], output="screen"),
            Node(package=PACKAGE, executable="autopilot", name="autopilot", namespace=ns,
                 parameters=[params], output="screen"),
        ]
        if thrusters:
            actions.append(Node(package=PACKAGE, executable="allocator", name="allocator",
                                namespace=ns, parameters=[params], output="screen"))
    sim = Node(package=PACKAGE, executable="sim", name="sim", output="screen",
               parameters=[params, {"mode": mode, "vessels": namespaces,
                                    "vessel_offset": list(VESSEL_SPACING)}])
    actions.append(sim)
    actions.append(RegisterEventHandler(OnProcessExit(target_action=sim,
                                                      on_exit=[EmitEvent(event=Shutdown())])))
    return actions


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="s2_otter_circle",
                              description="scenario name (config/<name>.params.yaml)"),
        DeclareLaunchArgument("mode", default_value="lockstep",
                              description="lockstep or realtime"),
        DeclareLaunchArgument("vessels", default_value="1", description="number of vessels"),
        DeclareLaunchArgument("record", default_value="true", description="record a bag"),
        DeclareLaunchArgument("bag", default_value="", description="bag directory "
                              "('' = heol_<date>_<time>)"),
        OpaqueFunction(function=_graph),
    ])
