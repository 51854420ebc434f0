// multiply() and sampled truncation for double and vector<double> (design in multiply.hpp).
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/multiply.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>

#include "density.hpp"

namespace ces::detail {
namespace {

constexpr double neg_inf = -std::numeric_limits<double>::infinity();

// Divides the weights by their sum and returns their effective sample size, in the one pass.
double normalise_with_ess(std::vector<double>& w, double sum) {
  const double inv = 1.0 / sum;
  double s = 0.0, s2 = 0.0;
  for (double& v : w) {
    v *= inv;
    s += v;
    s2 += v * v;
  }
  return s2 > 0.0 ? s * s / s2 : 0.0;
}

// exp(lw - max) normalised; false when every log weight is -inf. ess (optional) receives the
// effective sample size of the result, computed in the normalising pass: the same sums in the
// same order as normalize() and effective_sample_size(), one pass over the weights instead of
// three.
bool weights_from_logs(std::vector<double>& lw, double* ess = nullptr) {
  double m = neg_inf;
  for (double v : lw) m = std::max(m, v);
  if (m == neg_inf || std::isnan(m)) return false;
  double sum = 0.0;
  for (double& v : lw) sum += (v = std::isnan(v) ? 0.0 : std::exp(v - m));
  if (!(sum > 0.0) || !std::isfinite(sum)) return false;
  const double e = normalise_with_ess(lw, sum);
  if (ess) *ess = e;
  return true;
}

// The exact side's atoms, each weighted by the other side's density there.
template <class T, class Density>
prob<T> atoms_by_density(const prob<T>& atoms, const Density& log_q) {
  std::vector<T> v;
  std::vector<double> lw;
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const double l = std::log(atoms.weight(i)) + log_q(atoms.values()[i]);
    if (l > neg_inf) {
      v.push_back(atoms.values()[i]);
      lw.push_back(l);
    }
  }
  if (v.empty() || !weights_from_logs(lw)) throw_no_common_support("multiply");
  return prob<T>::from_weighted_atoms(std::move(v), std::move(lw));
}

// x's samples reweighted by log_q; an empty optional-like result (size 0) when collapsed.
template <class T, class Density>
bool reweight(const prob<T>& x, const prob<T>& y, const Density& log_q, std::vector<double>& w) {
  const std::size_t n = x.size();
  w.resize(n);
  if (y.density())
    y.density()->evaluate(x.values().data(), n, w.data()); // one virtual call, a tight loop
  else
    for (std::size_t i = 0; i < n; ++i) w[i] = log_q(x.values()[i]);
  if (!x.weights().empty())
    for (std::size_t i = 0; i < n; ++i) w[i] += std::log(x.weights()[i]);
  if (!weights_from_logs(w)) return false;
  return effective_sample_size(w, n) >= config().multiply_min_ess * static_cast<double>(n);
}

// Poor overlap, double: the product of the two densities on an adaptive grid, sampled afresh.
prob<double> grid_product(const prob<double>& x, const prob<double>& y,
                          const std::function<double(double)>& lqx,
                          const std::function<double(double)>& lqy) {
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

// The score of a kernel density estimate of `of` at each of `points`: the responsibility-
// weighted scores of its samples (docs/learning.md). k: of's estimate
// when the caller has built it already.
scores_ptr kde_scores(const prob<double>& of, const std::vector<double>& points,
                      const kde1d* k = nullptr) {
  if (!of.scores() || of.density() || of.is_exact()) return nullptr;
  std::unique_ptr<kde1d> own;
  if (!k) {
    own = std::make_unique<kde1d>(of.values().data(), of.weights_or_null(), of.size());
    k = own.get();
  }
  const std::size_t m = k->window_size();
  std::vector<std::uint32_t> cols(points.size() * m);
  std::vector<double> r(points.size() * m);
  for (std::size_t i = 0; i < points.size(); ++i)
    k->responsibilities(points[i], &cols[i * m], &r[i * m]);
  return add_weighted_scores(nullptr, points.size(), of.scores(), cols, r, m);
}

// Exact atoms of `atoms` weighted by the density of `other`, with their scores.
prob<double> atoms_by_density_scored(const prob<double>& atoms, const prob<double>& other) {
  prob<double> r = atoms_by_density(atoms, log_density_of(other));
  if (atoms.scores() || other.scores()) {
    std::vector<std::uint32_t> kept;
    for (std::size_t i = 0, j = 0; i < atoms.size() && j < r.size(); ++i)
      if (atoms.values()[i] == r.values()[j]) {
        kept.push_back(static_cast<std::uint32_t>(i));
        ++j;
      }
    r.set_scores(add_scores(gather_scores(atoms.scores(), kept), kde_scores(other, r.values())));
  }
  return r;
}

} // namespace

prob<double> multiply_double(const prob<double>& x, const prob<double>& y) {
  if (x.is_exact() && y.is_exact()) return multiply_by_mass(x, y);
  if (x.is_exact()) return atoms_by_density_scored(x, y);
  if (y.is_exact()) return atoms_by_density_scored(y, x);
  if (y.density()) {
    // y's own density, in one virtual call for all of x's samples.
    const std::size_t n = x.size();
    std::vector<double> w(n);
    y.density()->evaluate(x.values().data(), n, w.data());
    if (!x.weights().empty())
      for (std::size_t i = 0; i < n; ++i) w[i] += std::log(x.weights()[i]);
    double ess = 0.0;
    if (weights_from_logs(w, &ess) && ess >= config().multiply_min_ess * static_cast<double>(n)) {
      scores_ptr scores;
      if (x.scores() || y.scores())
        scores = add_scores(decay_scores(x.scores()), kde_scores(y, x.values()));
      // w: exp(l - max l) (NaN as 0) over their finite sum > 0, each finite and >= 0.
      return resample_if_degenerate(x.values(), std::move(w), std::move(scores), ess, true);
    }
    detail::count_multiply_fallback();
    return grid_product(x, y, log_density_of(x), log_density_of(y));
  }
  // y is known by its samples only: its kernel density estimate, whose relative densities are
  // the weights directly (no log and exp per sample where the binned estimate serves).
  // normalize() and effective_sample_size() are fused into the passes that produce the weights:
  // the same sums in the same order, two passes over the weights fewer.
  const std::size_t n = x.size();
  const kde1d k(y.values().data(), y.weights_or_null(), y.size());
  std::vector<double> w(n);
  double sum = 0.0, ess = 0.0;
  bool ok = k.relative_density(x.values().data(), n, w.data(), &sum) > neg_inf;
  if (ok && !x.weights().empty()) {
    sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += (w[i] *= x.weights()[i]);
  }
  ok = ok && sum > 0.0 && std::isfinite(sum);
  if (ok) {
    ess = normalise_with_ess(w, sum);
    ok = ess >= config().multiply_min_ess * static_cast<double>(n);
  }
  if (ok) {
    scores_ptr scores;
    if (x.scores() || y.scores())
      scores = add_scores(decay_scores(x.scores()), kde_scores(y, x.values(), &k));
    return resample_if_degenerate(x.values(), std::move(w), std::move(scores), ess);
  }
  // The grid fallback draws fresh samples: scores do not pass through it (docs/learning.md).
  detail::count_multiply_fallback();
  return grid_product(x, y, log_density_of(x), [&k](double v) { return k.log_density(v); });
}

prob<std::vector<double>> multiply_vector(const prob<std::vector<double>>& x,
                                          const prob<std::vector<double>>& y) {
  using vec = std::vector<double>;
  if (x.is_exact() && y.is_exact()) return multiply_by_mass(x, y);
  if (x.is_exact()) return atoms_by_density(x, log_density_of(y));
  if (y.is_exact()) return atoms_by_density(y, log_density_of(x));
  const auto lqy = log_density_of(y);
  std::vector<double> w;
  if (reweight(x, y, lqy, w))
    return resample_if_degenerate(x.values(), std::move(w), decay_scores(x.scores()));
  // Poor overlap: a balanced mixture of both sample sets (multiple importance sampling with the
  // balance heuristic). A pooled point v from either set has weight
  //   u(v) * qx(v) qy(v) / (qx(v)/2 + qy(v)/2),  u = its own set's weight / 2.
  detail::count_multiply_fallback();
  const auto lqx = log_density_of(x);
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

namespace {
// Drop the lowest-density eps of mass (lq: each sample's log density), then resample back to N.
// Samples are dropped in ascending order of density while the dropped mass stays within eps
// (never all of them); only the lowest ones need ordering, so a partial sort of a few more
// than eps * n of them (a selection, then a sort of those) replaces a full sort, widened in the
// rare case that is not enough.
template <class T>
void truncate_by_density(prob<T>& x, double eps, const std::vector<double>& lq) {
  const std::size_t n = x.size();
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = x.weight(i);
  std::vector<std::pair<double, std::uint32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = {lq[i], static_cast<std::uint32_t>(i)};
  std::size_t sorted = std::min(n, 2 * static_cast<std::size_t>(eps * static_cast<double>(n)) + 64);
  for (;;) {
    // Selection, then a sort of the selected (a partial_sort's heap cost more at N = 1000).
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(sorted), order.end());
    std::sort(order.begin(), order.begin() + std::ptrdiff_t(sorted));
    double dropped = 0.0;
    std::size_t r = 0;
    for (; r + 1 < n && r < sorted; ++r) {
      const std::size_t i = order[r].second;
      if (dropped + w[i] > eps) break;
      dropped += w[i];
    }
    if (r < sorted || sorted == n) {
      for (std::size_t j = 0; j < r; ++j) w[order[j].second] = 0.0;
      break;
    }
    sorted = std::min(n, 2 * sorted); // every ordered sample fitted: order more
  }
  const std::size_t count = sample_count();
  const auto idx = resample_indices(w.data(), n, count);
  std::vector<T> out;
  out.reserve(count);
  for (auto i : idx) out.push_back(x.values()[i]);
  x = prob<T>::from_checked_samples(std::move(out), {}, {}, gather_scores(x.scores(), idx));
}
} // namespace

void truncate_sampled(prob<double>& x, double eps) {
  std::vector<double> lq(x.size());
  if (!x.density() && !x.is_exact()) {
    const kde1d k(x.values().data(), x.weights_or_null(), x.size());
    k.log_density(x.values().data(), x.size(), lq.data());
  } else {
    const auto log_q = log_density_of(x);
    for (std::size_t i = 0; i < x.size(); ++i) lq[i] = log_q(x.values()[i]);
  }
  truncate_by_density(x, eps, lq);
}

void truncate_sampled(prob<std::vector<double>>& x, double eps) {
  const auto log_q = log_density_of(x);
  std::vector<double> lq(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) lq[i] = log_q(x.values()[i]);
  truncate_by_density(x, eps, lq);
}

} // namespace ces::detail
