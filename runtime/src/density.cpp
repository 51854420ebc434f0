// Kernel density estimates (see density.hpp for the design).
#include "density.hpp"

#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/observe.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <tuple>

namespace ces::detail {
namespace {

constexpr double neg_inf = -std::numeric_limits<double>::infinity();
constexpr double log_sqrt_2pi = 0.91893853320467274178;
constexpr std::size_t max_grid = 1u << 16;
constexpr std::size_t exact_window = 32;

struct weighted_stats {
  double mean = 0.0, sd = 0.0, iqr = 0.0, n_eff = 1.0, min = 0.0, max = 0.0;
};

// The smallest value whose cumulative weight, in ascending order of value, reaches `target`:
// quickselect on (value, weight) pairs (reordered in place), O(n) expected instead of a sort.
double weighted_quantile(std::vector<std::pair<double, double>>& vw, double target) {
  std::size_t lo = 0, hi = vw.size();
  double below = 0.0; // weight of everything before lo
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(vw.begin() + std::ptrdiff_t(lo), vw.begin() + std::ptrdiff_t(mid),
                     vw.begin() + std::ptrdiff_t(hi));
    double left = 0.0;
    for (std::size_t i = lo; i < mid; ++i) left += vw[i].second;
    if (below + left >= target) {
      hi = mid;
    } else if (below + left + vw[mid].second >= target || mid + 1 == hi) {
      return vw[mid].first;
    } else {
      below += left + vw[mid].second;
      lo = mid + 1;
    }
  }
  return vw[lo].first;
}

// Weighted quantiles without sorting every sample: the samples are counted into equal bins over
// [min, max] (the bin index is monotone in the value, so the sorted order is the bins' order),
// the bin where the cumulative weight reaches each target is found from the bins' sums, and
// only that bin's samples are selected exactly. The result is what a full sort would give.
// w null: every sample weighs 1 (and the targets are counts).
template <std::size_t K>
std::array<double, K> quantiles(const double* v, const double* w, std::size_t n, double mn,
                                double mx, const std::array<double, K>& target) {
  std::array<double, K> q;
  if (!(mx > mn)) {
    q.fill(mn);
    return q;
  }
  const std::size_t bins = std::clamp<std::size_t>(n / 16, 1, 4096);
  const double scale = static_cast<double>(bins) / (mx - mn);
  auto bin_of = [&](double x) {
    const double p = (x - mn) * scale;
    return p >= static_cast<double>(bins - 1) ? bins - 1 : static_cast<std::size_t>(p);
  };
  std::vector<double> mass(bins, 0.0);
  for (std::size_t i = 0; i < n; ++i) mass[bin_of(v[i])] += w ? w[i] : 1.0;
  std::array<std::size_t, K> at;
  std::array<double, K> before;
  for (std::size_t k = 0; k < K; ++k) {
    double cum = 0.0;
    std::size_t b = 0, last = 0;
    for (; b < bins; ++b) {
      if (mass[b] > 0.0) last = b;
      if (cum + mass[b] >= target[k] && mass[b] > 0.0) break;
      cum += mass[b];
    }
    if (b == bins) { // the target exceeds the total by rounding: the largest sample
      b = last;
      cum -= mass[b];
    }
    at[k] = b;
    before[k] = cum;
  }
  std::array<std::vector<std::pair<double, double>>, K> members;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = bin_of(v[i]);
    for (std::size_t k = 0; k < K; ++k)
      if (b == at[k]) members[k].push_back({v[i], w ? w[i] : 1.0});
  }
  for (std::size_t k = 0; k < K; ++k) q[k] = weighted_quantile(members[k], target[k] - before[k]);
  return q;
}

// The smallest and largest value. A function of its own: inlined into stats_of, GCC 12 packed the
// two into one vector kept on the stack, a store and a load per sample.
[[gnu::noinline]] std::pair<double, double> extremes(const double* v, std::size_t n) {
  double mn = v[0], mx = v[0];
  for (std::size_t i = 1; i < n; ++i) {
    mn = std::min(mn, v[i]);
    mx = std::max(mx, v[i]);
  }
  return {mn, mx};
}

// Mean, sd, effective size and extremes in sample order; the quartiles by selection. w is
// normalised (null: all equal).
weighted_stats stats_of(const double* v, const double* w, std::size_t n) {
  weighted_stats s;
  std::tie(s.min, s.max) = extremes(v, n);
  double sum = 0.0;
  if (!w) {
    for (std::size_t i = 0; i < n; ++i) sum += v[i];
    s.mean = sum / static_cast<double>(n);
    double var = 0.0;
    for (std::size_t i = 0; i < n; ++i) var += (v[i] - s.mean) * (v[i] - s.mean);
    s.sd = std::sqrt(std::max(0.0, var / static_cast<double>(n)));
    s.n_eff = static_cast<double>(n);
    // Quartile p is the sample at sorted position ceil(p n) - 1, the first whose count
    // reaches ceil(p n).
    const double nd = static_cast<double>(n);
    const auto q = quantiles<2>(v, nullptr, n, s.min, s.max,
                                {std::max(1.0, std::ceil(0.25 * nd)), std::max(1.0, std::ceil(0.75 * nd))});
    s.iqr = q[1] - q[0];
    return s;
  }
  double sw = 0.0, sw2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += w[i] * v[i];
    sw += w[i];
    sw2 += w[i] * w[i];
  }
  s.mean = sum / sw;
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) var += w[i] * (v[i] - s.mean) * (v[i] - s.mean);
  s.sd = std::sqrt(std::max(0.0, var / sw));
  s.n_eff = sw * sw / sw2;
  const auto q = quantiles<2>(v, w, n, s.min, s.max, {0.25 * sw, 0.75 * sw});
  s.iqr = q[1] - q[0];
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
  // Positions on the grid by a multiplication everywhere (a division per sample was a tenth of
  // multiply's time at N = 10^4); every position is computed by this same expression, so the
  // cells stay consistent.
  inv_delta_ = 1.0 / delta_;
  grid_.assign(g, 0.0); // sized first: cell_of() reads it
  std::vector<double> bins(g, 0.0);
  counts_.assign(g, 0);
  const double equal = 1.0 / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pos = (values[i] - lo_) * inv_delta_;
    std::size_t b = std::min(g - 2, static_cast<std::size_t>(pos)); // = cell_of(values[i])
    ++counts_[b];
    const double f = std::clamp(pos - static_cast<double>(b), 0.0, 1.0);
    const double wi = w ? w[i] : equal;
    bins[b] += wi * (1.0 - f);
    bins[b + 1] += wi * f;
  }
  const std::size_t taps = std::min(g - 1, static_cast<std::size_t>(std::ceil(7.0 * h_ / delta_)));
  std::vector<double> kernel(taps + 1);
  const double norm = 1.0 / (h_ * std::sqrt(2.0 * M_PI));
  for (std::size_t l = 0; l <= taps; ++l) {
    const double z = static_cast<double>(l) * delta_ / h_;
    kernel[l] = norm * std::exp(-0.5 * z * z);
  }
  for (std::size_t b = 0; b < g; ++b) {
    if (bins[b] == 0.0) continue;
    const std::size_t a0 = b >= taps ? b - taps : 0;
    const std::size_t a1 = std::min(g - 1, b + taps);
    for (std::size_t a = a0; a <= a1; ++a) grid_[a] += bins[b] * kernel[a > b ? a - b : b - a];
  }
  peak_ = *std::max_element(grid_.begin(), grid_.end());
}

// The binning cell of x (the same arithmetic as the constructor's, so that it is monotone in x
// and agrees with the cell every sample was put in); x below lo_ is cell 0.
std::size_t kde1d::cell_of(double x) const {
  if (!(x > lo_)) return 0;
  const double pos = (x - lo_) * inv_delta_;
  const std::size_t last = grid_.size() - 2;
  return pos >= static_cast<double>(last) ? last : std::min(last, static_cast<std::size_t>(pos));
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

void kde1d::build_extremes() const {
  std::call_once(extremes_once_, [this] {
    // The cells holding the 32 smallest and the 16 largest samples, from the counts; one pass
    // collects the samples up to a threshold one cell wider (a superset still holds the
    // nearest, and comparing values is cheaper than computing every sample's cell), then the
    // nearest are kept.
    const std::size_t n = values_.size(), g = grid_.size();
    const std::size_t m_lo = std::min(n, exact_window), m_hi = std::min(n, exact_window / 2);
    std::size_t c_lo = 0, seen = counts_[0];
    while (seen < m_lo) seen += counts_[++c_lo];
    std::size_t c_hi = g - 1;
    seen = counts_[c_hi];
    while (seen < m_hi) seen += counts_[--c_hi];
    const double t_lo = lo_ + static_cast<double>(c_lo + 2) * delta_;
    const double t_hi = lo_ + (static_cast<double>(c_hi) - 1.0) * delta_;
    for (std::size_t i = 0; i < n; ++i) {
      if (values_[i] <= t_lo) below_all_.push_back({values_[i], static_cast<std::uint32_t>(i)});
      if (values_[i] >= t_hi) above_all_.push_back({values_[i], static_cast<std::uint32_t>(i)});
    }
    std::sort(below_all_.begin(), below_all_.end());
    below_all_.resize(m_lo);
    std::sort(above_all_.begin(), above_all_.end());
    above_all_.erase(above_all_.begin(), above_all_.end() - std::ptrdiff_t(m_hi));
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

// log of sum_i w_i N(x; c_i, h) over the m centres c (value, original index).
double kde1d::exact_terms(double x, const std::pair<double, std::uint32_t>* c, std::size_t m) const {
  double terms[exact_window];
  double top = neg_inf;
  for (std::size_t j = 0; j < m; ++j) {
    const double z = (x - c[j].first) / h_;
    terms[j] = log_weight(c[j].second) - 0.5 * z * z;
    top = std::max(top, terms[j]);
  }
  if (top == neg_inf) return neg_inf;
  // Terms below e^-50 of the largest cannot change the sum (32 of them stay under its rounding).
  double sum = 0.0;
  for (std::size_t j = 0; j < m; ++j)
    if (terms[j] - top > -50.0) sum += std::exp(terms[j] - top);
  return top + std::log(sum) - std::log(h_) - log_sqrt_2pi;
}

double kde1d::log_density_exact(double x) const {
  // The centres of the sorted window [pos - 16, pos + 16) (clipped at the ends), pos being the
  // number of centres below x.
  build_extremes();
  if (!(x > min_)) return exact_terms(x, below_all_.data(), below_all_.size());
  if (x > max_) return exact_terms(x, above_all_.data(), above_all_.size());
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
  return exact_terms(x, lower.data(), lower.size());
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
    const std::size_t b = std::min(grid_.size() - 2, static_cast<std::size_t>(pos));
    const double f = pos - static_cast<double>(b);
    const double d = grid_[b] * (1.0 - f) + grid_[b + 1] * f;
    if (d > 1e-8 * peak_) return std::log(d);
  }
  return log_density_exact(x);
}

void kde1d::log_density(const double* x, std::size_t n, double* out) const {
  for (std::size_t i = 0; i < n; ++i) out[i] = log_density(x[i]);
}

double kde1d::relative_density(const double* x, std::size_t n, double* out) const {
  // Binned densities where they serve, log densities of the rest kept aside.
  std::vector<std::uint32_t> tail;
  std::vector<double> tail_log;
  const double floor = 1e-8 * peak_;
  const std::size_t last = grid_.size() - 2;
  double dmax = 0.0, lmax = neg_inf;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i];
    if (xi > lo_ && xi < hi_) {
      const double pos = (xi - lo_) * inv_delta_;
      const std::size_t b = std::min(last, static_cast<std::size_t>(pos));
      const double f = pos - static_cast<double>(b);
      const double d = grid_[b] * (1.0 - f) + grid_[b + 1] * f;
      if (d > floor) {
        out[i] = d;
        dmax = std::max(dmax, d);
        continue;
      }
    }
    out[i] = 0.0;
    const double l = std::isnan(xi) ? neg_inf : log_density_exact(xi);
    tail.push_back(static_cast<std::uint32_t>(i));
    tail_log.push_back(l);
    lmax = std::max(lmax, l);
  }
  const double ld = dmax > 0.0 ? std::log(dmax) : neg_inf;
  const double top = std::max(ld, lmax);
  if (top == neg_inf) return neg_inf;
  if (top == ld) {
    const double inv = 1.0 / dmax;
    for (std::size_t i = 0; i < n; ++i) out[i] *= inv;
  } else { // a tail density is the largest (all are tiny): every one through log space
    for (std::size_t i = 0; i < n; ++i)
      if (out[i] > 0.0) out[i] = std::exp(std::log(out[i]) - top);
  }
  for (std::size_t j = 0; j < tail.size(); ++j) out[tail[j]] = std::exp(tail_log[j] - top);
  return top;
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
