# A separate project that uses the INSTALLED CES package, as a user's project would.
cmake_minimum_required(VERSION 3.25)
project(ces_consumer LANGUAGES CXX)
find_package(CES REQUIRED OPTIONAL_COMPONENTS ros)

add_executable(spec_program spec_program.cpp)
target_link_libraries(spec_program PRIVATE ces::runtime)

enable_testing()
add_test(NAME spec_program COMMAND spec_program)

# The robot-side data layer (ces::datasets, a static library that links zlib).
add_executable(datasets_program datasets_program.cpp)
target_link_libraries(datasets_program PRIVATE ces::datasets)
add_test(NAME datasets_program COMMAND datasets_program)

# The optional component ros (docs/ros.md), when CES was built with the ROS packages.
if(CES_EXPECT_ROS AND NOT CES_ros_FOUND)
  message(FATAL_ERROR "CES was built with the ROS backend, but find_package(CES COMPONENTS ros) does not find it")
endif()
if(CES_ros_FOUND)
  add_executable(ros_program ros_program.cpp)
  target_link_libraries(ros_program PRIVATE ces::ros)
  add_test(NAME ros_program COMMAND ros_program)
  set_tests_properties(ros_program PROPERTIES ENVIRONMENT "ROS_MASTER_URI=http://127.0.0.1:9"
                                              TIMEOUT 30)
endif()
