// The shared pieces of a v1 trace line (robot/trace_json.hpp): JSON numbers and the watched
// variables' summaries in the layout of docs/trace-format.md, "probs".
//
// Invariant: nothing here draws a random number or changes a watched variable (watch.cpp's
// summaries are pure functions of the values and weights).
#include <ces/watch.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iterator>

#include "robot/trace_json.hpp"

namespace ces::detail {

namespace {

const char* kind_name(watch_kind k) {
  switch (k) {
  case watch_kind::integer:
    return "int";
  case watch_kind::vector:
    return "vector";
  case watch_kind::pose:
    return "pose";
  case watch_kind::real:
    break;
  }
  return "double";
}

} // namespace

void put_number(std::string& buf, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(buf), "{}", v);
  else
    buf += "null";
}

void put_numbers(std::string& buf, const std::vector<double>& v) {
  buf += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) buf += ',';
    put_number(buf, v[i]);
  }
  buf += ']';
}

void put_watched_probs(std::string& buf) {
  auto out = std::back_inserter(buf);
  buf += '{';
  bool first = true;
  for (const watch_summary& s : summarise_watched()) {
    fmt::format_to(out, "{}{}:{{\"kind\":\"{}\",\"form\":\"{}\",\"n\":{},", first ? "" : ",",
                   nlohmann::json(s.name).dump(), kind_name(s.kind), form_name(s.form), s.n);
    first = false;
    // A vector's and a pose's samples are lists of their components.
    const bool vec = s.kind == watch_kind::vector || s.kind == watch_kind::pose;
    if (vec) fmt::format_to(out, "\"dim\":{},", s.dim);
    buf += "\"mean\":";
    vec ? put_numbers(buf, s.mean) : put_number(buf, s.mean.empty() ? 0.0 : s.mean[0]);
    buf += ",\"sd\":";
    vec ? put_numbers(buf, s.sd) : put_number(buf, s.sd.empty() ? 0.0 : s.sd[0]);
    buf += ",\"ess\":";
    put_number(buf, s.ess);
    buf += ",\"samples\":";
    if (vec) {
      buf += '[';
      for (std::size_t i = 0; i * s.dim < s.samples.size(); ++i) {
        if (i) buf += ',';
        put_numbers(buf, std::vector<double>(s.samples.begin() + std::ptrdiff_t(i * s.dim),
                                             s.samples.begin() + std::ptrdiff_t((i + 1) * s.dim)));
      }
      buf += ']';
    } else {
      put_numbers(buf, s.samples);
    }
    buf += ",\"weights\":";
    put_numbers(buf, s.weights);
    buf += '}';
  }
  buf += '}';
}

namespace {
bool& claimed() {
  static bool c = false; // one run per process: its --trace has one writer
  return c;
}
} // namespace

void claim_trace() {
  claimed() = true;
}
bool trace_claimed() {
  return claimed();
}

} // namespace ces::detail
