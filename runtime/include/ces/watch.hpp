// Marking a prob<> for the trace (docs/trace-format.md, "Watched variables").
//
//   ces::watch("x", x);    // from now on, every cycle of the trace summarises x
//   ces::unwatch("x");     // before x goes out of scope, if it does before the run ends
//
// A watched variable is read, never changed: at the end of each traced cycle the robot layer
// reads its values and weights (no random draw, no copy kept beyond the cycle) and writes its
// mean, spread, effective sample size and a deterministic weighted subsample into the cycle's
// trace line. Lifetime rules:
//   * the mark keeps a pointer to the variable: it must outlive the mark. Variables declared at
//     the top of main (the usual robot program) do; a shorter-lived one needs unwatch() first;
//   * the marks end with the run: ces::finish_run() drops them all (the program's variables are
//     gone by then), so the trace's last line, closed after the program has returned, has none;
//   * a second watch() of a name replaces the first; names are the trace's keys (any string).
// The supported value types are double, int (and other integral types), vector<double> and
// pose2d (a localization program's pose: x, y and the heading, whose mean is circular).
// Light header: no Eigen, no robot or simulator headers.
#pragma once

#include <ces/gaussian.hpp>
#include <ces/observe.hpp>
#include <ces/pose.hpp>
#include <ces/prob.hpp>

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace ces {

namespace detail {

enum class watch_kind { real, integer, vector, pose };

// One watched variable's current values as doubles: `values` holds n * dim numbers (sample i's
// components at i * dim), `weights` n probabilities or none (equal weights). A pose's third
// component is an angle: its mean is the circular mean, its spread that of the deviations from
// it wrapped into (-pi, pi] (as ces::mean and ces::covariance of a prob<pose2d>).
struct watch_values {
  std::vector<double> values, weights;
  std::size_t n = 0, dim = 1;
  // A Gaussian's or a mixture's mean and sd are exact (gaussian.hpp, gaussian_mixture.hpp), not
  // its samples' statistics: the summary reports those, as mean() and stddev() in the program do.
  bool parametric = false;
  double mean = 0, sd = 0;
  bool pose = false;
  prob_form form = prob_form::sampled; // the form the variable holds (gaussian.hpp)
};
using watch_reader = void (*)(const void* variable, watch_values& out);

void add_watch(std::string name, const void* variable, watch_kind kind, watch_reader read);

// The summary of one watched variable (docs/trace-format.md): weighted mean and standard
// deviation (per component for a vector), the effective sample size (sum w)^2 / sum w^2, and at
// most `max_samples` distinct samples picked systematically by weight (the cumulative weights at
// (k + 0.5) / max_samples), each with its share of the picks as its weight.
struct watch_summary {
  std::string name;
  watch_kind kind = watch_kind::real;
  std::size_t n = 0, dim = 1;
  std::vector<double> mean, sd;
  double ess = 0;
  prob_form form = prob_form::sampled;
  std::vector<double> samples; // picked samples, dim numbers each
  std::vector<double> weights; // one per picked sample, summing to 1
};
inline constexpr std::size_t watch_max_samples = 64;
watch_summary summarise(std::string name, watch_kind kind, const watch_values& v,
                        std::size_t max_samples = watch_max_samples);

// Every watched variable summarised now, in the order of their names.
std::vector<watch_summary> summarise_watched();
// Drops every mark (finish_run calls it: the program's variables are gone by then).
void clear_watches();

} // namespace detail

template <class T>
void watch(std::string_view name, const prob<T>& variable) {
  using detail::watch_kind;
  if constexpr (std::is_same_v<T, pose2d>) {
    detail::add_watch(std::string(name), &variable, watch_kind::pose,
                      [](const void* p, detail::watch_values& out) {
                        const auto& x = *static_cast<const prob<T>*>(p);
                        out.n = x.size();
                        out.dim = 3;
                        out.pose = true;
                        out.values.clear();
                        out.values.reserve(3 * x.size());
                        for (const pose2d& s : x.values())
                          out.values.insert(out.values.end(), {s.x, s.y, s.theta});
                        out.weights = x.weights();
                        out.form = ces::form(x);
                      });
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    detail::add_watch(std::string(name), &variable, watch_kind::vector,
                      [](const void* p, detail::watch_values& out) {
                        const auto& x = *static_cast<const prob<T>*>(p);
                        out.n = x.size();
                        out.dim = x.size() ? x.values()[0].size() : 0;
                        out.values.clear();
                        for (const auto& s : x.values()) {
                          if (s.size() != out.dim) throw error("watch: samples differ in length");
                          out.values.insert(out.values.end(), s.begin(), s.end());
                        }
                        out.weights = x.weights();
                        out.form = ces::form(x);
                      });
  } else {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>,
                  "ces::watch: a prob<double>, prob<int> (integral), prob<vector<double>> or "
                  "prob<pose2d>");
    detail::add_watch(std::string(name), &variable,
                      std::is_integral_v<T> ? watch_kind::integer : watch_kind::real,
                      [](const void* p, detail::watch_values& out) {
                        const auto& x = *static_cast<const prob<T>*>(p);
                        out.n = x.size();
                        out.dim = 1;
                        out.values.assign(x.values().begin(), x.values().end());
                        out.weights = x.weights();
                        out.form = ces::form(x);
                        out.parametric = false;
                        if constexpr (std::is_same_v<T, double>)
                          if (x.gaussian_form() || x.mixture_form()) {
                            out.parametric = true;
                            out.mean = ces::mean(x);
                            out.sd = ces::stddev(x);
                          }
                      });
  }
}

void unwatch(std::string_view name);

} // namespace ces
