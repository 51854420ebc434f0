// The general robot layer: the current robot, GETTARGET's binding table, and what a program
// records against the truth (estimates, trained values, trace values). It knows the robot
// interface only; which robot a program gets when it installs none is the shell's choice
// (detail::make_default_robot, shell/default_robot.cpp), and the learn layer below hears of
// nothing here: trained values reach this layer through learn's train observer, installed
// whenever a robot is.
#include <ces/atomic_file.hpp>
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/learn.hpp>
#include <ces/robot.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "robot/default_robot.hpp"
#include "robot/robot_snapshot.hpp"

namespace ces {

namespace {

std::unique_ptr<robot>& robot_slot() {
  // One per process: the robot calls (GETSONAR, ...) are free functions of the program.
  static std::unique_ptr<robot> r;
  return r;
}

// GETTARGET's binding table: empty until the program binds its names (bind_target).
std::map<std::string, target_channel, std::less<>>& bindings() {
  // One per process, as the robot: GETTARGET names are the program's, bound once.
  static std::map<std::string, target_channel, std::less<>> b;
  return b;
}

// Values GETTARGET handed out, newest last, for attributing record_train(estimate, target).
struct handout {
  target_channel channel;
  double value;
  bool matched;
};
std::deque<handout>& handouts() {
  // Beside the robot it belongs to (cleared by set_robot): .train() finds its target here.
  static std::deque<handout> h;
  return h;
}
constexpr std::size_t max_handouts = 64;

std::optional<target_channel> channel_by_name(std::string_view n) {
  for (const auto& [name, c] : channel_names)
    if (name == n) return c;
  return std::nullopt;
}

std::string bound_names_list() {
  std::string s;
  for (const auto& [name, c] : bindings()) {
    if (!s.empty()) s += ", ";
    s += name;
  }
  return s.empty() ? "none" : s;
}

void forward_train(std::span<const double> values, std::span<const double> weights, double target,
                   std::string_view label) {
  record_train(values, weights, target, label);
}

// The truth of channel c now, or nothing when the run is over.
std::optional<double> truth_now(target_channel c) {
  try {
    return current_robot().target(c);
  } catch (const time_up&) {
    return std::nullopt;
  }
}

} // namespace

robot& current_robot() {
  std::unique_ptr<robot>& r = robot_slot();
  if (!r) set_robot(detail::make_default_robot());
  return *r;
}

void set_robot(std::unique_ptr<robot> r) {
  handouts().clear();
  robot_slot() = std::move(r);
  // .train() hands its values to the robot's report while there is a robot to hear them.
  detail::set_train_observer(robot_slot() ? &forward_train : nullptr);
}

bool has_robot() {
  return static_cast<bool>(robot_slot());
}

void bind_target(std::string name, target_channel c) {
  if (name.empty()) throw error("bind_target: the name is empty");
  bindings()[std::move(name)] = c;
}

void unbind_target(std::string_view name) {
  auto& b = bindings();
  if (auto it = b.find(name); it != b.end()) b.erase(it);
}

target_channel bound_channel(std::string_view name) {
  const auto& b = bindings();
  if (auto it = b.find(name); it != b.end()) return it->second;
  throw error(fmt::format("GETTARGET: no ground truth is bound to the name '{}' (bound: {}; "
                          "ces::bind_target(name, channel) adds one)",
                          name, bound_names_list()));
}

std::vector<std::pair<std::string, target_channel>> target_bindings() {
  return {bindings().begin(), bindings().end()};
}

std::string target_name_from_expression(std::string_view e) {
  std::string s;
  for (char ch : e)
    if (!std::isspace(static_cast<unsigned char>(ch))) s += ch;
  // Strip a leading '&' and enclosing parentheses, in any order: "&(x)", "(&x)".
  for (bool changed = true; changed && !s.empty();) {
    changed = false;
    if (s.front() == '&') {
      s.erase(0, 1);
      changed = true;
    }
    if (s.size() >= 2 && s.front() == '(' && s.back() == ')') {
      s = s.substr(1, s.size() - 2);
      changed = true;
    }
  }
  if (s.empty()) throw error(fmt::format("GETTARGET({}): no variable name", e));
  return s;
}

double get_target_value(std::string_view name) {
  const target_channel c = bound_channel(name);
  robot& r = current_robot();
  const double v = r.target(c);
  auto& h = handouts();
  h.push_back({c, v, false});
  if (h.size() > max_handouts) h.pop_front();
  r.note_target(name, c, v);
  return v;
}

void record_estimate(std::string_view name, double estimate) {
  std::optional<target_channel> c = channel_by_name(name);
  if (!c) c = bound_channel(name);
  if (!has_robot()) return;
  if (const auto truth = truth_now(*c)) current_robot().note_estimate(*c, estimate, *truth);
}

void record_train(double estimate, double target) {
  if (!has_robot()) return;
  auto& h = handouts();
  for (auto it = h.rbegin(); it != h.rend(); ++it) {
    if (!it->matched && it->value == target) {
      it->matched = true;
      current_robot().note_estimate(it->channel, estimate, it->value);
      return;
    }
  }
  current_robot().note_unattributed_train();
}

void record_train(double estimate, double target, std::string_view target_name) {
  const target_channel c = bound_channel(target_name);
  if (!has_robot()) return;
  auto& h = handouts();
  for (auto it = h.rbegin(); it != h.rend(); ++it)
    if (!it->matched && it->channel == c && it->value == target) {
      it->matched = true;
      break;
    }
  current_robot().note_estimate(c, estimate, target);
}

double point_estimate(target_channel c, std::span<const double> values,
                      std::span<const double> weights) {
  if (values.empty())
    throw error(fmt::format("the estimate of {} is an empty distribution", channel_name(c)));
  if (!weights.empty() && weights.size() != values.size())
    throw error(fmt::format("the estimate of {}: {} values but {} weights", channel_name(c),
                            values.size(), weights.size()));
  const double period = c == target_channel::theta   ? 2 * M_PI
                        : c == target_channel::alpha ? M_PI
                                                     : 0.0;
  double sw = 0, sx = 0, sy = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double wi = weights.empty() ? 1.0 : weights[i];
    sw += wi;
    if (period > 0) {
      const double a = values[i] * (2 * M_PI / period);
      sx += wi * std::cos(a);
      sy += wi * std::sin(a);
    } else {
      sx += wi * values[i];
    }
  }
  if (!(sw > 0))
    throw error(fmt::format("the estimate of {}: the weights sum to {}", channel_name(c), sw));
  if (period == 0) return sx / sw;
  double a = std::atan2(sy, sx) * (period / (2 * M_PI));
  if (a < 0) a += period;
  return a >= period ? 0.0 : a;
}

void record_estimate(std::string_view name, std::span<const double> values,
                     std::span<const double> weights) {
  std::optional<target_channel> c = channel_by_name(name);
  if (!c) c = bound_channel(name);
  record_estimate(channel_name(*c), point_estimate(*c, values, weights));
}

void record_train(std::span<const double> values, std::span<const double> weights, double target) {
  if (!has_robot()) return;
  auto& h = handouts();
  for (auto it = h.rbegin(); it != h.rend(); ++it) {
    if (!it->matched && it->value == target) {
      it->matched = true;
      current_robot().note_estimate(it->channel, point_estimate(it->channel, values, weights),
                                    it->value);
      return;
    }
  }
  current_robot().note_unattributed_train();
}

void record_train(std::span<const double> values, std::span<const double> weights, double target,
                  std::string_view label) {
  if (!has_robot()) return;
  const auto& b = bindings();
  auto bound = label.empty() ? b.end() : b.find(label);
  if (bound == b.end()) return record_train(values, weights, target);
  const target_channel c = bound->second;
  auto& h = handouts();
  for (auto it = h.rbegin(); it != h.rend(); ++it)
    if (!it->matched && it->channel == c && it->value == target) {
      it->matched = true;
      break;
    }
  current_robot().note_estimate(c, point_estimate(c, values, weights), target);
}

void trace_values(std::string_view name, std::span<const double> values) {
  if (has_robot()) current_robot().note_trace_values(name, values);
}

namespace detail {
// Field by field, never with a struct's padding: equal states give equal bytes.
void save_robot_layer(std::string& out) {
  auto put = [&](const auto& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); };
  put(std::uint64_t{handouts().size()});
  for (const handout& h : handouts()) put(h.channel), put(h.value), put(h.matched);
}
void load_robot_layer(std::string_view& in) {
  auto get = [&](auto& v) {
    if (in.size() < sizeof v) throw error("a snapshot's target hand-outs are truncated");
    std::memcpy(&v, in.data(), sizeof v);
    in.remove_prefix(sizeof v);
  };
  std::uint64_t n = 0;
  get(n);
  if (n > max_handouts) throw error("a snapshot's target hand-outs are malformed");
  handouts().resize(n);
  for (handout& h : handouts()) get(h.channel), get(h.value), get(h.matched);
}
} // namespace detail

void write_file_atomically(const std::string& path, std::string_view text) {
  detail::atomic_write_file(path, fmt::format("cannot write '{}'", path), "file", text);
}

} // namespace ces
