// The operator of a guided run (docs/simulator.md, "Guided training"): in training the operator,
// not the program, drives the robot on the true pose, trip after trip as the dispatcher asks,
// weaving across the corridor and turning the robot once around at the delivery points (and
// every guide_turn_every metres), so that the sonar is seen from every place and heading. The
// program's SETVEL is recorded but not executed. Options come from sim_options, or from the
// environment (CES_GUIDE, CES_GUIDE_WEAVE, CES_GUIDE_TURN_EVERY) when it sets them.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "sim_random.hpp"
#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

namespace {

// An option of the guided operator: the environment variable `env` when it is set (a number,
// or ces::error naming it), otherwise the sim_options value.
double guide_option(double value, const char* env, const char* option) {
  const char* text = std::getenv(env);
  if (!text || !*text) return value;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    throw error(
        fmt::format("{}='{}' is not a number (it sets sim_options::{})", env, text, option));
  return v;
}

} // namespace

// Whether the run is guided (or held at home), and the operator's weave and turn spacing.
void simulator::impl::configure_guide() {
  switch (opt.guide) {
  case sim_options::guide_mode::on:
    guided = true;
    break;
  case sim_options::guide_mode::off:
    guided = false;
    break;
  case sim_options::guide_mode::hold:
    guided = hold = true;
    break;
  case sim_options::guide_mode::automatic: {
    guided = training();
    if (const char* g = std::getenv("CES_GUIDE"); g && *g) {
      const std::string_view v(g);
      if (v != "0" && v != "1" && v != "hold")
        throw error(fmt::format("CES_GUIDE='{}' is not 0, 1 or hold", v));
      guided = v != "0";
      hold = v == "hold";
    }
    break;
  }
  }
  guide_weave_amplitude = guide_option(opt.guide_weave, "CES_GUIDE_WEAVE", "guide_weave");
  guide_turn_every = guide_option(opt.guide_turn_every, "CES_GUIDE_TURN_EVERY", "guide_turn_every");
  if (guide_weave_amplitude < 0 || guide_weave_amplitude > 1.5)
    throw error(fmt::format("the guided operator's weave {} m is outside [0, 1.5] "
                            "(sim_options::guide_weave, CES_GUIDE_WEAVE)",
                            guide_weave_amplitude));
  if (guide_turn_every != 0 && guide_turn_every < 1)
    throw error(fmt::format("the guided operator's turn spacing {} m is neither 0 (off) nor at "
                            "least 1 m (sim_options::guide_turn_every, CES_GUIDE_TURN_EVERY)",
                            guide_turn_every));
}

// Table 1's scheduler and way-point rule on the true pose, with a proportional turn: at home
// it waits for the dispatcher's request, drives to each requested point and back home,
// pausing a few seconds at each point, and stops for anyone close ahead.
void simulator::impl::guide() {
  const auto& R = w.robot;
  const double t = now();
  if (guide_goals.empty()) {
    cmd_v = cmd_omega = 0;
    if (hold) return;
    // The first minutes are a gesture session: the robot stays home and the dispatcher's
    // requests come and go in front of the camera (the paper's "few minutes worth of data").
    // Back home, two more minutes of it before the next request is taken: gestures seen only
    // in the first session are forgotten over the hours of blank frames on the trips.
    if (t < guide_session_until) return;
    if (at_home() && ph == phase::request) {
      // Let the camera see the request for a few seconds, then go.
      if (guide_pause_until < t - 60) guide_pause_until = t + 5.0;
      if (t < guide_pause_until) return;
      for (int p : locations(cls)) guide_goals.push_back(p == 0 ? w.a : w.b);
      guide_goals.push_back({w.home.x, w.home.y});
      guide_active = 0;
      guide_pause_until = -inf;
    }
    return;
  }
  if (t < guide_pause_until) {
    // At a delivery point the operator turns the robot once around, so that the sonar is seen
    // from every heading (the paper's "randomly rotating robot" of its Figure 1).
    cmd_v = 0;
    cmd_omega = R.max_rot_vel;
    return;
  }
  const vec2 goal = guide_goals[guide_active];
  const bool home_next = guide_active + 1 == guide_goals.size();
  const double dir = home_next ? -1.0 : 1.0;
  if (dir * (pose.y - goal.y) > 0) {
    cmd_v = cmd_omega = 0;
    if (++guide_active == guide_goals.size()) {
      guide_goals.clear();
      guide_session_until = t + guide_home_session;
    } else {
      guide_pause_until = full_turn_end(t);
    }
    return;
  }
  // On the way the operator weaves across the corridor (guide_weave, by default 0.45 m either
  // side of the goal's line, a 5 m wavelength, headings up to about 0.5 rad off the corridor's
  // axis), aiming 1.5 m ahead, so that the sonar net is trained on headings off the axis in
  // motion (a net that sees motion only along the axis reads a small real heading as none).
  // The last 2 m aim at the point itself. Near people it drives along the goal's line instead:
  // they step aside to pass, and a weave into the side a person stepped to would leave both
  // waiting for the other.
  bool people_near = false;
  for (const person_state& q : people)
    people_near = people_near || (dir * (q.y - pose.y) > -0.5 && std::fabs(q.y - pose.y) < 4.0);
  // Every guide_turn_every metres along the corridor (clear of the goal and of people) the
  // operator also turns the robot once around, so the sonar is seen from every heading all
  // along the corridor, not only at the delivery points.
  if (guide_turn_every > 0 && std::fabs(pose.y - guide_last_turn_y) > guide_turn_every &&
      std::fabs(goal.y - pose.y) > 2.0 && !people_near) {
    guide_last_turn_y = pose.y;
    guide_pause_until = full_turn_end(t);
    cmd_v = 0;
    cmd_omega = R.max_rot_vel;
    return;
  }
  vec2 aim = goal;
  if (std::fabs(goal.y - pose.y) > 2.0) {
    const double y_ahead = pose.y + dir * 1.5;
    const double weave = people_near ? 0.0 : std::sin(2 * pi * y_ahead / guide_weave_wavelength);
    // The weave is centred on the free stretch across the corridor there (from the goal's
    // line out to where the base would come within 5 cm of a wall) and kept inside it, so a
    // wide weave covers the corridor's width, whatever the corridor, without touching a wall.
    auto free_to = [&](double step) {
      double x = goal.x;
      while (std::fabs(x - goal.x) < 5.0 && clearance_of_walls({x + step, y_ahead}) > 0.05)
        x += step;
      return x;
    };
    const double lo = free_to(-0.05), hi = free_to(0.05);
    aim = {people_near ? goal.x
                       : std::clamp(0.5 * (lo + hi) + guide_weave_amplitude * weave, lo, hi),
           y_ahead};
  }
  const double diff = wrap_pi(std::atan2(aim.y - pose.y, aim.x - pose.x) - pose.theta);
  cmd_omega = std::clamp(1.5 * diff, -R.max_rot_vel, R.max_rot_vel);
  cmd_v = std::fabs(diff) < 0.4 ? R.max_trans_vel : 0.0;
  const vec2 ahead{std::cos(pose.theta), std::sin(pose.theta)};
  for (const person_state& q : people) {
    const vec2 d{q.x - pose.x, q.y - pose.y};
    const double along = dot(d, ahead), across = std::fabs(cross(ahead, d));
    if (along > 0 && along < R.radius + q.radius + 0.6 && across < R.radius + q.radius + 0.1)
      cmd_v = 0;
  }
}

} // namespace ces
