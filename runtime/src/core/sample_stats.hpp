// Private: what a kernel density estimate of weighted samples needs to know of them before it
// is built (density.hpp's kde1d): mean, standard deviation, interquartile range, effective size,
// the extremes and the exact windows below and above every sample, found without sorting the
// samples (sample_stats.cpp); and Silverman's bandwidth from them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace ces::detail {

// How many kernel centres an exact evaluation in the tails sums (kde1d::window too).
inline constexpr std::size_t exact_window = 32;

struct weighted_stats {
  double mean = 0.0, sd = 0.0, iqr = 0.0, n_eff = 1.0, min = 0.0, max = 0.0;
  // The exact windows of points below or above every sample: the `exact_window` smallest and
  // half as many largest samples as (value, index), ascending (pairs, so ties are ordered).
  std::vector<std::pair<double, std::uint32_t>> lowest, highest;
};

// The statistics of n samples v with normalised weights w (null: all equal), in sample order
// where an order matters (so the same bits as a sequential pass).
weighted_stats stats_of(const double* v, const double* w, std::size_t n);

// Silverman's rule of thumb from the spread (the smaller of the sd and IQR / 1.34) and the
// effective size, with a floor that keeps a kernel of equal samples from being 0.
double silverman(const weighted_stats& s);

// A non-negative position as an index: through a signed conversion, one instruction, where a
// conversion to size_t is a compare, a branch and two conversions on x86-64 without AVX-512
// (docs/performance.md has what it costs).
inline std::size_t index_of(double pos) {
  return static_cast<std::size_t>(static_cast<std::int64_t>(pos));
}
// And back, for the same reason (a size_t to double is a test and a branch more).
inline double position_of(std::size_t b) {
  return static_cast<double>(static_cast<std::int64_t>(b));
}

} // namespace ces::detail
