// The 24-sonar corridor simulator (docs/simulator.md has the model and its parameters): the
// construction of a run from a world and options, the simulated clock, and the public
// ces::simulator, whose member functions forward to the state in simulator_state.hpp.
//
// Time advances in ticks (world.timing.tick) only while the program waits for a sensor or the
// button; every scan_period a scan boundary takes the sonar scan, the odometer's reading and the
// camera frame at once. Calls that take no simulated time count towards idle_call(), so a
// program that never reads a sensor still sees time pass.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unistd.h>

#include "sim_random.hpp"
#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

simulator::impl::impl(world world_in, sim_options o) : w(std::move(world_in)), opt(std::move(o)) {
  seed = opt.seed ? *opt.seed : current_seed();
  build_geometry();
  const auto& S = w.sonar;
  cos_wall = std::cos(S.max_incidence_deg * pi / 180);
  cos_person = std::cos(S.person_max_incidence_deg * pi / 180);
  for (int j = 0; j < S.rays; ++j)
    ray_offsets.push_back(
        S.rays == 1 ? 0.0 : (-S.half_cone_deg + 2 * S.half_cone_deg * j / (S.rays - 1)) * pi / 180);
  scan_ticks = std::llround(w.timing.scan_period / w.timing.tick);
  if (opt.time_limit < 0 || !std::isfinite(opt.time_limit))
    throw error(fmt::format("the simulated time limit {} must be >= 0", opt.time_limit));
  if (opt.time_limit > 0)
    limit_ticks = static_cast<std::int64_t>(std::ceil(opt.time_limit / w.timing.tick - 1e-9));

  rng_sonar = make_engine(seed, stream_sonar);
  rng_odom = make_engine(seed, stream_odometry);
  rng_people = make_engine(seed, stream_people);
  rng_dispatch = make_engine(seed, stream_dispatcher);
  std::mt19937_64 rs = make_engine(seed, stream_start);
  pose = w.home;
  pose.x += uniform(rs, -w.start_jitter_xy, w.start_jitter_xy);
  pose.y += uniform(rs, -w.start_jitter_xy, w.start_jitter_xy);
  pose.theta = wrap_2pi(pose.theta + uniform(rs, -w.start_jitter_theta, w.start_jitter_theta));
  const auto& O = w.odometry;
  bias.trans_scale = 1 + sign(rs) * uniform(rs, 0.5, 1.0) * O.trans_bias;
  bias.rot_scale = 1 + sign(rs) * uniform(rs, 0.5, 1.0) * O.rot_bias;
  bias.drift_per_m = sign(rs) * uniform(rs, 0.5, 1.0) * O.drift;
  boundary_pose = pose;
  odom_pose = pose; // the odometer starts where the robot is
  next_spawn = people_interval() * 0.25;

  progress_on = opt.progress == sim_options::progress_mode::always ||
                (opt.progress == sim_options::progress_mode::automatic && ::isatty(2));
  open_trace();
  configure_guide();
  update_near(true);
  update_dispatcher();
  boundary(); // scan, odometry reading and frame 0 at t = 0
}

void simulator::impl::run_until(std::int64_t target) {
  check_time();
  if (limit_ticks >= 0 && target > limit_ticks) {
    while (tick < limit_ticks) step();
    is_time_up = true;
    throw time_up();
  }
  while (tick < target) step();
  idle_calls = 0;
}

void simulator::impl::await_reading(std::int64_t taken, std::int64_t read) {
  if (taken == read)
    run_until(next_boundary());
  else
    check_time();
}

// A call that takes no simulated time; a program that never reads a sensor still sees
// time pass (one tick per call after a million such calls in a row).
void simulator::impl::idle_call() {
  check_time();
  if (++idle_calls > 1000000) run_until(tick + 1);
}

// A scan boundary: the hourly memory figures, the odometer's reading, the sonar scan, the
// camera frame and the trace line.
void simulator::impl::boundary() {
  note_hourly_memory(now(), st);
  read_odometer();
  update_near(false);
  const auto z = expected();
  for (std::size_t k = 0; k < sonar_count; ++k) scan[k] = noisy(z[k]) * 100;
  ++scan_id;
  ++st.scans;
  frame_gesture = visible_gesture();
  if (trace) trace_boundary();
  if (progress_on && (scan_id & 15) == 0) progress();
}

// ---------------------------------------------------------------------------------------------

simulator::simulator(world w, sim_options o)
    : p_(std::make_unique<impl>(std::move(w), std::move(o))) {}
simulator::~simulator() = default;

void simulator::get_sonar(std::span<double, sonar_count> ranges_cm) {
  impl& m = *p_;
  m.await_reading(m.scan_id, m.scan_read);
  std::copy(m.scan.begin(), m.scan.end(), ranges_cm.begin());
  m.scan_read = m.scan_id;
}

odometry_reading simulator::get_odometry() {
  impl& m = *p_;
  m.await_reading(m.odom_id, m.odom_read);
  odometry_reading r{m.unread_rot, m.unread_trans * 100};
  m.unread_rot = m.unread_trans = 0;
  m.odom_read = m.odom_id;
  return r;
}

void simulator::get_image(std::span<double, image_pixels> pixels) {
  impl& m = *p_;
  m.await_reading(m.scan_id, m.frame_read);
  m.flush_gesture();
  m.frame_read = m.scan_id;
  m.image_gesture = m.frame_gesture;
  std::mt19937_64 e = make_engine(m.seed, stream_camera, static_cast<std::uint64_t>(m.scan_id));
  render_image(m.w.camera, m.frame_gesture, e, pixels);
}

void simulator::set_velocity(double trans_cm_s, double rot_rad_s) {
  impl& m = *p_;
  m.idle_call();
  if (!std::isfinite(trans_cm_s) || !std::isfinite(rot_rad_s))
    throw error(fmt::format("SETVEL({}, {}): velocities must be finite", trans_cm_s, rot_rad_s));
  const double v = std::clamp(trans_cm_s / 100, -m.w.robot.max_trans_vel, m.w.robot.max_trans_vel);
  const double omega = std::clamp(rot_rad_s, -m.w.robot.max_rot_vel, m.w.robot.max_rot_vel);
  if (m.guided) { // the operator drives: the program's command is recorded, not executed
    m.prog_v = v;
    m.prog_omega = omega;
    return;
  }
  m.cmd_v = v;
  m.cmd_omega = omega;
}

void simulator::horn() {
  p_->idle_call();
  p_->horn();
}

bool simulator::get_button() {
  impl& m = *p_;
  m.run_until(m.tick + 1);
  if (!m.pressed) return false;
  m.pressed = false;
  return true;
}

double simulator::target(target_channel c) {
  impl& m = *p_;
  m.idle_call();
  const int g = m.current_image_class();
  switch (c) {
  case target_channel::x:
    return m.pose.x * 100;
  case target_channel::y:
    return m.pose.y * 100;
  case target_channel::theta:
    return wrap_2pi(m.pose.theta);
  case target_channel::alpha: {
    double a = std::fmod(wrap_2pi(m.pose.theta), pi);
    return a >= pi ? 0.0 : a;
  }
  case target_channel::gesture_left:
    return g > 0 && (g & 1) ? 1.0 : 0.0;
  case target_channel::gesture_right:
    return g > 0 && (g & 2) ? 1.0 : 0.0;
  case target_channel::gesture:
    return g > 0 ? g : 0;
  }
  return 0;
}

robot_constants simulator::constants() const {
  return p_->w.constants();
}
double simulator::time() const {
  return p_->now();
}

void simulator::note_target(std::string_view name, target_channel, double value) {
  if (p_->trace) p_->line_targets[std::string(name)] = value;
}

void simulator::note_estimate(target_channel c, double est, double truth) {
  p_->note_estimate(c, est, truth);
}

void simulator::note_trace_values(std::string_view name, std::span<const double> values) {
  if (p_->trace) p_->line_values[std::string(name)].assign(values.begin(), values.end());
}

void simulator::note_unattributed_train() {
  ++p_->st.unattributed_train;
}

void simulator::finish() {
  p_->finish();
}

const world& simulator::get_world() const {
  return p_->w;
}
const sim_options& simulator::options() const {
  return p_->opt;
}
std::uint64_t simulator::seed() const {
  return p_->seed;
}
pose2 simulator::true_pose() const {
  return p_->pose;
}
pose2 simulator::odometry_pose() const {
  return p_->odom_pose;
}

void simulator::set_pose(pose2 p) {
  impl& m = *p_;
  m.pose = p;
  m.pose.theta = wrap_2pi(p.theta);
  m.boundary_pose = m.pose;
  m.rot_acc = 0;
  m.contact = false;
  m.update_near(true);
}

vec2 simulator::true_velocity() const {
  return {p_->v, p_->omega};
}

void simulator::advance(double seconds) {
  impl& m = *p_;
  m.run_until(m.tick + static_cast<std::int64_t>(std::ceil(seconds / m.w.timing.tick - 1e-9)));
}

std::array<double, sonar_count> simulator::expected_ranges() const {
  const_cast<impl&>(*p_).update_near(false);
  return p_->expected();
}

double simulator::noisy_range(double expected_m) {
  return p_->noisy(expected_m);
}
simulator::odometry_bias simulator::bias() const {
  return p_->bias;
}
std::vector<person_state>& simulator::people() {
  return p_->people;
}
int simulator::visible_gesture() const {
  return p_->visible_gesture();
}
bool simulator::at_home() const {
  return p_->at_home();
}
double simulator::clearance() const {
  return p_->clearance_at({p_->pose.x, p_->pose.y});
}
const sim_stats& simulator::stats() const {
  return p_->st;
}
std::string simulator::report_json() const {
  return p_->report();
}

sim_options& default_sim_options() {
  static sim_options o; // the options of the process's default simulator (its command line)
  return o;
}

simulator* current_simulator() {
  return has_robot() ? dynamic_cast<simulator*>(&current_robot()) : nullptr;
}

} // namespace ces
