cmake_minimum_required(VERSION 3.20)
project(heol_usv_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(nav_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/MissionStatus.msg"
  "action/FollowMission.action"
  DEPENDENCIES builtin_interfaces std_msgs nav_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
