# The robot interface and the 24-sonar corridor simulator, part of ces_runtime.
# Included by runtime/CMakeLists.txt.
find_package(nlohmann_json 3.10 REQUIRED)

# The built-in world is the installed world file's text, compiled in.
set(_ces_sim_world "${CMAKE_CURRENT_LIST_DIR}/../../share/ces/worlds/corridor.json")
file(READ "${_ces_sim_world}" CES_DEFAULT_WORLD_JSON)
configure_file("${CMAKE_CURRENT_LIST_DIR}/default_world.cpp.in"
               "${CMAKE_CURRENT_BINARY_DIR}/ces_sim_default_world.cpp" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_ces_sim_world}")

target_sources(ces_runtime PRIVATE
  "${CMAKE_CURRENT_LIST_DIR}/camera.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/geometry_and_sonar.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/guided_operator.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/motion_and_odometry.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/people_and_dispatcher.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/process_memory.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/sim_snapshot.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/simulator.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/trace_and_report.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/trace_v1.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/world.cpp"
  "${CMAKE_CURRENT_BINARY_DIR}/ces_sim_default_world.cpp")
# nlohmann_json is header-only and used only inside the library: not in the installed interface.
target_link_libraries(ces_runtime PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

install(FILES "${_ces_sim_world}" DESTINATION "${CMAKE_INSTALL_DATADIR}/ces/worlds")
