// The watched variables (ces/watch.hpp): a registry of marked prob<> values and their per-cycle
// summaries for the trace (docs/trace-format.md, "probs").
//
// Invariant: nothing here draws a random number or writes to a watched variable; a summary is a
// pure function of the variable's values and weights, so a run's computation and its report are
// the same with and without marks (tests/programs: the mail robot's report compared).
#include <ces/error.hpp>
#include <ces/watch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace ces {

namespace detail {

namespace {
struct watch_entry {
  const void* variable;
  watch_kind kind;
  watch_reader read;
};
std::map<std::string, watch_entry, std::less<>>& registry() {
  // One per process: the robot that writes the trace reads the program's marks.
  static std::map<std::string, watch_entry, std::less<>> r;
  return r;
}
} // namespace

void add_watch(std::string name, const void* variable, watch_kind kind, watch_reader read) {
  if (name.empty()) throw error("ces::watch: the name is empty");
  registry()[std::move(name)] = {variable, kind, read};
}

watch_summary summarise(std::string name, watch_kind kind, const watch_values& v,
                        std::size_t max_samples) {
  watch_summary s;
  s.name = std::move(name);
  s.kind = kind;
  s.n = v.n;
  s.dim = v.dim;
  s.form = v.form;
  s.mean.assign(v.dim, 0.0);
  s.sd.assign(v.dim, 0.0);
  if (v.n == 0 || v.dim == 0) return s;
  const bool equal = v.weights.empty();
  auto w = [&](std::size_t i) { return equal ? 1.0 / double(v.n) : v.weights[i]; };
  double total = 0, sq = 0;
  for (std::size_t i = 0; i < v.n; ++i) {
    total += w(i);
    sq += w(i) * w(i);
  }
  if (!(total > 0)) throw error("ces::watch: '" + s.name + "' has no positive weight");
  s.ess = total * total / sq;
  for (std::size_t i = 0; i < v.n; ++i)
    for (std::size_t d = 0; d < v.dim; ++d) s.mean[d] += w(i) / total * v.values[i * v.dim + d];
  // A pose's heading: the angle of the weighted mean of unit vectors, deviations wrapped.
  const std::size_t angle = v.pose && v.dim == 3 ? 2 : v.dim;
  if (angle < v.dim) {
    double c = 0, sn = 0;
    for (std::size_t i = 0; i < v.n; ++i) {
      c += w(i) * std::cos(v.values[i * v.dim + angle]);
      sn += w(i) * std::sin(v.values[i * v.dim + angle]);
    }
    s.mean[angle] = std::atan2(sn, c);
  }
  for (std::size_t i = 0; i < v.n; ++i)
    for (std::size_t d = 0; d < v.dim; ++d) {
      double e = v.values[i * v.dim + d] - s.mean[d];
      if (d == angle) e = std::remainder(e, 2 * M_PI);
      s.sd[d] += w(i) / total * e * e;
    }
  for (double& x : s.sd) x = std::sqrt(x);
  if (v.parametric) {
    s.mean[0] = v.mean;
    s.sd[0] = v.sd;
  }
  // Systematic picks by weight at the fixed offsets (k + 0.5) / m: deterministic, and a heavy
  // sample is picked as often as its weight says; repeated picks merge into one weighted sample.
  const std::size_t m = std::min(max_samples, v.n);
  double cum = w(0) / total;
  std::size_t i = 0, last = v.n;
  for (std::size_t k = 0; k < m; ++k) {
    const double u = (double(k) + 0.5) / double(m);
    while (cum < u && i + 1 < v.n) cum += w(++i) / total;
    if (i == last) {
      s.weights.back() += 1.0 / double(m);
      continue;
    }
    last = i;
    s.samples.insert(s.samples.end(), v.values.begin() + std::ptrdiff_t(i * v.dim),
                     v.values.begin() + std::ptrdiff_t((i + 1) * v.dim));
    s.weights.push_back(1.0 / double(m));
  }
  return s;
}

std::vector<watch_summary> summarise_watched() {
  std::vector<watch_summary> out;
  watch_values v;
  for (const auto& [name, e] : registry()) {
    e.read(e.variable, v);
    out.push_back(summarise(name, e.kind, v));
  }
  return out;
}

void clear_watches() {
  registry().clear();
}

} // namespace detail

void unwatch(std::string_view name) {
  auto& r = detail::registry();
  if (auto it = r.find(name); it != r.end()) r.erase(it);
}

} // namespace ces
