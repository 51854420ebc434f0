// The simulator's trace, format v1 (docs/trace-format.md): the header line (format, version,
// program, seed, the world's geometry), each cycle's additions to the scan line (its number,
// the watched variables' summaries, the cycle's events, the training losses per net) and the
// closing line that tells a complete trace from a truncated one.
//
// Invariant: nothing here draws a random number or changes the run; the events are differences
// of counters the simulator and the core keep anyway, taken when a cycle's line opens and closes.
#include <ces/core_events.hpp>
#include <ces/training_losses.hpp>
#include <ces/watch.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "robot/trace_json.hpp"
#include "simulator_state.hpp"

namespace ces {

namespace {

using ordered_json = nlohmann::ordered_json;

ordered_json point_cm(vec2 p) {
  return ordered_json::array({p.x * 100, p.y * 100});
}

} // namespace

std::string simulator::impl::trace_header() const {
  ordered_json h;
  h["format"] = "ces-trace";
  h["version"] = 1;
  h["program"] = opt.program_name.empty() ? "program" : opt.program_name;
  h["robot"] = "sim";
  h["seed"] = seed;
  h["scan_period_s"] = w.timing.scan_period;
  h["time_limit_s"] = opt.time_limit;
  h["units"] = {{"length", "cm"}, {"angle", "rad"}, {"time", "s"}};
  ordered_json world;
  world["name"] = w.name;
  ordered_json walls = ordered_json::array();
  for (const auto& line : w.walls) {
    ordered_json pts = ordered_json::array();
    for (vec2 p : line) pts.push_back(point_cm(p));
    walls.push_back(std::move(pts));
  }
  world["walls"] = std::move(walls);
  world["home"] = {w.home.x * 100, w.home.y * 100, w.home.theta};
  world["a"] = point_cm(w.a);
  world["b"] = point_cm(w.b);
  world["home_radius"] = w.home_radius * 100;
  world["accept_radius"] = w.accept_radius * 100;
  world["robot_radius"] = w.robot.radius * 100;
  world["person_radius"] = w.people.radius * 100;
  h["world"] = std::move(world);
  return h.dump() + "\n";
}

void simulator::impl::mark_trace_cycle() {
  const core_event_counts c = core_events();
  mark.collisions = st.collisions;
  mark.deliveries = st.deliveries_completed;
  mark.requests = request_count();
  mark.horns = st.horns;
  mark.resamples = c.resamples;
  mark.fallbacks = c.multiply_fallbacks;
  mark.t = now();
  // The camera's class at this scan (boundary() set it before the line opened).
  mark.new_gesture = frame_gesture > 0 && frame_gesture != mark.gesture;
  mark.gesture = frame_gesture;
}

void simulator::impl::trace_cycle_tail(std::string& buf) {
  auto out = std::back_inserter(buf);
  fmt::format_to(out, ",\"cycle\":{},\"probs\":", trace_cycle++);
  detail::put_watched_probs(buf);
  bool first = true;
  buf += ",\"events\":[";
  // What happened between this line's scan and the next one.
  const double t0 = mark.t, t1 = now();
  first = true;
  auto event = [&](const ordered_json& e) {
    if (!first) buf += ',';
    first = false;
    buf += e.dump();
  };
  const core_event_counts c = core_events();
  if (st.collisions > mark.collisions)
    event({{"kind", "collision"},
           {"t", t0},
           {"count", st.collisions - mark.collisions},
           {"pose", {pose.x * 100, pose.y * 100, pose.theta}}});
  static constexpr const char* gestures[] = {"none", "left", "right", "both"};
  for (long r = std::max(mark.requests, settled.requests); r < request_count(); ++r)
    event({{"kind", "request"}, {"t", request(r).t}, {"gesture", gestures[request(r).cls]}});
  if (mark.new_gesture)
    event({{"kind", "gesture"}, {"t", t0}, {"gesture", gestures[mark.gesture]}});
  for (long r = settled.requests; r < request_count(); ++r)
    if (request(r).taken > t0 && request(r).taken <= t1)
      event({{"kind", "taken"}, {"t", request(r).taken}, {"gesture", gestures[request(r).cls]}});
  // Deliveries from the counter (a delivered request may be settled in the same cycle); the
  // errors are in order of delivery, the point is the one the robot honked nearer to.
  const std::size_t errors = st.delivery_errors_m.size();
  const std::size_t fresh =
      std::min<std::size_t>(errors, st.deliveries_completed - mark.deliveries);
  const char* to =
      std::hypot(pose.x - w.a.x, pose.y - w.a.y) <= std::hypot(pose.x - w.b.x, pose.y - w.b.y)
          ? "A"
          : "B";
  for (std::size_t k = errors - fresh; k < errors; ++k)
    event({{"kind", "delivery"}, {"t", t1}, {"to", to}, {"error_m", st.delivery_errors_m[k]}});
  if (st.horns > mark.horns) event({{"kind", "horn"}, {"t", t0}, {"count", st.horns - mark.horns}});
  if (c.resamples > mark.resamples)
    event({{"kind", "resample"}, {"t", t0}, {"count", c.resamples - mark.resamples}});
  if (c.multiply_fallbacks > mark.fallbacks)
    event({{"kind", "multiply_fallback"},
           {"t", t0},
           {"count", c.multiply_fallbacks - mark.fallbacks}});
  buf += "],\"losses\":{";
  first = true;
  for (const net_loss& l : take_training_losses()) {
    fmt::format_to(out, "{}{}:", first ? "" : ",", ordered_json(l.net).dump());
    detail::put_number(buf, l.loss / double(l.calls));
    first = false;
  }
  buf += '}';
}

std::string simulator::impl::trace_end() const {
  return fmt::format("{{\"end\":true,\"cycles\":{}}}\n", trace_cycle);
}

} // namespace ces
