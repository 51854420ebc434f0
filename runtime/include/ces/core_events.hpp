// What the core did that a trace reports as events (docs/trace-format.md, "events"): how many
// sampled values were resampled after a Bayes update, and how many multiply() calls fell back to
// the robust product (the grid for double, the balanced mixture otherwise) because the
// reweighting collapsed. Process-wide totals since the start; a robot reads them each cycle and
// reports the difference. The counters are relaxed atomics (operations may run on the worker
// pool): counting never draws a random number nor changes a result.
// Light header: the core writes these; higher layers only read them (includes go down only).
#pragma once

#include <cstdint>

namespace ces {

struct core_event_counts {
  std::uint64_t resamples = 0;          // resample_if_degenerate() resampled
  std::uint64_t multiply_fallbacks = 0; // multiply() built its result robustly
};
core_event_counts core_events();

namespace detail {
void count_resample() noexcept;
void count_multiply_fallback() noexcept;
} // namespace detail

} // namespace ces
