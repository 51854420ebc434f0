// The core's event counters (ces/core_events.hpp): relaxed atomics, read by the robot layer.
#include <ces/core_events.hpp>

#include <atomic>

namespace ces {

namespace {
std::atomic<std::uint64_t> resamples{0}, multiply_fallbacks{0};
} // namespace

core_event_counts core_events() {
  return {resamples.load(std::memory_order_relaxed),
          multiply_fallbacks.load(std::memory_order_relaxed)};
}

namespace detail {
void count_resample() noexcept {
  resamples.fetch_add(1, std::memory_order_relaxed);
}
void count_multiply_fallback() noexcept {
  multiply_fallbacks.fetch_add(1, std::memory_order_relaxed);
}
} // namespace detail

} // namespace ces
