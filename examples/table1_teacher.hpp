// The teacher of the paper's Table 1: the names Table 1 gives the variables it passes to
// GETTARGET, bound to the robot's ground-truth channels (ces/robot.hpp). A program that uses
// these names calls bind_table1_targets() once before its first GETTARGET; the runtime itself
// binds no names, and GETTARGET on an unbound name throws ces::error naming it.
#pragma once

#include <ces/robot.hpp>

inline void bind_table1_targets() {
  ces::bind_target("alphaTarget", ces::target_channel::alpha);
  ces::bind_target("thetaTarget", ces::target_channel::theta);
  ces::bind_target("xTarget", ces::target_channel::x);
  ces::bind_target("yTarget", ces::target_channel::y);
  ces::bind_target("targetLeft", ces::target_channel::gesture_left);
  ces::bind_target("targetRight", ces::target_channel::gesture_right);
  ces::bind_target("gestureTarget", ces::target_channel::gesture);
}
