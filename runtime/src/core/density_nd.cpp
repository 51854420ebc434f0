// The vector kernel density estimate, kde_nd (design in density.hpp), and log_density_of: the
// log density of a prob<> as multiply() and truncate() evaluate it (its own, its atoms' mass or
// its kernel density estimate).
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/observe.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "core/density.hpp"

namespace ces::detail {

kde_nd::kde_nd(const std::vector<std::vector<double>>& values, const double* weights) {
  const std::size_t n = values.size();
  if (n == 0) throw error("a density estimate of an empty set of samples");
  dim_ = values.front().size();
  for (const auto& v : values)
    if (v.size() != dim_) throw error("a density estimate of vectors of different sizes");
  std::vector<double> w(n);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += (w[i] = weights ? weights[i] : 1.0);
  for (double& x : w) x /= total;
  double sw2 = 0.0;
  for (double x : w) sw2 += x * x;
  const double n_eff = 1.0 / sw2;

  std::vector<double> mean(dim_, 0.0), var(dim_, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t d = 0; d < dim_; ++d) mean[d] += w[i] * values[i][d];
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t d = 0; d < dim_; ++d)
      var[d] += w[i] * (values[i][d] - mean[d]) * (values[i][d] - mean[d]);
  const double factor = std::pow(std::max(1.0, n_eff), -1.0 / (static_cast<double>(dim_) + 4.0));
  inv_h2_.resize(dim_);
  log_norm_ = 0.0;
  for (std::size_t d = 0; d < dim_; ++d) {
    const double h = std::max(std::sqrt(var[d]) * factor, 1e-9 * std::max(1.0, std::abs(mean[d])));
    inv_h2_[d] = 1.0 / (2.0 * h * h);
    log_norm_ -= std::log(h) + log_sqrt_2pi;
  }
  // At most 256 centres: a stratified subset with equal weights when there are more.
  constexpr std::size_t max_centres = 256;
  if (n <= max_centres) {
    centres_.reserve(n * dim_);
    for (std::size_t i = 0; i < n; ++i) {
      centres_.insert(centres_.end(), values[i].begin(), values[i].end());
      log_w_.push_back(w[i] > 0.0 ? std::log(w[i]) : neg_inf);
    }
  } else {
    const auto idx = resample_indices(w.data(), n, max_centres);
    for (auto i : idx) {
      centres_.insert(centres_.end(), values[i].begin(), values[i].end());
      log_w_.push_back(-std::log(static_cast<double>(max_centres)));
    }
  }
}

double kde_nd::log_density(const std::vector<double>& x) const {
  if (x.size() != dim_) throw error("density of a vector of the wrong size");
  std::vector<double> terms(log_w_.size());
  for (std::size_t c = 0; c < log_w_.size(); ++c) {
    const double* cp = centres_.data() + c * dim_;
    double q = 0.0;
    for (std::size_t d = 0; d < dim_; ++d) q += (x[d] - cp[d]) * (x[d] - cp[d]) * inv_h2_[d];
    terms[c] = log_w_[c] - q;
  }
  return log_sum_exp(terms) + log_norm_;
}

std::function<double(double)> log_density_of(const prob<double>& x) {
  if (x.density()) {
    auto d = x.density();
    return [d](double v) { return (*d)(v); };
  }
  if (x.is_exact()) {
    auto atoms = std::make_shared<std::vector<std::pair<double, double>>>(support(x));
    return [atoms](double v) {
      auto it = std::lower_bound(atoms->begin(), atoms->end(), v,
                                 [](const auto& a, double t) { return a.first < t; });
      return it != atoms->end() && it->first == v ? std::log(it->second) : neg_inf;
    };
  }
  auto k = std::make_shared<kde1d>(x.values().data(), x.weights_or_null(), x.size());
  return [k](double v) { return k->log_density(v); };
}

std::function<double(const std::vector<double>&)>
log_density_of(const prob<std::vector<double>>& x) {
  if (x.density()) {
    auto d = x.density();
    return [d](const std::vector<double>& v) { return (*d)(v); };
  }
  if (x.is_exact()) {
    auto copy = std::make_shared<prob<std::vector<double>>>(x);
    return [copy](const std::vector<double>& v) {
      const double m = mass(*copy, v);
      return m > 0.0 ? std::log(m) : neg_inf;
    };
  }
  auto k = std::make_shared<kde_nd>(x.values(), x.weights_or_null());
  return [k](const std::vector<double>& v) { return k->log_density(v); };
}

} // namespace ces::detail
