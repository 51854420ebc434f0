// Finding libces_ros.so's entry points (ros_loader.cpp): shared by the mail robot's loader
// (ces::load_ros_robot) and the laser robot's (ces::load_ros_laser_robot).
#pragma once

namespace ces {

// The address of `symbol` in libces_ros.so, looked for where ces/ros.hpp says; throws ces::error
// naming every place tried when no library there has it.
void* ros_plugin_symbol(const char* symbol);

} // namespace ces
