// The statistics of weighted samples a kernel density estimate starts from (sample_stats.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/sample_stats.hpp"

namespace ces::detail {
namespace {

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

// The smallest value, the largest and the sum of the values (w null) or of w·v, w and w² (the
// pass the mean needs anyway, so the extremes cost no pass of their own). A function of its own:
// inlined into stats_of, GCC 12 packed min and max into one vector kept on the stack, a store
// and a load per sample.
struct first_sums {
  double mn, mx, sum, sw, sw2;
};
[[gnu::noinline]] first_sums extremes_and_sums(const double* v, const double* w, std::size_t n) {
  double mn = v[0], mx = v[0], sum = 0.0;
  if (!w) {
    for (std::size_t i = 0; i < n; ++i) {
      mn = std::min(mn, v[i]);
      mx = std::max(mx, v[i]);
      sum += v[i];
    }
    return {mn, mx, sum, 0.0, 0.0};
  }
  double sw = 0.0, sw2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mn = std::min(mn, v[i]);
    mx = std::max(mx, v[i]);
    sum += w[i] * v[i];
    sw += w[i];
    sw2 += w[i] * w[i];
  }
  return {mn, mx, sum, sw, sw2};
}

// A histogram of the samples: equal bins over [min, max] (the bin index is monotone in the
// value, so the sorted order is the bins' order), counted in the variance's pass.
struct histogram {
  std::size_t bins;
  double mn, scale;
  std::vector<std::uint32_t> count;
  std::vector<double> mass; // with unequal weights only; with equal ones the counts, exactly
  std::size_t bin_of(double x) const {
    const double p = (x - mn) * scale;
    return p >= static_cast<double>(bins - 1) ? bins - 1 : index_of(p);
  }
  double mass_of(std::size_t b, bool weighted) const {
    return weighted ? mass[b] : static_cast<double>(count[b]);
  }
};

// The histogram and the weighted sum of squared deviations from the mean, in one pass in
// sample order.
histogram histogram_and_variance(const double* v, const double* w, std::size_t n,
                                 const weighted_stats& s, double& var) {
  histogram h;
  h.bins = std::clamp<std::size_t>(n / 16, 1, 4096);
  h.mn = s.min;
  h.scale = static_cast<double>(h.bins) / (s.max - s.min);
  h.count.assign(h.bins, 0);
  var = 0.0;
  if (!w) {
    for (std::size_t i = 0; i < n; ++i) {
      var += (v[i] - s.mean) * (v[i] - s.mean);
      ++h.count[h.bin_of(v[i])];
    }
  } else {
    h.mass.assign(h.bins, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      var += w[i] * (v[i] - s.mean) * (v[i] - s.mean);
      const std::size_t b = h.bin_of(v[i]);
      ++h.count[b];
      h.mass[b] += w[i];
    }
  }
  return h;
}

// Each bin's role in the collecting pass: bit k, it holds quartile k (before[k]: the mass of
// the bins below it); bit 2, it is among the lowest bins holding the m_lo smallest samples;
// bit 3, among the highest holding the m_hi largest.
std::vector<std::uint8_t> bin_roles(const histogram& h, bool weighted,
                                    const std::array<double, 2>& target, std::size_t m_lo,
                                    std::size_t m_hi, std::array<double, 2>& before) {
  std::vector<std::uint8_t> role(h.bins, 0);
  for (std::size_t k = 0; k < 2; ++k) {
    double cum = 0.0;
    std::size_t b = 0, last = 0;
    for (; b < h.bins; ++b) {
      const double m = h.mass_of(b, weighted);
      if (m > 0.0) last = b;
      if (cum + m >= target[k] && m > 0.0) break;
      cum += m;
    }
    if (b == h.bins) { // the target exceeds the total by rounding: the largest sample
      b = last;
      cum -= h.mass_of(b, weighted);
    }
    role[b] |= std::uint8_t(1u << k);
    before[k] = cum;
  }
  for (std::size_t b = 0, seen = 0; seen < m_lo; seen += h.count[b++]) role[b] |= 4;
  for (std::size_t b = h.bins, seen = 0; seen < m_hi; seen += h.count[--b]) role[b - 1] |= 8;
  return role;
}

} // namespace

// Mean, sd and effective size in sample order; the weighted quartiles and the extreme windows
// without sorting every sample. w is normalised (null: all equal).
//
// The samples are counted into a histogram in the variance's pass; the bin where the cumulative
// weight reaches each quartile is found from the bins' sums, and so are the lowest bins holding
// the `exact_window` smallest samples and the highest holding the exact_window / 2 largest. One
// more pass collects the samples of those few bins; the quartiles are selected exactly in their
// bin and the extremes sorted from theirs, so every result is what a full sort would give.
weighted_stats stats_of(const double* v, const double* w, std::size_t n) {
  weighted_stats s;
  const first_sums f = extremes_and_sums(v, w, n);
  s.min = f.mn;
  s.max = f.mx;
  const double nd = static_cast<double>(n);
  double sw = nd;
  std::array<double, 2> target;
  if (!w) {
    s.mean = f.sum / nd;
    s.n_eff = nd;
    // Quartile p is the sample at sorted position ceil(p n) - 1, the first whose count reaches
    // ceil(p n).
    target = {std::max(1.0, std::ceil(0.25 * nd)), std::max(1.0, std::ceil(0.75 * nd))};
  } else {
    sw = f.sw;
    s.mean = f.sum / sw;
    s.n_eff = sw * sw / f.sw2;
    target = {0.25 * sw, 0.75 * sw};
  }
  const std::size_t m_lo = std::min(n, exact_window), m_hi = std::min(n, exact_window / 2);
  if (!(s.max > s.min)) { // all equal: no bins; the extremes are the first and last indices
    double var = 0.0;
    for (std::size_t i = 0; i < n; ++i) var += (w ? w[i] : 1.0) * (v[i] - s.mean) * (v[i] - s.mean);
    s.sd = std::sqrt(std::max(0.0, var / sw));
    for (std::size_t i = 0; i < m_lo; ++i)
      s.lowest.push_back({v[i], static_cast<std::uint32_t>(i)});
    for (std::size_t i = n - m_hi; i < n; ++i)
      s.highest.push_back({v[i], static_cast<std::uint32_t>(i)});
    return s;
  }
  double var = 0.0;
  const histogram h = histogram_and_variance(v, w, n, s, var);
  s.sd = std::sqrt(std::max(0.0, var / sw));
  std::array<double, 2> before;
  const std::vector<std::uint8_t> role = bin_roles(h, w != nullptr, target, m_lo, m_hi, before);
  std::array<std::vector<std::pair<double, double>>, 2> members;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t r = role[h.bin_of(v[i])];
    if (r == 0) continue;
    const std::pair<double, std::uint32_t> vi{v[i], static_cast<std::uint32_t>(i)};
    if (r & 1) members[0].push_back({v[i], w ? w[i] : 1.0});
    if (r & 2) members[1].push_back({v[i], w ? w[i] : 1.0});
    if (r & 4) s.lowest.push_back(vi);
    if (r & 8) s.highest.push_back(vi);
  }
  const double q0 = weighted_quantile(members[0], target[0] - before[0]);
  const double q1 = weighted_quantile(members[1], target[1] - before[1]);
  s.iqr = q1 - q0;
  std::partial_sort(s.lowest.begin(), s.lowest.begin() + std::ptrdiff_t(m_lo), s.lowest.end());
  s.lowest.resize(m_lo);
  std::sort(s.highest.begin(), s.highest.end());
  s.highest.erase(s.highest.begin(), s.highest.end() - std::ptrdiff_t(m_hi));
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

} // namespace ces::detail
