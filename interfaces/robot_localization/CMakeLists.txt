# robot_localization/srv/SetPose only, built from its upstream definition (the same type hash, so real
# consumers interoperate) for environments without a ROS install: tools/build_interfaces.sh.
cmake_minimum_required(VERSION 3.21)
project(robot_localization)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "srv/SetPose.srv" DEPENDENCIES geometry_msgs)
include(${CMAKE_CURRENT_SOURCE_DIR}/../pypi_wheels.cmake)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
