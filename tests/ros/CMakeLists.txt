# The ROS backend's tests (docs/ros.md, "Tests"). The conversions are tested everywhere; the
# tests that run ROS are registered only when the backend was built and rosmaster is installed.
# Each starts its own rosmaster on a free port of 127.0.0.1 and ends every process it started.
add_executable(ces_ros_convert_tests test_convert.cpp)
target_include_directories(ces_ros_convert_tests PRIVATE ${PROJECT_SOURCE_DIR}/ros/src)
target_link_libraries(ces_ros_convert_tests PRIVATE ces::runtime ces_catch_main)
catch_discover_tests(ces_ros_convert_tests TEST_PREFIX "ros: " EXTRA_ARGS -w NoTests)

# Without the ROS backend (or with CES_ROS_PLUGIN pointing elsewhere) --robot ros is a clear error.
if(TARGET ces_spin)
  add_test(NAME "ros: --robot ros without libces_ros.so is refused with a message"
           COMMAND ${CMAKE_COMMAND} -E env CES_ROS_PLUGIN=${CMAKE_CURRENT_BINARY_DIR}/no/libces_ros.so
                   $<TARGET_FILE:ces_spin> --robot ros --time 1)
  set_tests_properties("ros: --robot ros without libces_ros.so is refused with a message" PROPERTIES
    PASS_REGULAR_EXPRESSION "error: --robot ros: the ROS backend libces_ros.so could not be loaded.*no/libces_ros.so"
    TIMEOUT 20)
  add_test(NAME "ros: --help lists --robot and --ros-arg" COMMAND $<TARGET_FILE:ces_spin> --help)
  set_tests_properties("ros: --help lists --robot and --ros-arg" PROPERTIES
    PASS_REGULAR_EXPRESSION "--robot.*sim.*ros.*--ros-arg")
  add_test(NAME "ros: --robot takes sim or ros only" COMMAND $<TARGET_FILE:ces_spin> --robot stage)
  set_tests_properties("ros: --robot takes sim or ros only" PROPERTIES WILL_FAIL TRUE)
endif()

# ces-log2bag: a real log converted and read back with rosbag's C++ API (no master needed).
if(TARGET ces_log2bag)
  add_executable(ces_log2bag_tests test_log2bag.cpp)
  target_include_directories(ces_log2bag_tests PRIVATE ${PROJECT_SOURCE_DIR}/ros/src)
  target_link_libraries(ces_log2bag_tests PRIVATE ces::localization ces_rosbag_storage ces_catch_main)
  target_compile_options(ces_log2bag_tests PRIVATE -Wall -Wextra
                         $<$<BOOL:${CES_WARNINGS_AS_ERRORS}>:-Werror>)
  target_compile_definitions(ces_log2bag_tests PRIVATE CES_LOG2BAG="$<TARGET_FILE:ces_log2bag>"
                             CES_LOG2BAG_DATA="${PROJECT_SOURCE_DIR}/data/radish")
  add_dependencies(ces_log2bag_tests ces_log2bag)
  catch_discover_tests(ces_log2bag_tests TEST_PREFIX "ros: " EXTRA_ARGS -w NoTests)
endif()

find_program(CES_ROSMASTER rosmaster)
if(NOT TARGET ces_ros OR NOT TARGET ces_sim_node OR NOT TARGET ces_spin OR NOT CES_ROSMASTER)
  return()
endif()

# The ROS workflow's own commands have --help (no master needed).
add_test(NAME "ros: ces_sim_node --help lists its parameters" COMMAND $<TARGET_FILE:ces_sim_node> --help)
set_tests_properties("ros: ces_sim_node --help lists its parameters" PROPERTIES
  PASS_REGULAR_EXPRESSION "usage: ces_sim_node.*_seed.*_lockstep.*_time.*_keep_params" TIMEOUT 20)
add_test(NAME "ros: ces-bag-train --help gives its usage"
         COMMAND bash ${PROJECT_SOURCE_DIR}/ros/ces-bag-train --help)
set_tests_properties("ros: ces-bag-train --help gives its usage" PROPERTIES
  PASS_REGULAR_EXPRESSION "usage: ces-bag-train \\[--rate R\\] BAG -- PROGRAM.*--help" TIMEOUT 20)

add_executable(ces_ros_fault_robot fault_robot.cpp)
target_include_directories(ces_ros_fault_robot PRIVATE ${PROJECT_SOURCE_DIR}/ros/src
                           $<TARGET_PROPERTY:ces_runtime,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(ces_ros_fault_robot PRIVATE PkgConfig::CES_ROSCPP fmt::fmt)
add_ces_executable(ces_ros_learner ros_learner.ces)
# Its GETTARGET names are Table 1's, bound by the examples' teacher (table1_teacher.hpp).
target_include_directories(ces_ros_learner PRIVATE ${PROJECT_SOURCE_DIR}/examples)
# The program needs libces_ros.so at run time only: it is built before the tests run.
add_dependencies(ces_spin ces_ros)
add_dependencies(ces_ros_learner ces_ros)

add_test(NAME "ros: spin and drive_straight through ces_sim_node give their in-process reports"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lockstep.sh $<TARGET_FILE:ces_sim_node>
                 $<TARGET_FILE:ces_spin> $<TARGET_FILE:ces_drive_straight>
                 ${CMAKE_CURRENT_BINARY_DIR}/lockstep 300)
set_tests_properties("ros: spin and drive_straight through ces_sim_node give their in-process reports"
                     PROPERTIES TIMEOUT 300)

add_test(NAME "ros: no master, a silent topic, a short scan, jumping odometry, a stale image; remapped topics"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh $<TARGET_FILE:ces_ros_fault_robot>
                 $<TARGET_FILE:ces_ros_learner> ${CMAKE_CURRENT_BINARY_DIR}/faults)
set_tests_properties("ros: no master, a silent topic, a short scan, jumping odometry, a stale image; remapped topics"
                     PROPERTIES TIMEOUT 300)

if(TARGET mail AND TARGET mail_sensors)
  add_dependencies(mail ces_ros)
  add_test(NAME "ros: a guided run recorded with rosbag trains the mail robot from the bag alone"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bag.sh $<TARGET_FILE:ces_sim_node>
                   $<TARGET_FILE:mail> $<TARGET_FILE:mail_sensors>
                   ${PROJECT_SOURCE_DIR}/ros/ces-bag-train ${CMAKE_CURRENT_BINARY_DIR}/bag 120)
  set_tests_properties("ros: a guided run recorded with rosbag trains the mail robot from the bag alone"
                       PROPERTIES TIMEOUT 400 COST 40) # COST: tests/programs/CMakeLists.txt
  add_test(NAME "ros: the mail robot trained in-process delivers through ROS for 600 s, no collision"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mail.sh $<TARGET_FILE:ces_sim_node>
                   $<TARGET_FILE:mail> $<TARGET_FILE:mail_sensors> ${CMAKE_CURRENT_BINARY_DIR}/mail)
  set_tests_properties("ros: the mail robot trained in-process delivers through ROS for 600 s, no collision"
                       PROPERTIES TIMEOUT 900 COST 120)
endif()

# ces_mcl_node (ces-mcl --robot ros) against a robot standing still in a room: the happy path
# and its four faults (docs/localization.md). The source is C++17: tf2_msgs is not C++20.
if(TARGET ces_mcl)
  add_executable(ces_ros_mcl_source mcl_source.cpp)
  set_target_properties(ces_ros_mcl_source PROPERTIES CXX_STANDARD 17)
  target_link_libraries(ces_ros_mcl_source PRIVATE PkgConfig::CES_ROSCPP)
  add_dependencies(ces_mcl ces_ros)
  add_test(NAME "ros: ces_mcl_node: amcl_pose at the pose; no map, no odometry, a jump back in time"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcl_faults.sh $<TARGET_FILE:ces_ros_mcl_source>
                   $<TARGET_FILE:ces_mcl> ${CMAKE_CURRENT_BINARY_DIR}/mcl_faults)
  set_tests_properties("ros: ces_mcl_node: amcl_pose at the pose; no map, no odometry, a jump back in time"
                       PROPERTIES TIMEOUT 120)
  add_test(NAME "ros: ces_mcl_node --help gives its usage"
           COMMAND ${CMAKE_COMMAND} -E env CES_MCL=$<TARGET_FILE:ces_mcl>
                   bash ${PROJECT_SOURCE_DIR}/ros/ces_mcl_node --help)
  set_tests_properties("ros: ces_mcl_node --help gives its usage" PROPERTIES
    PASS_REGULAR_EXPRESSION "usage: ces_mcl_node.*amcl_pose" TIMEOUT 20)
endif()
# A real log through ROS: ces-log2bag, rosbag play --clock, ces_mcl_node; its amcl_pose messages
# are the offline ces-mcl's estimates on the same log and seed (docs/localization.md).
if(TARGET ces_mcl AND TARGET ces_log2bag)
  add_test(NAME "ros: a real log replayed as a bag: ces_mcl_node's poses are the offline ces-mcl's"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcl_node.sh $<TARGET_FILE:ces_mcl>
                   $<TARGET_FILE:ces_log2bag> ${PROJECT_SOURCE_DIR}/data/radish/short/intel-first150.log.gz
                   ${CMAKE_CURRENT_BINARY_DIR}/mcl_node 150 11 25)
  set_tests_properties("ros: a real log replayed as a bag: ces_mcl_node's poses are the offline ces-mcl's"
                       PROPERTIES TIMEOUT 300 COST 60)
endif()

# A program that does not use ROS links nothing of it: no ROS or Boost library among its needs.
add_test(NAME "ros: a program not run with --robot ros links nothing of ROS"
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:ces_spin>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/links_no_ros.cmake)
