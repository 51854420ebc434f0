// What a simulator run leaves behind (docs/simulator.md, "The report"; docs/trace-format.md):
// the errors of the program's estimates against the truths, the progress line, the trace (a
// header line, one JSON line per scan: the true and odometric pose, velocities, sonar, people,
// gesture, the cycle's targets, estimates and values, and format v1's additions from
// trace_v1.cpp; a closing line) written atomically, and the report (spec §6's keys and more).
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>

#include "sim_random.hpp"
#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

namespace {

using ordered_json = nlohmann::ordered_json;

ordered_json number_or_null(bool have, double v) {
  return have ? ordered_json(v) : ordered_json(nullptr);
}

struct report_context {
  std::uint64_t seed = 0;
  std::string world_name;
  double time_limit = 0;
  bool training = false;
  std::string guide = "off"; // off, on (the operator drives), hold (kept at home)
  const std::deque<simulator::impl::request_record>* requests = nullptr; // none: an empty run
  simulator::impl::settled_requests settled;
};

// The dispatcher's requests still itemised, one object each: when the arm went up, the gesture,
// when the robot left home with it, and each piece's delivery point, delivery time and error
// (null: not delivered). With `requests_settled` they are the same mail as the totals above.
ordered_json requests_json(const std::deque<simulator::impl::request_record>* requests) {
  ordered_json list = ordered_json::array();
  if (!requests) return list;
  static constexpr const char* gestures[] = {"none", "left", "right", "both"};
  for (const auto& r : *requests) {
    ordered_json o;
    o["t_s"] = r.t;
    o["gesture"] = gestures[r.cls];
    o["taken_s"] = number_or_null(r.taken >= 0, r.taken);
    ordered_json pieces = ordered_json::array();
    const std::vector<int> points = simulator::impl::locations(r.cls);
    for (std::size_t k = 0; k < points.size(); ++k) {
      ordered_json p;
      p["to"] = points[k] == 0 ? "A" : "B";
      p["delivered_s"] = number_or_null(r.delivered[k] >= 0, r.delivered[k]);
      p["error_m"] = number_or_null(r.delivered[k] >= 0, r.error_m[k]);
      pieces.push_back(std::move(p));
    }
    o["pieces"] = std::move(pieces);
    list.push_back(std::move(o));
  }
  return list;
}

std::string report_text(const sim_stats& s, const report_context& c) {
  ordered_json j;
  j["sim_seconds"] = s.sim_seconds;
  j["wall_seconds"] = s.wall_seconds;
  j["deliveries_requested"] = s.deliveries_requested;
  j["deliveries_completed"] = s.deliveries_completed;
  j["wrong_location"] = s.wrong_location;
  j["collisions"] = s.collisions;
  const bool have_pos = s.n_x + s.n_y > 0;
  const double pos_mse = (s.n_x ? s.sq_x / s.n_x : 0.0) + (s.n_y ? s.sq_y / s.n_y : 0.0);
  j["position_rmse_m"] = number_or_null(have_pos, std::sqrt(pos_mse));
  j["position_error_max_m"] = number_or_null(s.position_error_max_m >= 0, s.position_error_max_m);
  double dmax = 0;
  for (double e : s.delivery_errors_m) dmax = std::max(dmax, e);
  j["delivery_error_max_m"] = number_or_null(!s.delivery_errors_m.empty(), dmax);
  const bool have_theta = s.n_theta > 0, have_alpha = s.n_alpha > 0;
  const double theta_rmse = have_theta ? std::sqrt(s.sq_theta / s.n_theta) : 0.0;
  const double alpha_rmse = have_alpha ? std::sqrt(s.sq_alpha / s.n_alpha) : 0.0;
  j["orientation_rmse_rad"] =
      number_or_null(have_theta || have_alpha, have_theta ? theta_rmse : alpha_rmse);
  j["gesture_test_examples"] = s.gesture_examples;
  j["gesture_error_rate"] = number_or_null(
      s.gesture_examples > 0,
      s.gesture_examples ? double(s.gesture_errors) / double(s.gesture_examples) : 0.0);
  // Beyond spec §6's keys.
  j["orientation_source"] = have_theta ? "theta" : have_alpha ? "alpha" : "none";
  j["theta_rmse_rad"] = number_or_null(have_theta, theta_rmse);
  j["alpha_rmse_rad"] = number_or_null(have_alpha, alpha_rmse);
  j["position_samples"] = std::max(s.n_x, s.n_y);
  j["delivery_errors_m"] = s.delivery_errors_m;
  j["gesture_errors"] = s.gesture_errors;
  j["gesture_blank_examples"] = s.gesture_blank_examples;
  j["gesture_blank_errors"] = s.gesture_blank_errors;
  j["unattributed_train_calls"] = s.unattributed_train;
  j["horns"] = s.horns;
  j["button_presses"] = s.button_presses;
  j["scans"] = s.scans;
  j["people_entered"] = s.people_entered;
  j["distance_m"] = s.distance_m;
  j["odometry_final_error_m"] = s.odometry_final_error_m;
  j["peak_rss_mib_by_hour"] = s.peak_rss_mib_by_hour;
  j["heap_in_use_mib_by_hour"] = s.heap_in_use_mib_by_hour;
  j["real_time_factor"] = s.wall_seconds > 0 ? s.sim_seconds / s.wall_seconds : 0.0;
  j["seed"] = c.seed;
  j["training"] = c.training;
  j["guide"] = c.guide;
  j["world"] = c.world_name;
  j["time_limit_s"] = c.time_limit;
  ordered_json settled;
  settled["requests"] = c.settled.requests;
  settled["pieces"] = c.settled.pieces;
  settled["delivered"] = c.settled.delivered;
  settled["last_t_s"] = number_or_null(c.settled.last_t >= 0, c.settled.last_t);
  j["requests_settled"] = std::move(settled);
  j["requests"] = requests_json(c.requests);
  return j.dump(2) + "\n";
}

} // namespace

std::string empty_report_json() {
  report_context c;
  c.seed = current_seed();
  c.world_name = "none (no robot was used)";
  c.time_limit = default_sim_options().time_limit;
  c.training = training();
  return report_text(sim_stats{}, c);
}

// The trace file's temporary, created at the start of the run (so that an unwritable path fails
// before the program runs) and put in place by finish().
void simulator::impl::open_trace() {
  if (opt.trace_path.empty()) return;
  trace = std::make_unique<detail::atomic_file>(
      opt.trace_path, fmt::format("cannot write the trace file '{}'", opt.trace_path),
      "trace file");
  trace->sink().buffer() += trace_header();
}

void simulator::impl::progress() {
  const auto t = std::chrono::steady_clock::now();
  const double since_start = std::chrono::duration<double>(t - wall_start).count();
  if (since_start < 2.0 || std::chrono::duration<double>(t - last_progress).count() < 0.5) return;
  last_progress = t;
  progress_printed = true;
  const double s = now();
  std::fprintf(
      stderr,
      "\r[ces sim] %.0f%s s simulated, %.0fx real time, deliveries %ld/%ld, collisions %ld   ", s,
      opt.time_limit > 0 ? fmt::format(" / {:.0f}", opt.time_limit).c_str() : "", s / since_start,
      st.deliveries_completed, st.deliveries_requested, st.collisions);
  std::fflush(stderr);
}

void simulator::impl::trace_boundary() {
  close_line();
  head.clear();
  auto out = std::back_inserter(head);
  fmt::format_to(out, "{{\"t\":{:.2f},\"scan\":{},\"pose\":[{:.3f},{:.3f},{:.5f}],", now(), scan_id,
                 pose.x * 100, pose.y * 100, pose.theta);
  fmt::format_to(out, "\"odom_pose\":[{:.3f},{:.3f},{:.5f}],\"odom\":[{:.6f},{:.4f}],",
                 odom_pose.x * 100, odom_pose.y * 100, odom_pose.theta, last_rotation,
                 last_transl * 100);
  fmt::format_to(out, "\"vel\":[{:.3f},{:.4f}],\"cmd\":[{:.3f},{:.4f}],\"sonar\":[", v * 100, omega,
                 cmd_v * 100, cmd_omega);
  for (std::size_t k = 0; k < sonar_count; ++k)
    fmt::format_to(out, "{}{:.1f}", k ? "," : "", scan[k]);
  fmt::format_to(out, "],\"people\":[");
  for (std::size_t k = 0; k < people.size(); ++k)
    fmt::format_to(out, "{}[{:.1f},{:.1f}]", k ? "," : "", people[k].x * 100, people[k].y * 100);
  fmt::format_to(out, "],\"gesture\":{},\"at_home\":{},\"collisions\":{},\"deliveries\":{}",
                 frame_gesture, at_home() ? "true" : "false", st.collisions,
                 st.deliveries_completed);
  line_open = true;
  mark_trace_cycle();
}

void simulator::impl::close_line() {
  if (!line_open) return;
  line_open = false;
  std::string& buf = trace->sink().buffer();
  buf += head;
  auto out = std::back_inserter(buf);
  fmt::format_to(out, ",\"targets\":{{");
  bool first = true;
  for (const auto& [k, val] : line_targets) {
    fmt::format_to(out, "{}{}:{}", first ? "" : ",", ordered_json(k).dump(), val);
    first = false;
  }
  fmt::format_to(out, "}},\"estimates\":{{");
  first = true;
  for (const auto& [k, ev] : line_estimates) {
    fmt::format_to(out, "{}\"{}\":[{},{}]", first ? "" : ",", k, ev.first, ev.second);
    first = false;
  }
  fmt::format_to(out, "}},\"values\":{{");
  first = true;
  for (const auto& [k, vals] : line_values) {
    fmt::format_to(out, "{}{}:[", first ? "" : ",", ordered_json(k).dump());
    for (std::size_t i = 0; i < vals.size(); ++i)
      fmt::format_to(out, "{}{}", i ? "," : "", vals[i]);
    buf += ']';
    first = false;
  }
  buf += '}';
  trace_cycle_tail(buf);
  buf += "}\n";
  line_targets.clear();
  line_estimates.clear();
  line_values.clear();
  trace->sink().maybe_flush();
}

void simulator::impl::flush_gesture() {
  if (!gacc.any) return;
  if (gacc.person) {
    ++st.gesture_examples;
    st.gesture_errors += gacc.wrong;
  } else {
    ++st.gesture_blank_examples;
    st.gesture_blank_errors += gacc.wrong;
  }
  gacc = {};
}

// The error of an estimate against the truth, into the report's figures and the trace line.
void simulator::impl::note_estimate(target_channel c, double est, double truth) {
  if (!std::isfinite(est))
    throw error(fmt::format("the estimate of {} is {}", channel_name(c), est));
  switch (c) {
  case target_channel::x: {
    const double e = (est - truth) / 100;
    st.sq_x += e * e;
    ++st.n_x;
    note_position_error(0, e);
    break;
  }
  case target_channel::y: {
    const double e = (est - truth) / 100;
    st.sq_y += e * e;
    ++st.n_y;
    note_position_error(1, e);
    break;
  }
  case target_channel::theta: {
    const double e = wrap_pi(est - truth);
    st.sq_theta += e * e;
    ++st.n_theta;
    break;
  }
  case target_channel::alpha: {
    const double e = wrap_half(est - truth);
    st.sq_alpha += e * e;
    ++st.n_alpha;
    break;
  }
  case target_channel::gesture_left:
  case target_channel::gesture_right:
  case target_channel::gesture: {
    const bool wrong = c == target_channel::gesture ? std::lround(est) != std::lround(truth)
                                                    : (est > 0.5) != (truth > 0.5);
    gacc.any = true;
    gacc.wrong = gacc.wrong || wrong;
    gacc.person = current_image_class() >= 0;
    break;
  }
  }
  if (trace) line_estimates[std::string(channel_name(c))] = {est, truth};
}

void simulator::impl::note_position_error(int axis, double e) {
  if (position_scan != st.scans) {
    position_scan = st.scans;
    position_have[0] = position_have[1] = false;
  }
  position_error[axis] = e;
  position_have[axis] = true;
  if (position_have[0] && position_have[1] && now() > 10.0)
    st.position_error_max_m =
        std::max(st.position_error_max_m, std::hypot(position_error[0], position_error[1]));
}

void simulator::impl::finish() {
  if (finished) return;
  finished = true;
  flush_gesture();
  st.sim_seconds = now();
  st.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  st.odometry_final_error_m = std::hypot(odom_pose.x - pose.x, odom_pose.y - pose.y);
  if (progress_printed) {
    progress_printed = false;
    std::fprintf(stderr, "\n");
  }
  if (trace) {
    close_line();
    trace->sink().buffer() += trace_end();
    // Once finished the run has no trace, also when putting it in place fails.
    const std::unique_ptr<detail::atomic_file> file = std::move(trace);
    file->commit();
  }
  if (!opt.report_path.empty())
    detail::atomic_write_file(opt.report_path,
                              fmt::format("cannot write the report '{}'", opt.report_path),
                              "report", report());
}

std::string simulator::impl::report() const {
  sim_stats s = st;
  if (!finished) {
    s.sim_seconds = now();
    s.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    s.odometry_final_error_m = std::hypot(odom_pose.x - pose.x, odom_pose.y - pose.y);
  }
  report_context c;
  c.seed = seed;
  c.world_name = w.name;
  c.time_limit = opt.time_limit;
  c.training = training();
  c.guide = hold ? "hold" : guided ? "on" : "off";
  c.requests = &requests;
  c.settled = settled;
  return report_text(s, c);
}

} // namespace ces
