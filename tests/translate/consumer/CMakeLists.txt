# A user's project that builds a CES program with the INSTALLED package: find_package(CES) gives
# ces::runtime, the imported ces::cesc and add_ces_executable().
cmake_minimum_required(VERSION 3.25)
project(ces_compiler_consumer LANGUAGES CXX)
find_package(CES REQUIRED)
if(NOT TARGET ces::cesc OR NOT COMMAND add_ces_executable)
  message(FATAL_ERROR "the installed CES package has no cesc / add_ces_executable")
endif()
add_ces_executable(robot robot.ces helpers.cpp)

enable_testing()
add_test(NAME robot COMMAND robot --seed 3)
set_tests_properties(robot PROPERTIES PASS_REGULAR_EXPRESSION
  "pose: {{{1, 2}, 0.5}, {{3, 4}, 0.5}}\nrange: {{3, 0.5}, {7, 0.5}}\nsteps: {{2, 0.5}, {4, 0.5}}\ncmd: {{-1, 0.25}, {0, 0.625}, {2, 0.125}}\n")
add_test(NAME robot_same_seed COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:robot>
         -P ${CMAKE_CURRENT_SOURCE_DIR}/same_seed.cmake)
