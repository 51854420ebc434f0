// multiply() when the reweighting collapsed, the operands overlapping poorly
// (multiply_strategies.hpp). double: the product of the two densities on an adaptive grid,
// sampled afresh. vector<double>: a balanced mixture of x's samples weighted by y's density and
// y's samples weighted by x's density (as Mixture-MCL does). Both draw fresh samples: scores do
// not pass through them (docs/learning.md). Each counts itself for the trace's events
// (ces/core_events.hpp).
#include <ces/core_events.hpp>
#include <ces/engine.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/density.hpp"
#include "core/multiply_strategies.hpp"

namespace ces::detail {

prob<double> grid_product(const prob<double>& x, const prob<double>& y,
                          const std::function<double(double)>& lqx,
                          const std::function<double(double)>& lqy) {
  count_multiply_fallback();
  constexpr std::size_t cells = 2048;
  auto extent = [](const prob<double>& p, double& lo, double& hi) {
    const auto [mn, mx] = std::minmax_element(p.values().begin(), p.values().end());
    const double sd = std::sqrt(variance(p));
    const double pad = 8.0 * std::max(sd, 1e-9 * std::max(1.0, std::abs(*mn)));
    lo = std::min(lo, *mn - pad);
    hi = std::max(hi, *mx + pad);
  };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  extent(x, lo, hi);
  extent(y, lo, hi);
  std::vector<double> mass(cells);
  double width = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    width = (hi - lo) / static_cast<double>(cells);
    for (std::size_t c = 0; c < cells; ++c) {
      const double mid = lo + (static_cast<double>(c) + 0.5) * width;
      mass[c] = lqx(mid) + lqy(mid);
    }
    if (!weights_from_logs(mass)) throw_no_common_support("multiply");
    if (pass == 1) break;
    // Zoom in on the cells that hold all but 1e-12 of the mass (with a margin of 2 cells).
    std::size_t a = 0, b = cells - 1;
    double cum = 0.0;
    while (a < cells - 1 && cum + mass[a] < 0.5e-12) cum += mass[a++];
    cum = 0.0;
    while (b > a && cum + mass[b] < 0.5e-12) cum += mass[b--];
    a = a >= 2 ? a - 2 : 0;
    b = std::min(cells - 1, b + 2);
    const double new_lo = lo + static_cast<double>(a) * width;
    hi = lo + static_cast<double>(b + 1) * width;
    lo = new_lo;
  }
  const std::size_t n = sample_count();
  const auto idx = resample_indices(mass.data(), cells, n);
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = lo + (static_cast<double>(idx[k]) + uniform01()) * width;
  return prob<double>::from_samples(std::move(out));
}

// A pooled point v from either set has weight
//   u(v) * qx(v) qy(v) / (qx(v)/2 + qy(v)/2),  u = its own set's weight / 2.
prob<std::vector<double>>
balanced_mixture(const prob<std::vector<double>>& x, const prob<std::vector<double>>& y,
                 const std::function<double(const std::vector<double>&)>& lqx,
                 const std::function<double(const std::vector<double>&)>& lqy) {
  count_multiply_fallback();
  using vec = std::vector<double>;
  std::vector<vec> pool;
  std::vector<double> lw;
  auto add = [&](const prob<vec>& p) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      const vec& v = p.values()[i];
      const double a = lqx(v), b = lqy(v);
      const double m = std::max(a, b);
      if (m == neg_inf) continue;
      const double log_mix = m + std::log(0.5 * std::exp(a - m) + 0.5 * std::exp(b - m));
      pool.push_back(v);
      lw.push_back(std::log(0.5 * p.weight(i)) + a + b - log_mix);
    }
  };
  add(x);
  add(y);
  if (pool.empty() || !weights_from_logs(lw)) throw_no_common_support("multiply");
  const std::size_t n = sample_count();
  const auto idx = resample_indices(lw.data(), lw.size(), n);
  std::vector<vec> out;
  out.reserve(n);
  for (auto i : idx) out.push_back(pool[i]);
  return prob<vec>::from_samples(std::move(out));
}

} // namespace ces::detail
