# tf2_msgs/msg/TFMessage only, built from its upstream definition (the same type hash, so real
# consumers interoperate) for environments without a ROS install: skidsteer_sim_build_interfaces.
cmake_minimum_required(VERSION 3.21)
project(tf2_msgs)
include(${CMAKE_CURRENT_SOURCE_DIR}/../interface_package.cmake)
skidsteer_sim_interface_package("msg/TFMessage.msg")
