# The PyPI wheels of ROS 2 Jazzy export their Python targets with the wheel builder's
# include directories (/opt/python/cp3XX-.../include and its numpy): point them at this
# interpreter's, or CMake's generate step fails. Include after rosidl_generate_interfaces().
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
get_property(imported_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(target IN LISTS imported_targets)
  get_target_property(includes ${target} INTERFACE_INCLUDE_DIRECTORIES)
  if(includes MATCHES "^/opt/python/")
    set_target_properties(${target} PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()
