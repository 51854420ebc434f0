# Tests of the robot interface and the corridor simulator.
find_package(Catch2 2.13 REQUIRED)
include(Catch)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(ces_sim_tests
  programs.cpp
  test_camera.cpp
  test_collisions.cpp
  test_geometry.cpp
  test_interface.cpp
  test_noise.cpp
  test_odometry.cpp
  test_programs.cpp
  test_trace_format.cpp
  test_with_prob.cpp
  test_world.cpp
)
target_link_libraries(ces_sim_tests PRIVATE ces::runtime ces_catch_main nlohmann_json::nlohmann_json)
target_compile_options(ces_sim_tests PRIVATE -Wall -Wextra)
# The programs under test bind Table 1's names with the examples' teacher (table1_teacher.hpp).
target_include_directories(ces_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(ces_sim_tests PRIVATE
  CES_SIM_TEST_WORLD="${PROJECT_SOURCE_DIR}/runtime/share/ces/worlds/corridor.json")
# -w NoTests: a ctest entry whose name matches no test case fails instead of passing empty.
catch_discover_tests(ces_sim_tests TEST_PREFIX "sim: " EXTRA_ARGS -w NoTests)

# The real-time factor (a measurement, not a test assertion: see docs/simulator.md).
add_executable(ces_sim_speed sim_speed.cpp programs.cpp)
target_link_libraries(ces_sim_speed PRIVATE ces::runtime nlohmann_json::nlohmann_json)
target_include_directories(ces_sim_speed PRIVATE ${PROJECT_SOURCE_DIR}/examples)
