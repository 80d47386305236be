# From the workplace's ros2-interfaces recipe (../shared/ros2-interfaces/fix_wheel_paths.cmake),
# copied so that a clone elsewhere builds heol_usv_interfaces from the wheels alone.
# Injected with -DCMAKE_PROJECT_INCLUDE=...: the PyPI ROS 2 wheels' exported
# *__rosidl_generator_py targets name the wheel builder's Python and numpy include
# dirs (/opt/python/cp311-cp311/...), which do not exist here; CMake then refuses
# to generate. At the end of the top directory, drop such paths from every
# imported target (our own targets get the real dirs from FindPython3).
function(_fix_wheel_include_dirs)
  get_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc)
      set(_keep)
      foreach(_d IN LISTS _inc)
        if(NOT _d MATCHES "^/opt/python/" OR EXISTS "${_d}")
          list(APPEND _keep "${_d}")
        endif()
      endforeach()
      if(NOT "${_keep}" STREQUAL "${_inc}")
        set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_keep}")
      endif()
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _fix_wheel_include_dirs)
