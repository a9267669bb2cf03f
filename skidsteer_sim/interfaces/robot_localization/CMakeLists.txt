# robot_localization/srv/SetPose only, built from its upstream definition (the same type
# hash, so real consumers interoperate) for environments without a ROS install.
cmake_minimum_required(VERSION 3.21)
project(robot_localization)
include(${CMAKE_CURRENT_SOURCE_DIR}/../interface_package.cmake)
skidsteer_sim_interface_package("srv/SetPose.srv")
