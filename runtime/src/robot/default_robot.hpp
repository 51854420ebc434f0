// The robot a program gets when it installs none: current_robot() before any set_robot().
// Declared here, in the robot layer, and defined by the shell (shell/default_robot.cpp), which
// knows the robots there are (the simulator, the ROS robot) and the command line that chooses.
#pragma once

#include <ces/robot.hpp>

#include <memory>

namespace ces::detail {

std::unique_ptr<robot> make_default_robot();

} // namespace ces::detail
