# The body of the interface packages here: generate the project's interfaces (the files
# given) from their definitions, with the PyPI wheels' include fix. A macro, so that
# rosidl and ament_package() run in the package's own directory scope.
set(SKIDSTEER_SIM_INTERFACES_DIR ${CMAKE_CURRENT_LIST_DIR})  # interfaces/, at include time

macro(skidsteer_sim_interface_package)
  find_package(ament_cmake REQUIRED)
  find_package(rosidl_default_generators REQUIRED)
  find_package(geometry_msgs REQUIRED)
  rosidl_generate_interfaces(${PROJECT_NAME} ${ARGN} DEPENDENCIES geometry_msgs)
  include(${SKIDSTEER_SIM_INTERFACES_DIR}/pypi_wheels.cmake)
  ament_export_dependencies(rosidl_default_runtime)
  ament_package()
endmacro()
