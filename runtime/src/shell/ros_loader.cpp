// ces::load_ros_robot: libces_ros.so is opened with dlopen only when a program asks for the ROS
// backend (--robot ros), so that the runtime and every program built on it link nothing of ROS.
// The library has two entry points (the mail robot's and the laser robot's, ces/laser_robot.hpp);
// ros_plugin_symbol finds either.
#include "robot/ros_plugin.hpp"

#include <ces/error.hpp>
#include <ces/ros.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>

#include <cstdlib>
#include <dlfcn.h>
#include <string>
#include <vector>

namespace ces {

namespace {

using create_fn = robot* (*)(int, const ros_robot_options*);

// The places libces_ros.so is looked for, in order (see ces/ros.hpp).
std::vector<std::string> plugin_candidates() {
  std::vector<std::string> c;
  if (const char* p = std::getenv("CES_ROS_PLUGIN"); p && *p) {
    c.emplace_back(p);
    return c; // an explicit choice is the only one tried
  }
  c.emplace_back("libces_ros.so");
#ifdef CES_ROS_PLUGIN_INSTALLED
  c.emplace_back(CES_ROS_PLUGIN_INSTALLED);
#endif
#ifdef CES_ROS_PLUGIN_BUILT
  c.emplace_back(CES_ROS_PLUGIN_BUILT);
#endif
  return c;
}

} // namespace

void* ros_plugin_symbol(const char* symbol) {
  std::string tried;
  for (const std::string& path : plugin_candidates()) {
    // The library stays loaded for the life of the process: robots it made may outlive any
    // scope here, and their code is in it. dlopen of a loaded library returns it again.
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* why = ::dlerror();
      tried += fmt::format("\n  {}: {}", path, why ? why : "not loadable");
      continue;
    }
    if (void* f = ::dlsym(h, symbol)) return f;
    tried += fmt::format("\n  {}: no symbol {}", path, symbol);
  }
  throw error(fmt::format(
      "--robot ros: the ROS backend libces_ros.so could not be loaded (CES was built without "
      "the ROS packages, or the library is elsewhere: set CES_ROS_PLUGIN=/path/libces_ros.so; "
      "docs/ros.md). Tried:{}",
      tried));
}

namespace {

create_fn load_plugin() {
  // A library is opened once per process: dlopen again would return the same handle.
  static const create_fn create =
      reinterpret_cast<create_fn>(ros_plugin_symbol("ces_ros_create_robot"));
  return create;
}

} // namespace

std::unique_ptr<robot> load_ros_robot(ros_robot_options o) {
  if (!o.write_file)
    o.write_file = [](const std::string& path, std::string_view text) {
      write_file_atomically(path, text);
    };
  return std::unique_ptr<robot>(load_plugin()(ros_plugin_abi, &o));
}

} // namespace ces
