# ces::localization — the robot-side data of localization (runtime/include/ces/localization.hpp):
# CARMEN logs, map_server maps, maps built from logs, the likelihood field. zlib (gzip logs),
# yaml-cpp (map YAML) and libpng (PNG map images) stay private: the public header includes only
# the standard library, and the installed package config finds them again for the static
# library's users (cmake/CESConfig.cmake.in).
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_library(ces_localization
  carmen_log.cpp        # read_carmen_log: FLASER, ROBOTLASER1, ODOM, PARAM; gzip or plain
  map_files.cpp         # occupancy_grid helpers, read_map / write_map (YAML + PGM / PNG)
  map_from_log.cpp      # map_from_log: ray-cast scans at their reference poses
  likelihood_field.cpp  # distance transform, per-cell log-likelihood table, beam selection
  mcl_run.cpp           # a localization run on a log: its plan and scores
  mcl_outputs.cpp       # its report, trajectory and picture
  log_laser_robot.cpp   # the laser robot of a recorded log: the plan's steps in, estimates scored
  log_trace.cpp         # its trace (format v1, robot "log"): the map, the poses, the events
  ros_laser_loader.cpp  # the laser robot of ROS, from libces_ros.so (dlopen)
)
add_library(ces::localization ALIAS ces_localization)
set_target_properties(ces_localization PROPERTIES EXPORT_NAME localization
                                                  POSITION_INDEPENDENT_CODE ON)
target_compile_features(ces_localization PUBLIC cxx_std_20)
# runtime/src: the robot layer's plugin opener (robot/ros_plugin.hpp), compiled into ces::runtime.
target_include_directories(ces_localization PRIVATE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/src>)
target_link_libraries(ces_localization PUBLIC ces::runtime
                      PRIVATE ZLIB::ZLIB yaml-cpp PNG::PNG
                              $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_options(ces_localization PRIVATE -Wall -Wextra)

install(TARGETS ces_localization EXPORT CESTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
