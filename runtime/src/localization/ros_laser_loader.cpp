// ces::load_ros_laser_robot: the laser robot of ces_mcl_node, made by libces_ros.so (opened with
// dlopen, ces/ros.hpp says where from), which is given ces::read_map to read the `map_file`.
#include <ces/laser_robot.hpp>

#include "robot/ros_plugin.hpp"

namespace ces {

std::unique_ptr<laser_robot> load_ros_laser_robot(ros_laser_options o) {
  if (!o.read_map) o.read_map = [](const std::string& yaml_path) { return read_map(yaml_path); };
  using create_fn = laser_robot* (*)(int, const ros_laser_options*);
  const auto create = reinterpret_cast<create_fn>(ros_plugin_symbol("ces_ros_create_laser_robot"));
  return std::unique_ptr<laser_robot>(create(ros_laser_plugin_abi, &o));
}

} // namespace ces
