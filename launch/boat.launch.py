"""Bring up HEOL on the vessel itself: no simulator, the wall clock, every node disarmed.

    ros2 launch heol_usv_ros boat.launch.py params_file:=/path/my_boat.params.yaml \
        namespace:=usv1 adapter:=gnss_odometry record:=true

Starts guidance (or a baseline), autopilot, the trajectory publisher and, as asked, the
allocator (twin propellers: when the params file has an allocator section), an odometry
adapter (gnss_odometry, ned_odometry), the recorder, the viewer and the views (`rviz:=true`,
`foxglove:=true`: ws://127.0.0.1:8765 in Foxglove). The vessel's driver is
yours: it publishes `odom` (or what the adapter takes) and applies `cmd/surge_force` and
`cmd/yaw_moment` (or the thrusts). Write the params file with `heol-usv params SCENARIO
--boat` and your boat's numbers; the installed `config/boat_otter.params.yaml` is S3's
Otter. The nodes start disarmed (lifecycle `inactive`, zero commands; `unconfigured` with
`autostart:=false`, for a lifecycle manager to configure and activate): arm them with
`ros2 service call /guidance/arm std_srvs/srv/SetBool "{data: true}"` (and the autopilot's),
or activate them through the lifecycle (a manager sends `change_state` by id or label).
Ctrl-C stops every process; the recorder closes its bag. A node that dies is reported in
one ERROR line naming what stops; `respawn:=true` starts it again after 2 s, disarmed
(never the trajectory publisher: doc/safety.md).

The driver's topic names, where they are not the package's (each empty by default: the
package's names, relative to `namespace`):

    # a VRX WAM-V (thrusts on its own topics, GNSS + IMU through gnss_odometry)
    ros2 launch heol_usv_ros boat.launch.py params_file:=wamv.params.yaml adapter:=gnss_odometry \
        fix_topic:=/wamv/sensors/gps/gps/fix imu_topic:=/wamv/sensors/imu/imu/data \
        velocity_topic:=/wamv/sensors/gps/gps/fix_velocity \
        left_thrust_topic:=/wamv/thrusters/left/thrust \
        right_thrust_topic:=/wamv/thrusters/right/thrust
    # a MAVROS boat: its local_position/odom is ENU, in frame `map` by default (set the
    # nodes' frame_id: map in the params file); your bridge applies cmd/surge_force and
    # cmd/yaw_moment through the flight controller
    ros2 launch heol_usv_ros boat.launch.py params_file:=boat.params.yaml \
        odom_topic:=/mavros/local_position/odom
    # a driver with NED odometry (ned_odometry turns it into the package's odom)
    ros2 launch heol_usv_ros boat.launch.py adapter:=ned_odometry input_topic:=/driver/odom_ned
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from heol_usv_ros.contract.controllers import REGISTRY
from heol_usv_ros.contract.enclaves import enclave, security_env
from launch import LaunchDescription

PACKAGE = "heol_usv_ros"
ADAPTERS = ("none", "gnss_odometry", "ned_odometry")
#: launch argument -> the topic it renames in every node (remapping; '' keeps it)
REMAPS = {"odom_topic": "odom", "left_thrust_topic": "thrusters/left/thrust",
          "right_thrust_topic": "thrusters/right/thrust"}
#: launch argument -> (adapter, its parameter naming an input topic)
ADAPTER_TOPICS = {"fix_topic": ("gnss_odometry", "fix_topic"),
                  "imu_topic": ("gnss_odometry", "imu_topic"),
                  "velocity_topic": ("gnss_odometry", "velocity_topic"),
                  "input_topic": ("ned_odometry", "input_topic")}


#: what stops when a node dies, for launch's one-line report (issue 35: a node that dies is
#: seen); the guidance names the controller's node
STOPS = {
    "guidance": "the surge force and psi* stop: the autopilot holds the last psi* and goes "
                "ERROR, the driver must zero the surge force it no longer gets",
    "autopilot": "the yaw moment stops: the guidance goes ERROR, the driver must zero the "
                 "yaw moment it no longer gets",
    "trajectory": "missions and the reference stop: the guidance follows the last reference "
                  "to its end, holds its last point and goes ERROR; never respawned (a new "
                  "one starts its params file's reference, not the mission): restart it and "
                  "send the mission again",
    "allocator": "the propellers' thrusts stop: the driver must zero them",
    "gnss_odometry": "odometry stops: every node goes stale and zeroes its commands",
    "ned_odometry": "odometry stops: every node goes stale and zeroes its commands",
    "recorder": "recording stops (what is written is kept)",
    "viewer": "markers and /tf stop",
    "foxglove_view": "the Foxglove view stops (the boat is not affected)",
    "vessel_status": "the vessel's summary status stops (each node's stays)",
}
#: seconds before a respawn (respawn:=true): long enough for its DDS entities to leave
RESPAWN_DELAY_S = 2.0


def _died(event, context, respawned: set[str]):
    """A node that exits while launch is not shutting down: one ERROR line on what stops
    (launch's own line gives its pid, code and command); `respawned`: the node names
    launch starts again."""
    if context.is_shutdown:
        return None
    from launch.logging import get_logger

    name = getattr(event.action, "node_name", event.action.name).rsplit("/", 1)[-1]
    kind = "guidance" if name.endswith("guidance") else name
    again = f" (respawned in {RESPAWN_DELAY_S:g} s)" if name in respawned else ""
    get_logger("boat.launch").error(
        f"{name} exited with code {event.returncode}{again}: "
        f"{STOPS.get(kind, 'its topics stop')}")
    return None


def _rviz(namespace: str) -> list:
    """rviz2 with the shipped config's topics in `namespace` (written under ~/.ros), or
    one ERROR line where rviz2 is not installed (the PyPI wheels have none)."""
    from ament_index_python.packages import PackageNotFoundError
    from launch.logging import get_logger

    from heol_usv_ros.tools.viz import RVIZ, rviz_config

    try:
        get_package_share_directory("rviz2")
    except PackageNotFoundError:
        get_logger("boat.launch").error("rviz:=true: rviz2 is not installed (apt install "
                                        "ros-jazzy-rviz2; or foxglove:=true): not started")
        return []
    shipped = os.path.join(get_package_share_directory(PACKAGE), "config", "viz", RVIZ)
    out = os.path.join(os.path.expanduser("~"), ".ros", PACKAGE,
                       f"{namespace.strip('/') or 'root'}.rviz")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(shipped) as f, open(out, "w") as g:
        g.write(rviz_config(f.read(), namespace))
    return [Node(package="rviz2", executable="rviz2", name="rviz2", namespace=namespace or None,
                 arguments=["-d", out], output="screen")]


def _true(text: str) -> bool:
    return text.lower() in ("1", "true", "yes", "on")


def _nodes(context):
    def arg(name: str) -> str:
        return LaunchConfiguration(name).perform(context)

    params = arg("params_file") or os.path.join(
        get_package_share_directory(PACKAGE), "config", "boat_otter.params.yaml")
    if not os.path.isfile(params):
        raise RuntimeError(f"params_file: {params} does not exist")
    guidance, adapter = arg("guidance"), arg("adapter")
    if guidance not in REGISTRY:
        raise RuntimeError(f"guidance: {guidance!r} is not one of {', '.join(REGISTRY)}")
    controller = REGISTRY[guidance]
    if adapter not in ADAPTERS:
        raise RuntimeError(f"adapter: {adapter!r} is not one of {', '.join(ADAPTERS)}")
    import yaml

    with open(params) as f:
        sections = yaml.safe_load(f) or {}
    allocator = arg("allocator")
    with_allocator = ("/**/allocator" in sections if allocator == "auto"
                      else _true(allocator))
    common = {"use_sim_time": _true(arg("use_sim_time"))}
    managed = {"autostart": _true(arg("autostart"))}  # the lifecycle nodes
    namespace = arg("namespace") or None
    remappings = [(topic, arg(name)) for name, topic in REMAPS.items() if arg(name)]
    if arg("odom_topic") and adapter != "none":
        raise RuntimeError("odom_topic: the adapter publishes odom; name its inputs instead "
                           "(fix_topic, imu_topic, velocity_topic; input_topic)")
    inputs: dict[str, dict] = {}
    for name, (owner, parameter) in ADAPTER_TOPICS.items():
        if arg(name):
            if owner != adapter:
                raise RuntimeError(f"{name}: an input of {owner}, and adapter is {adapter}")
            inputs.setdefault(owner, {})[parameter] = arg(name)

    respawn = _true(arg("respawn"))
    restarted: set[str] = set()  # the names launch starts again (_died says so)
    keystore = os.path.expanduser(arg("keystore"))
    if keystore and not os.path.isdir(keystore):
        raise RuntimeError(f"keystore: {keystore} is not a folder (ros2 security "
                           "generate_artifacts -k KEYSTORE -p policy.xml makes one)")

    def node(executable: str, name: str, extra: dict | None = None,
             respawned: bool = True) -> Node:
        # Respawned nodes come back as they started: disarmed on the boat (its params
        # file), to be armed again.
        again = respawn and respawned
        # SROS2: each node in its own enclave of the keystore, security enforced.
        secure = ["--enclave", enclave(name)] if keystore else []
        if again:
            restarted.add(name)
        return Node(package=PACKAGE, executable=executable, name=name, namespace=namespace,
                    parameters=[params, {**common, **(extra or {})}],
                    remappings=remappings,
                    ros_arguments=["--log-level", arg("log_level"), *secure], output="screen",
                    emulate_tty=True, respawn=again, respawn_delay=RESPAWN_DELAY_S,
                    additional_env=security_env(keystore) if keystore else None)

    # The registry's heading loop for the controller (the LOS baseline's PID for los-pid,
    # which this file once forgot: the LOS guidance ran with HEOL's autopilot).
    nodes = [node(controller.executable, controller.node, managed),
             node("autopilot", "autopilot", {**managed, **controller.autopilot_overrides()})]
    if _true(arg("trajectory")):
        nodes.append(node("trajectory", "trajectory", respawned=False))
    if with_allocator:
        nodes.append(node("allocator", "allocator", managed))
    if adapter != "none":
        nodes.append(node(adapter, adapter, inputs.get(adapter)))
    if _true(arg("record")):
        # A named bag is not overwritten: respawned, the recorder would only exit again.
        nodes.append(node("recorder", "recorder", {"output": arg("bag")},
                          respawned=not arg("bag")))
    if _true(arg("viewer")) or _true(arg("rviz")):  # RViz shows the viewer's markers
        # /tf odom -> base_link from the node that makes the odometry (REP-105): the
        # adapter when there is one, else the viewer (the driver may publish its own:
        # the viewer's publish_tf in the params file).
        nodes.append(node("viewer", "viewer", {"publish_tf": False} if adapter != "none"
                          else None))
    if _true(arg("foxglove")):
        nodes.append(node("foxglove_view", "foxglove_view",
                          {"port": int(arg("foxglove_port"))}))
    if _true(arg("rviz")):
        nodes += _rviz(namespace or "")
    if _true(arg("status")):
        nodes.append(node("vessel_status", "vessel_status"))
    return [*nodes, RegisterEventHandler(OnProcessExit(
        on_exit=lambda event, context: _died(event, context, restarted)))]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("params_file", default_value="",
                              description="params file of the boat ('' = the installed "
                              "config/boat_otter.params.yaml, S3's Otter)"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of the vessel's nodes and topics"),
        DeclareLaunchArgument("use_sim_time", default_value="false",
                              description="true only against a simulator publishing /clock"),
        DeclareLaunchArgument("autostart", default_value="true",
                              description="false: guidance, autopilot and allocator stay "
                              "unconfigured until a lifecycle manager configures and "
                              "activates them"),
        DeclareLaunchArgument("log_level", default_value="info",
                              description="debug, info, warn, error or fatal"),
        DeclareLaunchArgument("guidance", default_value="heol",
                              description="the controller: " + ", ".join(REGISTRY)),
        DeclareLaunchArgument("adapter", default_value="none",
                              description="odometry adapter: none (the driver publishes "
                              "odom), gnss_odometry or ned_odometry"),
        *(DeclareLaunchArgument(name, default_value="", description=f"the driver's name "
                                f"for {topic} ('' = {topic})")
          for name, topic in REMAPS.items()),
        *(DeclareLaunchArgument(name, default_value="", description=f"{owner}'s "
                                f"{parameter} ('' = the params file's)")
          for name, (owner, parameter) in ADAPTER_TOPICS.items()),
        DeclareLaunchArgument("allocator", default_value="auto",
                              description="twin-propeller allocator: auto (when the params "
                              "file has its section), true or false"),
        DeclareLaunchArgument("trajectory", default_value="true",
                              description="start the trajectory publisher of the params "
                              "file (false: another node sends reference/trajectory)"),
        DeclareLaunchArgument("respawn", default_value="false",
                              description="true: a node that dies is started again "
                              f"after {RESPAWN_DELAY_S:g} s, disarmed as at start (not the "
                              "trajectory publisher, nor the recorder of a named bag)"),
        DeclareLaunchArgument("keystore", default_value="",
                              description="SROS2 keystore ('' = no security): each node in "
                              "its enclave /heol_usv/<node>, security enforced; make it with "
                              "ros2 run heol_usv_ros sros2_policy and ros2 security "
                              "generate_artifacts (doc/safety.md)"),
        DeclareLaunchArgument("record", default_value="false", description="record a bag"),
        DeclareLaunchArgument("bag", default_value="", description="bag directory "
                              "('' = heol_<date>_<time>)"),
        DeclareLaunchArgument("status", default_value="true",
                              description="start vessel_status: one /diagnostics status "
                              "for the vessel, <namespace>/vessel_status"),
        DeclareLaunchArgument("viewer", default_value="false",
                              description="start the viewer (markers, /tf, Foxglove)"),
        DeclareLaunchArgument("rviz", default_value="false",
                              description="start rviz2 with the config for this namespace "
                              "(and the viewer it shows)"),
        DeclareLaunchArgument("foxglove", default_value="false",
                              description="start foxglove_view: the vessel live in Foxglove "
                              "over its WebSocket server (foxglove-sdk), no bridge needed"),
        DeclareLaunchArgument("foxglove_port", default_value="8765",
                              description="foxglove_view's port (Foxglove's default 8765)"),
        OpaqueFunction(function=_nodes),
    ])
