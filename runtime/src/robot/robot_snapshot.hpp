// Private: the robot layer's own state in a snapshot (defined in robot.cpp): the values GETTARGET
// handed out and not yet attributed to a .train() call (see robot.cpp's handouts).
#pragma once

#include <string>
#include <string_view>

namespace ces::detail {

void save_robot_layer(std::string& out);
void load_robot_layer(std::string_view& in); // ces::error when `in` is short or malformed

} // namespace ces::detail
