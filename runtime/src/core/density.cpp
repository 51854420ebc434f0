// The one-dimensional kernel density estimate, kde1d (design in density.hpp): building it
// (bandwidth, binning, the convolution), evaluating it (binned, exact in the tails) and the
// responsibilities learning needs.
#include "core/density.hpp"

#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/observe.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <tuple>

#include "core/sample_stats.hpp"

namespace ces::detail {

namespace {

constexpr std::size_t max_grid = 1u << 16;

// Linear binning of the weighted samples onto the grid, and their count per cell. Functions of
// their own here and below: inside the constructor and relative_density, with calls around the
// loops, GCC kept loop values in memory.
[[gnu::noinline]] void bin_samples(const double* v, const double* w, std::size_t n, double lo,
                                   double inv_delta, std::size_t g, std::uint32_t* counts,
                                   double* bins) {
  const double equal = 1.0 / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pos = (v[i] - lo) * inv_delta;
    const std::size_t b = std::min(g - 2, index_of(pos)); // = kde1d::cell_of(v[i]); pos > 0
    ++counts[b];
    const double f = std::clamp(pos - position_of(b), 0.0, 1.0);
    const double wi = w ? w[i] : equal;
    bins[b] += wi * (1.0 - f);
    bins[b + 1] += wi * f;
  }
}

// y[a] += c * x[a] for a in [0, m), two lanes at a time by GCC's vector extension (at -O2 GCC 12
// vectorises no loop of unknown length): the same product and sum per element as a scalar loop,
// in the same order for each y[a], so the same bits. At N = 1000 (the mail robot's) the grid's
// convolution costs as much as the samples.
void add_scaled(double* y, const double* x, double c, std::size_t m) {
  using lanes = double __attribute__((vector_size(16)));
  const lanes cc = {c, c};
  std::size_t a = 0;
  for (; a + 2 <= m; a += 2) {
    lanes ya, xa;
    std::memcpy(&ya, y + a, sizeof ya);
    std::memcpy(&xa, x + a, sizeof xa);
    ya += cc * xa;
    std::memcpy(y + a, &ya, sizeof ya);
  }
  for (; a < m; ++a) y[a] += c * x[a];
}

// out[i] = the binned density at x[i] where it is above `floor`, else -1 (a tail point; densities
// are >= 0). Returns the largest density (0 if none) and the number of tail points.
struct binned_result {
  double max;
  std::size_t tails;
};
[[gnu::noinline]] binned_result binned_densities(const double* x, std::size_t n, double* out,
                                                 const double* grid, std::size_t g, double lo,
                                                 double hi, double inv_delta, double floor) {
  const std::size_t last = g - 2;
  double dmax = 0.0;
  std::size_t tails = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i];
    double d = -1.0;
    if (xi > lo && xi < hi) {
      const double pos = (xi - lo) * inv_delta;
      const std::size_t b = std::min(last, index_of(pos)); // pos > 0
      const double f = pos - position_of(b);
      const double dens = grid[b] * (1.0 - f) + grid[b + 1] * f;
      if (dens > floor) d = dens;
    }
    out[i] = d;
    dmax = std::max(dmax, d);
    tails += d < 0.0;
  }
  return {dmax, tails};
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
  if (n > std::numeric_limits<std::uint32_t>::max())
    throw error("a density estimate of more samples than the runtime can index");
  values_.assign(values, values + n);
  if (weights) {
    w_.assign(weights, weights + n);
    double total = 0.0;
    for (double x : w_) total += x;
    for (double& x : w_) x /= total;
  }
  log_w_equal_ = std::log(1.0 / static_cast<double>(n));
  const double* w = w_.empty() ? nullptr : w_.data();
  const weighted_stats s = stats_of(values, w, n);
  h_ = silverman(s);
  log_h_ = std::log(h_); // once, not per exact query (the same value)
  // The exact windows below and above every sample, with their log weights (taken once here,
  // not per term and query).
  auto window_of = [this](const std::vector<std::pair<double, std::uint32_t>>& from,
                          exact_set& to) {
    for (const auto& [v, i] : from) {
      to.c.push_back(v);
      to.lw.push_back(log_weight(i)); // log(0) = -inf: a zero weight adds nothing
    }
  };
  window_of(s.lowest, below_all_);
  window_of(s.highest, above_all_);

  // Binned estimate on [min - 8h, max + 8h].
  min_ = s.min;
  max_ = s.max;
  lo_ = s.min - 8.0 * h_;
  hi_ = s.max + 8.0 * h_;
  delta_ = h_ / 4.0;
  std::size_t g = static_cast<std::size_t>(std::ceil((hi_ - lo_) / delta_)) + 1;
  if (g > max_grid) {
    g = max_grid;
    delta_ = (hi_ - lo_) / static_cast<double>(g - 1);
  }
  // Positions on the grid by a multiplication everywhere (a division per sample costs more); every
  // position is computed by this same expression, so the cells stay consistent.
  inv_delta_ = 1.0 / delta_;
  grid_.assign(g, 0.0); // sized first: cell_of() reads it
  std::vector<double> bins(g, 0.0);
  counts_.assign(g, 0);
  bin_samples(values, w, n, lo_, inv_delta_, g, counts_.data(), bins.data());
  const std::size_t taps = std::min(g - 1, static_cast<std::size_t>(std::ceil(7.0 * h_ / delta_)));
  // The kernel at offsets -taps .. taps (kernel[taps + d] for offset d), so that each bin's
  // spread onto the grid reads it in order: an axpy, two lanes at a time.
  std::vector<double> kernel(2 * taps + 1);
  const double norm = 1.0 / (h_ * std::sqrt(2.0 * M_PI));
  for (std::size_t l = 0; l <= taps; ++l) {
    const double z = static_cast<double>(l) * delta_ / h_;
    kernel[taps + l] = kernel[taps - l] = norm * std::exp(-0.5 * z * z);
  }
  for (std::size_t b = 0; b < g; ++b) {
    if (bins[b] == 0.0) continue;
    const std::size_t a0 = b >= taps ? b - taps : 0;
    const std::size_t a1 = std::min(g - 1, b + taps);
    add_scaled(grid_.data() + a0, kernel.data() + (a0 + taps - b), bins[b], a1 - a0 + 1);
  }
  peak_ = *std::max_element(grid_.begin(), grid_.end());
}

// The binning cell of x (the same arithmetic as the constructor's, so that it is monotone in x
// and agrees with the cell every sample was put in); x below lo_ is cell 0.
std::size_t kde1d::cell_of(double x) const {
  if (!(x > lo_)) return 0;
  const double pos = (x - lo_) * inv_delta_;
  const std::size_t last = grid_.size() - 2;
  return pos >= static_cast<double>(last) ? last : std::min(last, index_of(pos));
}

void kde1d::build_cells() const {
  std::call_once(cells_once_, [this] {
    const std::size_t n = values_.size(), g = grid_.size();
    cell_start_.assign(g + 1, 0);
    for (std::size_t c = 0; c < g; ++c) cell_start_[c + 1] = cell_start_[c] + counts_[c];
    std::vector<std::uint32_t> next(cell_start_.begin(), cell_start_.end() - 1);
    cell_index_.resize(n);
    cell_value_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t at = next[cell_of(values_[i])]++;
      cell_index_[at] = static_cast<std::uint32_t>(i);
      cell_value_[at] = values_[i];
    }
  });
}

void kde1d::build_sorted() const {
  build_cells();
  std::call_once(sorted_once_, [this] {
    // The cells are in order already: sorting within each is all that is left.
    const std::size_t n = values_.size();
    std::vector<std::pair<double, std::uint32_t>> vi(n);
    for (std::size_t i = 0; i < n; ++i) vi[i] = {cell_value_[i], cell_index_[i]};
    for (std::size_t c = 0; c + 1 < cell_start_.size(); ++c)
      if (cell_start_[c + 1] - cell_start_[c] > 1)
        std::sort(vi.begin() + cell_start_[c], vi.begin() + cell_start_[c + 1]);
    centres_.resize(n);
    log_w_.resize(n);
    order_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      centres_[i] = vi[i].first;
      order_[i] = vi[i].second;
      log_w_[i] = log_weight(vi[i].second); // log(0) = -inf: a zero weight adds nothing
    }
  });
}

// log of sum_j exp(lw_j) N(x; c_j, h) over the m centres c with log weights lw.
double kde1d::exact_terms(double x, const double* c, const double* lw, std::size_t m) const {
  double terms[exact_window];
  double top = neg_inf;
  for (std::size_t j = 0; j < m; ++j) {
    const double z = (x - c[j]) / h_;
    terms[j] = lw[j] - 0.5 * z * z;
    top = std::max(top, terms[j]);
  }
  if (top == neg_inf) return neg_inf;
  // Terms below e^-50 of the largest cannot change the sum (32 of them stay under its rounding).
  double sum = 0.0;
  for (std::size_t j = 0; j < m; ++j)
    if (terms[j] - top > -50.0) sum += std::exp(terms[j] - top);
  return top + std::log(sum) - log_h_ - log_sqrt_2pi;
}

// exact_terms for x at or below every sample with equal weights, the commonest exact query
// (the far tails of multiply_kde, where 32 exps a query would be most of its time), with the
// same result.
// Rounding is monotone, so the computed terms do not increase along the ascending window: the
// first is the largest, and once one falls below e^-37 of it so do all after it. The sum starts
// at exp(0) = 1, and adding less than 2^-53 (e^-37 = 8.5e-17) to a number of at least 1 leaves it
// unchanged, so stopping there gives the very sum that skipping only terms below e^-50 gives.
double kde1d::exact_below(double x) const {
  const double* c = below_all_.c.data();
  const std::size_t m = below_all_.c.size();
  const double z0 = (x - c[0]) / h_;
  const double top = log_w_equal_ - 0.5 * z0 * z0;
  double sum = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    const double z = (x - c[j]) / h_;
    const double d = (log_w_equal_ - 0.5 * z * z) - top;
    if (d < -37.0) break;
    sum += std::exp(d);
  }
  return top + std::log(sum) - log_h_ - log_sqrt_2pi;
}

double kde1d::log_density_exact(double x) const {
  // The centres of the sorted window [pos - 16, pos + 16) (clipped at the ends), pos being the
  // number of centres below x.
  if (!(x > min_))
    return w_.empty()
               ? exact_below(x)
               : exact_terms(x, below_all_.c.data(), below_all_.lw.data(), below_all_.c.size());
  if (x > max_)
    return exact_terms(x, above_all_.c.data(), above_all_.lw.data(), above_all_.c.size());
  build_cells();
  // Between the extremes (a gap between clusters): pos from the cells, since every sample of
  // a cell below x's cell is below x and every one of a cell above is above it.
  const std::size_t n = values_.size();
  const std::size_t c = cell_of(x);
  const std::size_t g = grid_.size();
  thread_local std::vector<std::pair<double, std::uint32_t>> lower, upper;
  lower.clear();
  upper.clear();
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
    (cell_value_[k] < x ? lower : upper).push_back({cell_value_[k], cell_index_[k]});
  const std::size_t pos = cell_start_[c] + lower.size();
  const std::size_t below = std::min(pos, exact_window / 2);
  const std::size_t above = std::min(n, pos - below + exact_window) - pos;
  // Whole cells further out until each side has enough; then keep the nearest.
  for (std::size_t d = c; lower.size() < below && d-- > 0;)
    for (std::uint32_t k = cell_start_[d]; k < cell_start_[d + 1]; ++k)
      lower.push_back({cell_value_[k], cell_index_[k]});
  for (std::size_t u = c + 1; upper.size() < above && u < g; ++u)
    for (std::uint32_t k = cell_start_[u]; k < cell_start_[u + 1]; ++k)
      upper.push_back({cell_value_[k], cell_index_[k]});
  if (lower.size() > below) {
    std::nth_element(lower.begin(), lower.end() - std::ptrdiff_t(below), lower.end());
    lower.erase(lower.begin(), lower.end() - std::ptrdiff_t(below));
  }
  if (upper.size() > above) {
    std::nth_element(upper.begin(), upper.begin() + std::ptrdiff_t(above), upper.end());
    upper.resize(above);
  }
  lower.insert(lower.end(), upper.begin(), upper.end());
  thread_local std::vector<double> centre, lw;
  centre.clear();
  lw.clear();
  for (const auto& [v, i] : lower) {
    centre.push_back(v);
    lw.push_back(log_weight(i));
  }
  return exact_terms(x, centre.data(), lw.data(), centre.size());
}

void kde1d::responsibilities(double x, std::uint32_t* cols, double* r) const {
  build_sorted();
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
    const double pos = (x - lo_) * inv_delta_;
    const std::size_t b = std::min(grid_.size() - 2, index_of(pos)); // pos > 0
    const double f = pos - position_of(b);
    const double d = grid_[b] * (1.0 - f) + grid_[b + 1] * f;
    if (d > 1e-8 * peak_) return std::log(d);
  }
  return log_density_exact(x);
}

void kde1d::log_density(const double* x, std::size_t n, double* out) const {
  for (std::size_t i = 0; i < n; ++i) out[i] = log_density(x[i]);
}

double kde1d::relative_density(const double* x, std::size_t n, double* out, double* total) const {
  // First the binned densities (tail points marked), then the tails in log space.
  const auto [dmax, tails] =
      binned_densities(x, n, out, grid_.data(), grid_.size(), lo_, hi_, inv_delta_, 1e-8 * peak_);
  std::vector<double> tail_log; // in the order of the points
  double lmax = neg_inf;
  if (tails) {
    tail_log.reserve(tails);
    for (std::size_t i = 0; i < n; ++i)
      if (out[i] < 0.0) {
        const double l = std::isnan(x[i]) ? neg_inf : log_density_exact(x[i]);
        tail_log.push_back(l);
        lmax = std::max(lmax, l);
      }
  }
  const double ld = dmax > 0.0 ? std::log(dmax) : neg_inf;
  const double top = std::max(ld, lmax);
  if (top == neg_inf) return neg_inf;
  // The weights, and their sum in the order of the points when asked for (the caller's
  // normalisation, without a pass of its own).
  double sum = 0.0;
  std::size_t j = 0;
  if (top == ld) {
    const double inv = 1.0 / dmax;
    for (std::size_t i = 0; i < n; ++i) {
      const double v = out[i] < 0.0 ? std::exp(tail_log[j++] - top) : out[i] * inv;
      out[i] = v;
      sum += v;
    }
  } else { // a tail density is the largest (all are tiny): every one through log space
    for (std::size_t i = 0; i < n; ++i) {
      const double v = std::exp((out[i] < 0.0 ? tail_log[j++] : std::log(out[i])) - top);
      out[i] = v;
      sum += v;
    }
  }
  if (total) *total = sum;
  return top;
}

} // namespace ces::detail
