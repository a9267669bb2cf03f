<?xml version="1.0"?>
<package format="3">
  <name>robot_localization</name>
  <version>3.8.2</version>
  <description>robot_localization/srv/SetPose only, from its upstream definition, for skidsteer_sim without a ROS install.</description>
  <maintainer email="maintainers@skidsteer-sim.invalid">skidsteer_sim maintainers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
