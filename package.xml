<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>heol_usv_ros</name>
  <version>0.1.0</version>
  <description>HEOL guidance and control of unmanned surface vehicles: flatness-based feedforward closed by intelligent PD regulators, with a vessel simulator, a recorder and offline bag tools.</description>
  <maintainer email="maintainers@heol-usv.org">heol_usv_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Keys checked against ros/rosdistro rosdep/*.yaml and jazzy/distribution.yaml. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>heol_usv_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-pymap3d</exec_depend>
  <!-- No apt package: rosdep installs these two with pip (mcap comes with mcap-ros2-support). -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <!-- The sweep tool on a Dask cluster needs dask.distributed, which has no rosdep key: pip install "dask[distributed]". -->
  <!-- foxglove_view needs foxglove-sdk, which has no rosdep key: pip install foxglove-sdk (or use foxglove_bridge). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>domain_coordinator</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
