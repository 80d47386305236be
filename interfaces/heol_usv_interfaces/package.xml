<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>heol_usv_interfaces</name>
  <version>0.1.0</version>
  <description>heol_usv_ros's mission interface: the FollowMission action (a survey, route,
    line or goal in odom metres or WGS-84; feedback: line, distance along, cross-track,
    time to go) and the latched MissionStatus message.</description>
  <maintainer email="heol-usv@example.org">heol_usv_ros developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>nav_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
