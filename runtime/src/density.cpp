// Kernel density estimates (see density.hpp for the design).
#include "density.hpp"

#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/observe.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

namespace ces::detail {
namespace {

constexpr double neg_inf = -std::numeric_limits<double>::infinity();
constexpr double log_sqrt_2pi = 0.91893853320467274178;
constexpr std::size_t max_grid = 1u << 16;
constexpr std::size_t exact_window = 32;

struct weighted_stats {
  double mean = 0.0, sd = 0.0, iqr = 0.0, n_eff = 1.0, min = 0.0, max = 0.0;
};

weighted_stats stats_of(const std::vector<double>& v, const std::vector<double>& w) {
  weighted_stats s;
  double sw = 0.0, sw2 = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s.mean += w[i] * v[i];
    sw += w[i];
    sw2 += w[i] * w[i];
  }
  s.mean /= sw;
  double var = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) var += w[i] * (v[i] - s.mean) * (v[i] - s.mean);
  s.sd = std::sqrt(std::max(0.0, var / sw));
  s.n_eff = sw * sw / sw2;
  // v is sorted: weighted quartiles.
  double cum = 0.0, q1 = v.front(), q3 = v.back();
  bool have_q1 = false;
  for (std::size_t i = 0; i < v.size(); ++i) {
    cum += w[i] / sw;
    if (!have_q1 && cum >= 0.25) {
      q1 = v[i];
      have_q1 = true;
    }
    if (cum >= 0.75) {
      q3 = v[i];
      break;
    }
  }
  s.iqr = q3 - q1;
  s.min = v.front();
  s.max = v.back();
  return s;
}

double silverman(const weighted_stats& s) {
  double spread = s.sd;
  if (s.iqr > 0.0) spread = std::min(spread, s.iqr / 1.34);
  double h = 0.9 * spread * std::pow(std::max(1.0, s.n_eff), -0.2);
  // Degenerate sets (all samples equal) get a tiny kernel relative to their scale.
  const double floor = 1e-9 * std::max(1.0, std::abs(s.mean));
  return std::max(h, floor);
}

} // namespace

double log_sum_exp(const std::vector<double>& v) {
  double m = neg_inf;
  for (double x : v) m = std::max(m, x);
  if (m == neg_inf) return neg_inf;
  double s = 0.0;
  for (double x : v) s += std::exp(x - m);
  return m + std::log(s);
}

kde1d::kde1d(const double* values, const double* weights, std::size_t n) {
  if (n == 0) throw error("a density estimate of an empty set of samples");
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  std::vector<double> v(n), w(n);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = values[order[i]];
    w[i] = weights ? weights[order[i]] : 1.0;
    total += w[i];
  }
  for (double& x : w) x /= total;
  const weighted_stats s = stats_of(v, w);
  h_ = silverman(s);

  centres_ = v;
  order_.assign(order.begin(), order.end());
  log_w_.resize(n);
  for (std::size_t i = 0; i < n; ++i) log_w_[i] = w[i] > 0.0 ? std::log(w[i]) : neg_inf;

  // Binned estimate on [min - 8h, max + 8h].
  lo_ = s.min - 8.0 * h_;
  hi_ = s.max + 8.0 * h_;
  delta_ = h_ / 4.0;
  std::size_t g = static_cast<std::size_t>(std::ceil((hi_ - lo_) / delta_)) + 1;
  if (g > max_grid) {
    g = max_grid;
    delta_ = (hi_ - lo_) / static_cast<double>(g - 1);
  }
  std::vector<double> bins(g, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double pos = (v[i] - lo_) / delta_;
    std::size_t b = std::min(g - 2, static_cast<std::size_t>(pos));
    const double f = std::clamp(pos - static_cast<double>(b), 0.0, 1.0);
    bins[b] += w[i] * (1.0 - f);
    bins[b + 1] += w[i] * f;
  }
  const std::size_t taps = std::min(g - 1, static_cast<std::size_t>(std::ceil(7.0 * h_ / delta_)));
  std::vector<double> kernel(taps + 1);
  const double norm = 1.0 / (h_ * std::sqrt(2.0 * M_PI));
  for (std::size_t l = 0; l <= taps; ++l) {
    const double z = static_cast<double>(l) * delta_ / h_;
    kernel[l] = norm * std::exp(-0.5 * z * z);
  }
  grid_.assign(g, 0.0);
  for (std::size_t b = 0; b < g; ++b) {
    if (bins[b] == 0.0) continue;
    const std::size_t a0 = b >= taps ? b - taps : 0;
    const std::size_t a1 = std::min(g - 1, b + taps);
    for (std::size_t a = a0; a <= a1; ++a) grid_[a] += bins[b] * kernel[a > b ? a - b : b - a];
  }
  peak_ = *std::max_element(grid_.begin(), grid_.end());
}

double kde1d::log_density_exact(double x) const {
  const std::size_t n = centres_.size();
  const std::size_t pos = static_cast<std::size_t>(
      std::lower_bound(centres_.begin(), centres_.end(), x) - centres_.begin());
  const std::size_t a = pos > exact_window / 2 ? pos - exact_window / 2 : 0;
  const std::size_t b = std::min(n, a + exact_window);
  std::vector<double> terms;
  terms.reserve(b - a);
  for (std::size_t i = a; i < b; ++i) {
    const double z = (x - centres_[i]) / h_;
    terms.push_back(log_w_[i] - 0.5 * z * z);
  }
  return log_sum_exp(terms) - std::log(h_) - log_sqrt_2pi;
}

void kde1d::responsibilities(double x, std::uint32_t* cols, double* r) const {
  const std::size_t n = centres_.size();
  const std::size_t m = window_size();
  const std::size_t pos = static_cast<std::size_t>(
      std::lower_bound(centres_.begin(), centres_.end(), x) - centres_.begin());
  std::size_t a = pos > m / 2 ? pos - m / 2 : 0;
  if (a + m > n) a = n - m;
  double top = neg_inf;
  for (std::size_t j = 0; j < m; ++j) {
    const double z = (x - centres_[a + j]) / h_;
    r[j] = log_w_[a + j] - 0.5 * z * z;
    top = std::max(top, r[j]);
  }
  double sum = 0.0;
  for (std::size_t j = 0; j < m; ++j) sum += (r[j] = std::exp(r[j] - top));
  for (std::size_t j = 0; j < m; ++j) {
    r[j] /= sum;
    cols[j] = order_[a + j];
  }
}

double kde1d::log_density(double x) const {
  if (std::isnan(x)) return neg_inf;
  if (x > lo_ && x < hi_) {
    const double pos = (x - lo_) / delta_;
    const std::size_t b = std::min(grid_.size() - 2, static_cast<std::size_t>(pos));
    const double f = pos - static_cast<double>(b);
    const double d = grid_[b] * (1.0 - f) + grid_[b + 1] * f;
    if (d > 1e-8 * peak_) return std::log(d);
  }
  return log_density_exact(x);
}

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
  auto k = std::make_shared<kde1d>(x.values().data(), x.weights().empty() ? nullptr : x.weights().data(),
                                   x.size());
  return [k](double v) { return k->log_density(v); };
}

std::function<double(const std::vector<double>&)> log_density_of(
    const prob<std::vector<double>>& x) {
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
  auto k = std::make_shared<kde_nd>(x.values(), x.weights().empty() ? nullptr : x.weights().data());
  return [k](const std::vector<double>& v) { return k->log_density(v); };
}

} // namespace ces::detail
