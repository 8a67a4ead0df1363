<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- The ROS 2 message package of conelab's DDS streams (RigConfig.dds.ros2_names). Its msg/
     files are generated from proto/dds/conelab_stream.idl; build it in a ROS 2 workspace
     (colcon build --packages-select conelab_msgs) and ros2 topic echo /conelab/tilt shows the
     rig's samples. docs/ros2.md. -->
<package format="3">
  <name>conelab_msgs</name>
  <version>0.1.0</version>
  <description>Messages of the conelab rig's live streams: pose, legs, tilt, events, status, raw IMU.</description>
  <maintainer email="conelab@localhost">conelab maintainers</maintainer>
  <license>Proprietary</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
