// The ROS robot backend (docs/ros.md): a ces::robot that talks to a robot over ROS 1 topics.
//
// It lives in its own shared library, libces_ros.so (CMake target ces::ros, the optional
// component `find_package(CES COMPONENTS ros)`), so that a program which does not use ROS links
// nothing of it. Every CES program can use it without being linked to it: `--robot ros` makes
// the runtime load libces_ros.so with dlopen when the program's first robot call is made
// (ces::load_ros_robot). A program linked to ces::ros may also create one itself:
//
//   ces::set_robot(ces::make_ros_robot({.node_name = "my_robot"}));
//
// This header names no ROS type: the ROS headers stay inside libces_ros.so.
#pragma once

#include <ces/robot.hpp>
#include <ces/sim.hpp>

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ces {

struct ros_robot_options {
  std::string node_name = "ces_program"; // the ROS node's name (`__name:=` overrides it)
  // ROS command-line arguments: remappings "sonar:=/b21/sonar", private parameters
  // "_timeout:=5", "__ns:=/robot1", "__name:=..." (docs/ros.md lists the parameters).
  std::vector<std::string> ros_args;
  double time_limit = 0;   // robot seconds (--time); 0: no limit
  std::string report_path; // --report; empty: none
  std::string trace_path;  // --trace; empty: none
  bool training = false;   // --train: GETTARGET waits for the ground truth
  // Writes a file atomically (the runtime's ces::write_file_atomically); make_ros_robot fills it.
  std::function<void(const std::string& path, std::string_view text)> write_file;
};

// The version of ros_robot_options' layout that libces_ros.so and the runtime must agree on.
inline constexpr int ros_plugin_abi = 1;

// Loads libces_ros.so and creates the ROS robot (what `--robot ros` does). Where it looks: the
// file named by CES_ROS_PLUGIN; libces_ros.so on the dynamic loader's path (LD_LIBRARY_PATH,
// the program's run path); the installed library directory; the build tree it was built in.
// Throws ces::error naming every place tried when it is not there.
std::unique_ptr<robot> load_ros_robot(ros_robot_options o);

} // namespace ces

// libces_ros.so's entry point. Returns a new robot (the caller owns it), or throws ces::error.
extern "C" ces::robot* ces_ros_create_robot(int abi, const ces::ros_robot_options* options);

namespace ces {

// For programs linked to ces::ros: the ROS robot without dlopen.
inline std::unique_ptr<robot> make_ros_robot(ros_robot_options o) {
  if (!o.write_file)
    o.write_file = [](const std::string& path, std::string_view text) {
      write_file_atomically(path, text);
    };
  return std::unique_ptr<robot>(ces_ros_create_robot(ros_plugin_abi, &o));
}

} // namespace ces
