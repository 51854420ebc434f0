# The ROS backend (docs/ros.md): libces_ros.so (CMake target ces::ros, the package's optional
# component `ros`) and ces_sim_node, built when Debian's ROS 1 packages are installed
# (scripts/install-deps.sh). Nothing else in CES links ROS: the runtime opens libces_ros.so
# with dlopen when a program is run with --robot ros.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(CES_ROSCPP QUIET IMPORTED_TARGET GLOBAL roscpp)
  pkg_check_modules(CES_TF2_ROS QUIET IMPORTED_TARGET GLOBAL tf2_ros)
endif()
set(_ces_ros_missing)
if(NOT CES_ROSCPP_FOUND)
  list(APPEND _ces_ros_missing "roscpp (libroscpp-dev)")
endif()
if(NOT CES_TF2_ROS_FOUND)
  list(APPEND _ces_ros_missing "tf2_ros (libtf2-ros-dev)")
endif()
foreach(_h sensor_msgs/LaserScan.h sensor_msgs/Image.h sensor_msgs/Joy.h nav_msgs/Odometry.h
           geometry_msgs/Twist.h std_msgs/Empty.h std_msgs/String.h rosgraph_msgs/Clock.h
           geometry_msgs/PoseWithCovarianceStamped.h geometry_msgs/PoseArray.h
           nav_msgs/OccupancyGrid.h std_srvs/Empty.h tf2_ros/transform_listener.h)
  string(MAKE_C_IDENTIFIER "CES_ROS_HEADER_${_h}" _var)
  find_path(${_var} ${_h})
  if(NOT ${_var})
    list(APPEND _ces_ros_missing "${_h}")
  endif()
endforeach()
if(_ces_ros_missing)
  list(JOIN _ces_ros_missing ", " _m)
  message(STATUS "CES: the ROS backend is not built (missing: ${_m}; scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "CES: the ROS backend is built (libces_ros.so, ces_sim_node)")
find_package(nlohmann_json 3.10 REQUIRED)

# The backend uses only the runtime's headers (the robot interface): linking the static runtime
# into it would give a program two copies of the runtime's state. --no-undefined keeps it so.
add_library(ces_ros SHARED src/ros_robot.cpp src/ros_robot_setup.cpp src/ros_callbacks.cpp src/ros_trace_report.cpp
                           src/laser_robot_ros.cpp src/laser_robot_next.cpp src/laser_tf.cpp
                           $<TARGET_OBJECTS:ces_atomic_file>) # the trace's atomic write
# tf2's headers (geometry_msgs over std::allocator<void>) are not C++20: the one file that
# includes them is C++17 (src/laser_tf.hpp).
set_source_files_properties(src/laser_tf.cpp PROPERTIES COMPILE_OPTIONS -std=gnu++17)
add_library(ces::ros ALIAS ces_ros)
set_target_properties(ces_ros PROPERTIES OUTPUT_NAME ces_ros EXPORT_NAME ros)
target_compile_features(ces_ros PUBLIC cxx_std_20)
target_include_directories(ces_ros PRIVATE $<TARGET_PROPERTY:ces_runtime,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:ces_atomic_file,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(ces_ros PRIVATE PkgConfig::CES_ROSCPP PkgConfig::CES_TF2_ROS fmt::fmt nlohmann_json::nlohmann_json
                      INTERFACE ces::runtime)
target_link_options(ces_ros PRIVATE -Wl,--no-undefined)
target_compile_options(ces_ros PRIVATE -Wall -Wextra)

# Where the runtime's loader finds this library in the build tree (ces/ros.hpp).
set_property(SOURCE ${PROJECT_SOURCE_DIR}/runtime/src/shell/ros_loader.cpp TARGET_DIRECTORY ces_runtime
             APPEND PROPERTY COMPILE_DEFINITIONS "CES_ROS_PLUGIN_BUILT=\"$<TARGET_FILE:ces_ros>\"")

add_executable(ces_sim_node src/sim_node.cpp)
target_link_libraries(ces_sim_node PRIVATE ces::runtime PkgConfig::CES_ROSCPP)
target_compile_options(ces_sim_node PRIVATE -Wall -Wextra)

install(TARGETS ces_ros EXPORT CESRosTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT CESRosTargets NAMESPACE ces:: DESTINATION "${CES_INSTALL_CMAKEDIR}")
install(TARGETS ces_sim_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ces-bag-train DESTINATION ${CMAKE_INSTALL_BINDIR})
# ces_mcl_node is ces-mcl --robot ros (docs/localization.md, "On a ROS robot"): on PATH, and in
# PREFIX/share/ces beside a package.xml, so that roslaunch finds <node pkg="ces" type="ces_mcl_node">
# when ROS_PACKAGE_PATH includes PREFIX/share.
install(PROGRAMS ces_mcl_node DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ces_mcl_node DESTINATION ${CMAKE_INSTALL_DATADIR}/ces)
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/ces)

# ces-log2bag: a CARMEN laser log as a ROS 1 bag (ros/src/log2bag.cpp), built when rosbag's
# storage library and tf2_msgs are there too. Debian's rosbag_storage.pc requires a pluginlib.pc
# that Debian's pluginlib-dev (ROS 2's layout: /usr/include/NAME/NAME/...) does not ship, so when
# pkg-config cannot resolve rosbag_storage its library and the folders of the headers rosbag/bag.h
# includes are found by hand.
pkg_check_modules(CES_ROSBAG QUIET IMPORTED_TARGET GLOBAL rosbag_storage roscpp_serialization rostime)
set(_ces_log2bag_missing)
if(NOT CES_ROSBAG_FOUND)
  pkg_check_modules(CES_ROSSER QUIET IMPORTED_TARGET GLOBAL roscpp_serialization rostime)
  find_library(CES_ROSBAG_STORAGE_LIBRARY rosbag_storage)
  find_library(CES_CONSOLE_BRIDGE_LIBRARY console_bridge) # rosbag/bag.h logs through it
  find_path(CES_ROSBAG_INCLUDE_DIR rosbag/bag.h)
  set(_ces_rosbag_dirs ${CES_ROSBAG_INCLUDE_DIR})
  foreach(_h pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp
             ament_index_cpp/get_resource.hpp rcpputils/shared_library.hpp rcutils/logging.h)
    string(REGEX REPLACE "/.*" "" _pkg "${_h}")
    string(MAKE_C_IDENTIFIER "CES_ROSBAG_DIR_${_pkg}" _var)
    find_path(${_var} ${_h} PATH_SUFFIXES ${_pkg})
    if(${_var})
      list(APPEND _ces_rosbag_dirs ${${_var}})
    else()
      list(APPEND _ces_log2bag_missing "${_h}")
    endif()
  endforeach()
  if(NOT CES_ROSSER_FOUND)
    list(APPEND _ces_log2bag_missing "roscpp_serialization, rostime")
  endif()
  if(NOT CES_ROSBAG_STORAGE_LIBRARY OR NOT CES_ROSBAG_INCLUDE_DIR OR NOT CES_CONSOLE_BRIDGE_LIBRARY)
    list(APPEND _ces_log2bag_missing "rosbag_storage, console_bridge (librosbag-storage-dev)")
  endif()
  if(NOT _ces_log2bag_missing)
    add_library(ces_rosbag_storage INTERFACE IMPORTED GLOBAL) # imported: system headers; global: the tests
    target_include_directories(ces_rosbag_storage INTERFACE ${_ces_rosbag_dirs})
    target_link_libraries(ces_rosbag_storage INTERFACE ${CES_ROSBAG_STORAGE_LIBRARY}
                          ${CES_CONSOLE_BRIDGE_LIBRARY} PkgConfig::CES_ROSSER)
  endif()
else()
  add_library(ces_rosbag_storage INTERFACE IMPORTED GLOBAL)
  target_link_libraries(ces_rosbag_storage INTERFACE PkgConfig::CES_ROSBAG)
endif()
find_path(CES_ROS_HEADER_tf2_msgs_TFMessage_h tf2_msgs/TFMessage.h)
if(NOT CES_ROS_HEADER_tf2_msgs_TFMessage_h)
  list(APPEND _ces_log2bag_missing "tf2_msgs/TFMessage.h (libtf2-msgs-dev)")
endif()
if(NOT TARGET ces_localization)
  list(APPEND _ces_log2bag_missing "ces::localization")
endif()
if(_ces_log2bag_missing)
  list(JOIN _ces_log2bag_missing ", " _m)
  message(STATUS "CES: ces-log2bag is not built (missing: ${_m})")
  return()
endif()
message(STATUS "CES: ces-log2bag is built")
find_package(CLI11 2 REQUIRED CONFIG)
add_executable(ces_log2bag src/log2bag.cpp)
set_target_properties(ces_log2bag PROPERTIES OUTPUT_NAME ces-log2bag)
target_link_libraries(ces_log2bag PRIVATE ces::localization ces_rosbag_storage CLI11::CLI11 fmt::fmt)
target_compile_options(ces_log2bag PRIVATE -Wall -Wextra $<$<BOOL:${CES_WARNINGS_AS_ERRORS}>:-Werror>)
install(TARGETS ces_log2bag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
