# The ROS 2 message package of conelab's DDS streams (see package.xml and docs/ros2.md).
cmake_minimum_required(VERSION 3.8)
project(conelab_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  msg/PoseSample.msg msg/LegSample.msg msg/TiltSample.msg msg/ImuSample.msg msg/Event.msg msg/RigStatus.msg)
ament_package()
