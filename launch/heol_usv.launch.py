"""Launch a scenario's graph on a full ROS 2 Jazzy install (what `heol-usv run` does).

    ros2 launch heol_usv_ros heol_usv.launch.py scenario:=s2_otter_circle \
        mode:=lockstep vessels:=1 record:=true bag:=/tmp/s2_bag

The nodes, their namespaces and their parameters on top of the installed
config/<scenario>.params.yaml come from `heol_usv_ros.contract.graph`, the description
`heol-usv run` starts too. With vessels > 1 the stacks run in namespaces usv1..usvN, 60 m
apart. The simulator starts once the recorder has discovered the command publishers (its
"publishers ... discovered" line), and the launch ends when the simulator exits.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit, OnProcessIO
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from heol_usv_ros.contract.controllers import REGISTRY
from heol_usv_ros.contract.graph import simulated_graph
from launch import LaunchDescription

PACKAGE = "heol_usv_ros"


def _has_allocator(params_file: str) -> bool:
    """A twin-thruster scenario's params file has an allocator section (and the simulator
    then takes thrust commands only)."""
    import yaml

    with open(params_file) as f:
        return "/**/allocator" in (yaml.safe_load(f) or {})


def _graph(context):
    def arg(name: str) -> str:
        return LaunchConfiguration(name).perform(context)

    scenario = arg("scenario")
    params = scenario if scenario.endswith(".params.yaml") else os.path.join(
        get_package_share_directory(PACKAGE), "config", f"{scenario}.params.yaml")
    record = arg("record").lower() in ("1", "true", "yes")
    composed = arg("composed").lower() in ("1", "true", "yes")
    specs = simulated_graph(int(arg("vessels")), _has_allocator(params), arg("mode"),
                            arg("guidance"), record=record, bag=arg("bag"),
                            composed=composed)
    nodes = [Node(package=PACKAGE, executable=s.executable, name=s.name,
                  namespace=s.namespace or None,
                  parameters=[params, s.overrides] if s.overrides else [params],
                  output="screen") for s in specs]
    *others, sim = nodes
    actions = [RegisterEventHandler(OnProcessExit(target_action=sim,
                                                  on_exit=[EmitEvent(event=Shutdown())]))]
    if not record:
        return actions + others + [sim]
    recorder = others[0]
    started = []

    def on_output(event):
        # Start the simulator once, when the recorder says it has found the publishers.
        if not started and b"topic(s) discovered" in event.text:
            started.append(True)
            return [sim]
        return None

    actions.append(RegisterEventHandler(OnProcessIO(target_action=recorder,
                                                    on_stdout=on_output,
                                                    on_stderr=on_output)))
    return actions + others


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("scenario", default_value="s2_otter_circle",
                              description="scenario name (the installed "
                              "config/<name>.params.yaml) or a .params.yaml path"),
        DeclareLaunchArgument("mode", default_value="lockstep",
                              description="lockstep or realtime"),
        DeclareLaunchArgument("vessels", default_value="1", description="number of vessels"),
        DeclareLaunchArgument("guidance", default_value="heol",
                              description="the controller: " + ", ".join(REGISTRY)),
        DeclareLaunchArgument("record", default_value="true", description="record a bag"),
        DeclareLaunchArgument("composed", default_value="false",
                              description="guidance, autopilot and allocator of every vessel "
                                          "in one process (the controllers executable)"),
        DeclareLaunchArgument("bag", default_value="", description="bag directory "
                              "('' = heol_<date>_<time>)"),
        OpaqueFunction(function=_graph),
    ])
