// Checks and messages shared by every prob<T> instantiation (kept out of the header so that
// fmt stays out of prob.hpp).
#include <ces/error.hpp>
#include <ces/observe.hpp>
#include <ces/ops.hpp>
#include <ces/prob.hpp>

#include <fmt/format.h>

#include <cmath>

namespace ces::detail {

void check_enumeration_entry(double p, std::size_t index) {
  if (!std::isfinite(p) || p < 0.0)
    throw error(fmt::format("probability {} of entry {} is not a finite number >= 0", p, index));
}

void check_enumeration_sum(double sum) {
  if (!(std::abs(sum - 1.0) <= 1e-9))
    throw error(fmt::format("probabilities sum to {:.12g}, not 1 (within 1e-9)", sum));
}

void throw_nan_value(const char* where) {
  throw error(fmt::format("{} must be a finite number, not NaN or infinite", where));
}

void throw_empty(const char* where) {
  throw error(fmt::format("{} needs at least one value with positive probability", where));
}

void check_weights(const std::vector<double>& w, std::size_t n, const char* where) {
  if (w.empty()) return;
  if (w.size() != n) throw error(fmt::format("{}: {} weights for {} values", where, w.size(), n));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(w[i]) || w[i] < 0.0)
      throw error(
          fmt::format("{}: weight {} of value {} is not a finite number >= 0", where, w[i], i));
}

void check_truncation_eps(double eps) {
  if (!(eps >= 0.0 && eps < 1.0))
    throw error(fmt::format("truncate: eps = {} is outside [0, 1)", eps));
}

void throw_division_by_zero(const char* op) {
  throw error(fmt::format("integer '{}' by a value that can be zero", op));
}

void throw_nan_result() {
  throw error("an operation on a distribution produced NaN (for example sqrt or log of a "
              "negative value, or 0/0); decide on the domain first, in a problock");
}

void throw_bad_quantile(double q) {
  throw error(fmt::format("quantile: q = {} is outside [0, 1]", q));
}

void throw_no_common_support(const char* where) {
  throw error(fmt::format("{}: the two distributions have no common support (their product is "
                          "zero everywhere)",
                          where));
}

} // namespace ces::detail
