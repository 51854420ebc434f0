// The joint-draw engine's planning and the resampling primitive (see engine.hpp).
#include <ces/engine.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "kernels/random.hpp"

namespace ces::detail {

bool enumerate_exactly(std::span<const source_desc> sources) {
  const std::size_t limit = config().effective_exact_limit();
  std::size_t product = 1;
  for (const auto& s : sources) {
    if (!s.exact) return false;
    if (s.n > limit || product > limit / s.n) return false;
    product *= s.n;
  }
  return product <= limit;
}

sample_plan plan_samples(std::span<const source_desc> sources) {
  const std::size_t n = sample_count();
  sample_plan plan;
  plan.evaluations = n;
  plan.sources.resize(sources.size());
  bool first_linear = true;
  for (std::size_t j = 0; j < sources.size(); ++j) {
    const source_desc& s = sources[j];
    source_access& a = plan.sources[j];
    a.n_ = s.n;
    if (s.n == 1) {
      a.kind_ = source_access::kind::constant;
    } else if (!s.exact && s.n == n) {
      a.kind_ = source_access::kind::linear;
      a.offset_ = first_linear ? 0 : 1 + uniform_index(n - 1);
      first_linear = false;
      a.weights_ = s.weights;
      plan.weighted = plan.weighted || s.weights != nullptr;
    } else {
      a.kind_ = source_access::kind::indexed;
      a.index_ = resample_indices(s.weights, s.n, n);
    }
  }
  return plan;
}

bool normalize(std::vector<double>& w) {
  double sum = 0.0;
  for (double v : w) sum += v;
  if (!(sum > 0.0) || !std::isfinite(sum)) return false;
  const double inv = 1.0 / sum;
  for (double& v : w) v *= inv;
  return true;
}

std::vector<std::uint32_t> resample_indices(const double* weights, std::size_t n,
                                            std::size_t count) {
  if (n == 0) throw error("resampling an empty set of samples");
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw error(fmt::format("{} samples are more than the runtime can index", n));
  std::vector<std::uint32_t> idx(count);
  // Systematic resampling: one uniform offset, `count` evenly spaced pointers into the CDF.
  const double step = 1.0 / static_cast<double>(count);
  double u = uniform01() * step;
  if (!weights) {
    const double scale = static_cast<double>(n);
    for (std::size_t k = 0; k < count; ++k, u += step)
      idx[k] = static_cast<std::uint32_t>(std::min(n - 1, static_cast<std::size_t>(u * scale)));
  } else {
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) total += weights[i];
    if (!(total > 0.0)) throw error("resampling a set of samples whose weights are all zero");
    double cum = weights[0] / total;
    std::size_t i = 0;
    for (std::size_t k = 0; k < count; ++k, u += step) {
      while (u > cum && i + 1 < n) cum += weights[++i] / total;
      idx[k] = static_cast<std::uint32_t>(i);
    }
  }
  // Shuffle: systematic resampling emits copies side by side; the sampled state must be
  // exchangeable (prob.hpp).
  std::shuffle(idx.begin(), idx.end(), engine());
  return idx;
}

double effective_sample_size(const std::vector<double>& w, std::size_t n) {
  if (w.empty()) return static_cast<double>(n);
  double s = 0.0, s2 = 0.0;
  for (double v : w) {
    s += v;
    s2 += v * v;
  }
  return s2 > 0.0 ? s * s / s2 : 0.0;
}

std::size_t draw_index(const double* weights, std::size_t n) {
  if (!weights) return static_cast<std::size_t>(uniform_index(n));
  double u = uniform01();
  for (std::size_t i = 0; i < n; ++i) {
    u -= weights[i];
    if (u < 0.0) return i;
  }
  return n - 1;
}

} // namespace ces::detail
