// The log robot's trace, format v1 with robot "log" (docs/trace-format.md, "A log's trace"): the
// header with the map (its grid run-length encoded) and the run's plan, one line per step of the
// plan (the log's reference pose as the truth, the noisy odometry, the published estimate and
// its error, the watched variables, the events: the start, the carry of a kidnapped run, the
// recoveries, the core's resamplings and multiply fallbacks) and the closing line.
//
// Invariant: nothing here draws a random number or changes the run: with and without --trace a
// run's estimates are the same (the mcl tests compare them). A line opens when next() hands out
// its step and closes at the following next(): its watched variables are read then, after the
// program's whole cycle (the recovery included).
#include <ces/atomic_file.hpp>
#include <ces/core_events.hpp>
#include <ces/laser_robot.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iterator>

#include "robot/trace_json.hpp"

namespace ces {

namespace {

void put_pose(std::string& buf, const pose2d& p) {
  detail::put_numbers(buf, {p.x, p.y, p.theta});
}

} // namespace

std::string log_laser_robot::trace_header() const {
  nlohmann::ordered_json h;
  h["format"] = "ces-trace";
  h["version"] = 1;
  h["program"] = program_;
  h["robot"] = "log";
  h["seed"] = plan_->seed;
  h["units"] = {{"length", "m"}, {"angle", "rad"}, {"time", "s"}};
  nlohmann::ordered_json run;
  run["log"] = log_->path;
  run["mode"] = std::string(mcl_mode_name(plan_->mode));
  run["steps"] = plan_->steps.size();
  run["particles"] = settings_.particles;
  run["odom_noise"] = plan_->alphas;
  if (plan_->mode == mcl_mode::kidnapped) run["kidnap_step"] = plan_->kidnap_step;
  h["run"] = std::move(run);
  // The grid row by row from the bottom (cell (0, 0) first), as [value, count, value, count, ...].
  nlohmann::ordered_json m;
  m["resolution"] = map_.resolution;
  m["origin"] = {map_.origin.x, map_.origin.y, map_.origin.theta};
  m["width"] = map_.width;
  m["height"] = map_.height;
  std::vector<int> rle;
  for (std::size_t i = 0; i < map_.cells.size();) {
    std::size_t j = i;
    while (j < map_.cells.size() && map_.cells[j] == map_.cells[i]) ++j;
    rle.push_back(map_.cells[i]);
    rle.push_back(int(j - i));
    i = j;
  }
  m["cells_rle"] = std::move(rle);
  h["map"] = std::move(m);
  return h.dump() + "\n";
}

void log_laser_robot::open_line(const mcl_step& step) {
  const core_event_counts c = core_events();
  line_ = trace_line{true, {}, {}, c.resamples, c.multiply_fallbacks};
  const std::size_t cycle = lines_++;
  if (trace_path_.empty()) return;
  std::string& b = line_.head;
  b = "{\"t\":";
  detail::put_number(b, step.time);
  fmt::format_to(std::back_inserter(b), ",\"scan\":{},\"cycle\":{},\"pose\":", step.scan, cycle);
  put_pose(b, step.reference);
  b += ",\"odom_pose\":";
  put_pose(b, step.odometry);
  if (step.kidnapped) {
    line_.events += "{\"kind\":\"kidnap\",\"t\":";
    detail::put_number(line_.events, step.time);
    line_.events += ",\"pose\":";
    put_pose(line_.events, step.reference);
    line_.events += '}';
  }
}

void log_laser_robot::note_restart(const relocalization& r) {
  if (trace_path_.empty() || !line_.open) return;
  std::string& e = line_.events;
  if (!e.empty()) e += ',';
  e += "{\"kind\":\"restart\",\"t\":";
  detail::put_number(e, plan_->steps[next_step_ - 1].time);
  e += r.what == relocalization::kind::global ? ",\"what\":\"global\""
                                              : ",\"what\":\"pose\",\"pose\":";
  if (r.what == relocalization::kind::pose) put_pose(e, r.mean);
  e += '}';
}

void log_laser_robot::note_estimate(const pose2d& estimate, const pose2d& reference) {
  if (trace_path_.empty() || !line_.open) return;
  std::string& b = line_.head;
  b += ",\"estimate\":";
  put_pose(b, estimate);
  b += ",\"error_m\":";
  detail::put_number(b, std::hypot(estimate.x - reference.x, estimate.y - reference.y));
}

void log_laser_robot::note_recovery(double share) {
  if (trace_path_.empty() || !line_.open) return;
  std::string& e = line_.events;
  if (!e.empty()) e += ',';
  e += "{\"kind\":\"recovery\",\"t\":";
  detail::put_number(e, plan_->steps[next_step_ - 1].time);
  e += ",\"share\":";
  detail::put_number(e, share);
  e += '}';
}

void log_laser_robot::close_line() {
  if (!line_.open) return;
  line_.open = false;
  if (trace_path_.empty()) return;
  std::string& b = trace_;
  b += line_.head;
  b += ",\"probs\":";
  detail::put_watched_probs(b);
  b += ",\"events\":[";
  b += line_.events;
  const core_event_counts c = core_events();
  const double t = plan_->steps[next_step_ - 1].time;
  bool first = line_.events.empty();
  auto counted = [&](const char* kind, std::uint64_t n) {
    if (!n) return;
    fmt::format_to(std::back_inserter(b), "{}{{\"kind\":\"{}\",\"t\":", first ? "" : ",", kind);
    detail::put_number(b, t);
    fmt::format_to(std::back_inserter(b), ",\"count\":{}}}", n);
    first = false;
  };
  counted("resample", c.resamples - line_.resamples);
  counted("multiply_fallback", c.multiply_fallbacks - line_.fallbacks);
  b += "],\"losses\":{}}\n";
}

void log_laser_robot::write_trace() {
  if (trace_path_.empty() || written_) return;
  written_ = true;
  trace_ += fmt::format("{{\"end\":true,\"cycles\":{}}}\n", lines_);
  detail::atomic_write_file(trace_path_, fmt::format("cannot write the trace '{}'", trace_path_),
                            "trace", trace_);
}

} // namespace ces
