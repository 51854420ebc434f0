// The shell's side of the robot: which robot a program gets when it installs none (--robot:
// the simulator by default, the ROS robot with --robot ros), and the run's lifecycle around the
// program (run_robot_program, finish_run: the report and the trace, also of a run that made no
// robot).
#include <ces/config.hpp>
#include <ces/robot.hpp>
#include <ces/ros.hpp>
#include <ces/sim.hpp>
#include <ces/watch.hpp>

#include <cstdlib>
#include <memory>
#include <string>

#include "robot/default_robot.hpp"
#include "robot/trace_json.hpp"

namespace ces {

std::string empty_report_json(); // sim/simulator.cpp

robot_choice& default_robot_choice() {
  static robot_choice c; // the one choice of the process, filled by the command line
  return c;
}

namespace detail {

std::unique_ptr<robot> make_default_robot() {
  const sim_options& so = default_sim_options();
  if (default_robot_choice().kind == robot_kind::ros) {
    ros_robot_options o;
    if (!default_robot_choice().node_name.empty()) o.node_name = default_robot_choice().node_name;
    o.ros_args = default_robot_choice().ros_args;
    o.time_limit = so.time_limit;
    o.report_path = so.report_path;
    o.trace_path = so.trace_path;
    o.training = training();
    return load_ros_robot(std::move(o));
  }
  sim_options o = so;
  if (o.world_path.empty())
    if (const char* w = std::getenv("CES_WORLD"); w && *w) o.world_path = w;
  world w = o.world_path.empty() ? default_world() : load_world(o.world_path);
  return std::make_unique<simulator>(std::move(w), std::move(o));
}

} // namespace detail

std::string finish_run() {
  std::string text;
  // The program has returned: the variables it marked are gone (ces/watch.hpp's lifetime rule).
  detail::clear_watches();
  if (has_robot()) {
    robot& r = current_robot();
    r.finish();
    if (simulator* s = current_simulator()) text = s->report_json();
    set_robot(nullptr);
  } else {
    // No robot was made (none used, or it could not be: no ROS master): the report says so,
    // and the trace, when asked for, is written too, with no line (no cycle ran).
    if (!default_sim_options().report_path.empty()) {
      text = empty_report_json();
      write_file_atomically(default_sim_options().report_path, text);
    }
    if (!default_sim_options().trace_path.empty() && !detail::trace_claimed())
      write_file_atomically(default_sim_options().trace_path, "");
  }
  return text;
}

int run_robot_program(const std::function<int()>& f) {
  int status = 0;
  try {
    status = f();
  } catch (const time_up&) {
    status = 0;
  } catch (...) {
    try {
      finish_run();
    } catch (...) {
    }
    throw;
  }
  finish_run();
  return status;
}

} // namespace ces
