// The simulator's motion (docs/simulator.md, "The robot", "Odometry"): one physics tick (the
// commanded velocities reached within the acceleration limits, the arc driven, a bisected stop
// at the first contact with a wall or a person), the clearance that decides a collision, and the
// odometer's reading at each scan boundary: the true motion since the last reading, decomposed
// as rot1, trans, rot2, with the sample-motion-model noise and the run's biases.
#include <ces/sim.hpp>

#include <algorithm>
#include <cmath>

#include "sim_random.hpp"
#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

void simulator::impl::step() {
  const double dt = w.timing.tick;
  const auto& R = w.robot;
  if (guided) guide();
  v += std::clamp(cmd_v - v, -R.max_trans_acc * dt, R.max_trans_acc * dt);
  omega += std::clamp(cmd_omega - omega, -R.max_rot_acc * dt, R.max_rot_acc * dt);
  const double dth = omega * dt;
  const double chord = std::fabs(dth) > 1e-9 ? v * dt * std::sin(dth / 2) / (dth / 2) : v * dt;
  const double dir = pose.theta + dth / 2;
  auto at = [&](double f) {
    return vec2{pose.x + f * chord * std::cos(dir), pose.y + f * chord * std::sin(dir)};
  };
  double f = 1;
  if (chord != 0 && overlaps(at(1))) {
    double lo = 0, hi = 1;
    for (int i = 0; i < 14; ++i) {
      const double mid = (lo + hi) / 2;
      (overlaps(at(mid)) ? hi : lo) = mid;
    }
    f = lo;
    const vec2 p = at(f);
    pose.x = p.x;
    pose.y = p.y;
    pose.theta = wrap_2pi(pose.theta + f * dth);
    rot_acc += f * dth;
    st.distance_m += f * std::fabs(chord);
    collide();
  } else {
    const vec2 p = at(1);
    pose.x = p.x;
    pose.y = p.y;
    pose.theta = wrap_2pi(pose.theta + dth);
    rot_acc += dth;
    st.distance_m += std::fabs(chord);
  }
  update_people(dt);
  const double c = clearance_at({pose.x, pose.y});
  if (c < 0)
    collide(); // a person who does not look (tests) walked into the robot
  else if (contact && c > 0.02)
    contact = false;
  ++tick;
  update_dispatcher();
  if (press_tick >= 0 && tick >= press_tick) {
    pressed = true;
    press_tick = -1;
    ++st.button_presses;
  }
  if (tick % scan_ticks == 0) boundary();
}

double simulator::impl::clearance_at(vec2 c) const {
  double m = inf;
  for (int i : near) m = std::min(m, distance_to_segment(c, segs[i]) - w.robot.radius);
  for (const person_state& p : people)
    m = std::min(m, std::hypot(c.x - p.x, c.y - p.y) - w.robot.radius - p.radius);
  return m;
}

// The same for the walls alone, anywhere in the world (not only near the robot).
double simulator::impl::clearance_of_walls(vec2 c) const {
  double m = inf;
  for (const segment& s : segs) m = std::min(m, distance_to_segment(c, s) - w.robot.radius);
  return m;
}

void simulator::impl::collide() {
  if (!contact) ++st.collisions;
  contact = true;
  v = omega = cmd_v = cmd_omega = 0; // the bumper stops the robot
}

// The odometer: the true motion since the last reading, decomposed as rot1, trans, rot2.
void simulator::impl::read_odometer() {
  const auto& O = w.odometry;
  const double dx = pose.x - boundary_pose.x, dy = pose.y - boundary_pose.y;
  double trans = std::hypot(dx, dy), rot1 = 0;
  if (trans > 1e-12) {
    rot1 = wrap_pi(std::atan2(dy, dx) - boundary_pose.theta);
    if (std::fabs(rot1) > pi / 2) { // backwards
      trans = -trans;
      rot1 = wrap_pi(rot1 + pi);
    }
  }
  const double rot2 = rot_acc - rot1;
  const double n1 = normal(rng_odom), n2 = normal(rng_odom), n3 = normal(rng_odom);
  const double s_rot1 = std::sqrt(O.alpha1 * rot1 * rot1 + O.alpha2 * trans * trans);
  const double s_trans =
      std::sqrt(O.alpha3 * trans * trans + O.alpha4 * (rot1 * rot1 + rot2 * rot2));
  const double s_rot2 = std::sqrt(O.alpha1 * rot2 * rot2 + O.alpha2 * trans * trans);
  const double o_rot1 = rot1 * bias.rot_scale + s_rot1 * n1;
  const double o_trans = trans * bias.trans_scale + s_trans * n2;
  const double o_rot2 = rot2 * bias.rot_scale + s_rot2 * n3 + bias.drift_per_m * std::fabs(trans);
  odom_pose.theta += o_rot1;
  odom_pose.x += o_trans * std::cos(odom_pose.theta);
  odom_pose.y += o_trans * std::sin(odom_pose.theta);
  odom_pose.theta = wrap_2pi(odom_pose.theta + o_rot2);
  last_rotation = o_rot1 + o_rot2;
  last_transl = o_trans;
  unread_rot += last_rotation;
  unread_trans += o_trans;
  boundary_pose = pose;
  rot_acc = 0;
  ++odom_id;
}

} // namespace ces
