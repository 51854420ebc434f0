// The laser robot of a recorded log: an mcl_plan's steps handed out in order, the estimates
// scored against the plan's reference poses. No ROS, no clock: the log is the whole world, so
// a run on it can be recorded and replayed (docs/debugging.md): its state is the step it is at,
// the estimates so far and the trace line in progress (log_trace.cpp writes the trace).
//
// Invariant: next_step_ readings have been handed out; the scorer holds one estimate per reading
// published; a snapshot's bytes are written field by field (equal states, equal bytes).
#include <ces/core_events.hpp>
#include <ces/error.hpp>
#include <ces/laser_robot.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>

#include <cstring>
#include <utility>

#include "kernels/fnv1a.hpp"
#include "robot/trace_json.hpp"

namespace ces {

namespace {

template <class T>
void put(std::string& out, const T& v) {
  static_assert(std::is_arithmetic_v<T>);
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put(std::string& out, const pose2d& p) {
  put(out, p.x), put(out, p.y), put(out, p.theta);
}
void put(std::string& out, const std::string& s) {
  put(out, std::uint64_t{s.size()});
  out += s;
}

struct reader {
  std::string_view& in;
  void raw(void* p, std::size_t n) {
    if (in.size() < n) throw error("a snapshot's log robot state is truncated");
    std::memcpy(p, in.data(), n);
    in.remove_prefix(n);
  }
  template <class T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    T v{};
    raw(&v, sizeof v);
    return v;
  }
  pose2d pose() {
    pose2d p;
    p.x = get<double>(), p.y = get<double>(), p.theta = get<double>();
    return p;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    if (n > in.size()) throw error("a snapshot's log robot state is truncated");
    std::string s(in.substr(0, n));
    in.remove_prefix(n);
    return s;
  }
};

} // namespace

// What the run plays, as text (a snapshot of another log, mode, noise, particle count or map is
// refused with it): the program flags that set these are not part of the replay's identity.
std::string log_laser_robot::run_identity() const {
  const odometry_alphas& a = plan_->alphas;
  const odometry_alphas& f = settings_.alphas;
  return fmt::format(
      "log '{}', mode {}, {} steps, seed {}, odometry noise {},{},{},{}, filter "
      "noise {},{},{},{}, {} particles, map {} x {} cells of {} m, cells hash {:016x}",
      log_->path, mcl_mode_name(plan_->mode), plan_->steps.size(), plan_->seed, a[0], a[1], a[2],
      a[3], f[0], f[1], f[2], f[3], settings_.particles, map_.width, map_.height, map_.resolution,
      detail::fnv1a64_bytes(detail::fnv1a64_basis, map_.cells.data(), map_.cells.size()));
}

log_laser_robot::log_laser_robot(const carmen_log& log, const mcl_plan& plan, occupancy_grid map,
                                 laser_filter_settings settings)
    : log_(&log), plan_(&plan), map_(std::move(map)), settings_(settings), scorer_(plan),
      trace_path_(default_sim_options().trace_path),
      program_(default_sim_options().program_name.empty() ? "program"
                                                          : default_sim_options().program_name) {
  if (!trace_path_.empty()) {
    detail::claim_trace();
    trace_ = trace_header();
  }
}

std::optional<relocalization> log_laser_robot::take_relocalization() {
  if (started_) return std::nullopt; // a log asks for one start, never again
  started_ = true;
  relocalization r;
  if (plan_->mode == mcl_mode::tracking) {
    r.what = relocalization::kind::pose;
    r.mean = plan_->start;
  } else {
    r.what = relocalization::kind::global;
  }
  note_restart(r);
  return r;
}

std::optional<laser_reading> log_laser_robot::next() {
  close_line();
  if (next_step_ == plan_->steps.size()) {
    write_trace(); // the log's end is the run's
    return std::nullopt;
  }
  const mcl_step& step = plan_->steps[next_step_++];
  open_line(step);
  return laser_reading{step.time, log_->scans[step.scan].scan, pose2d{}, step.odometry};
}

void log_laser_robot::publish(const laser_estimate& e) {
  if (scorer_.estimates().size() + 1 != next_step_)
    throw error("log_laser_robot: one estimate per reading, after it");
  scorer_.add(e.mean);
  note_estimate(e.mean, plan_->steps[next_step_ - 1].reference);
}

double log_laser_robot::time() const {
  const std::vector<mcl_step>& s = plan_->steps;
  if (s.empty()) return 0.0;
  return next_step_ < s.size() ? s[next_step_].time : s.back().time;
}

// What: the plan it plays (to refuse another log's snapshot), the step, the start, the
// estimates (the digest: their count and the last, which the course depends on) and, outside
// the digest, the trace line in progress.
void log_laser_robot::save_state(std::string& out, bool digest) const {
  if (!digest) put(out, run_identity());
  put(out, std::uint64_t{next_step_});
  put(out, std::uint8_t{started_});
  const std::vector<pose2d>& est = scorer_.estimates();
  put(out, std::uint64_t{est.size()});
  if (digest) {
    if (!est.empty()) put(out, est.back());
    return;
  }
  for (const pose2d& p : est) put(out, p);
  put(out, std::uint64_t{lines_});
  put(out, std::uint8_t{line_.open});
  put(out, line_.head);
  put(out, line_.events);
}

void log_laser_robot::load_state(std::string_view& in) {
  reader r{in};
  if (const std::string recorded = r.text(), here = run_identity(); recorded != here)
    throw error(fmt::format("the snapshot is of another run on a log ({}), this run is {}: a "
                            "replay needs the recorded run's --log, --map, --mode, --particles, "
                            "--odom-noise and --filter-noise",
                            recorded, here));
  const std::size_t steps = plan_->steps.size();
  next_step_ = r.get<std::uint64_t>();
  started_ = r.get<std::uint8_t>() != 0;
  const auto n = r.get<std::uint64_t>();
  if (next_step_ > steps || n > next_step_)
    throw error("a snapshot's log robot state is malformed: past the plan's end");
  scorer_ = mcl_scorer(*plan_);
  for (std::uint64_t k = 0; k < n; ++k) scorer_.add(r.pose());
  lines_ = r.get<std::uint64_t>();
  line_.open = r.get<std::uint8_t>() != 0;
  line_.head = r.text();
  line_.events = r.text();
  // The line open at the snapshot began in the recorded process (its core events partly there):
  // the replay's trace starts with the first line that opens after the snapshot; its header stays.
  line_ = trace_line{};
  if (!trace_path_.empty()) trace_ = trace_header();
}

void log_laser_robot::stop_replay() {
  // The stop is at the top of a cycle: the line of the cycle before is complete.
  close_line();
  write_trace();
}

} // namespace ces
