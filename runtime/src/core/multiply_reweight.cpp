// multiply() of two sampled values (multiply_strategies.hpp): x's samples reweighted by y's
// density, computed in log space (y's own density in one virtual call for all of x's samples;
// else the binned kernel density estimate of y's samples, whose relative densities are the
// weights directly), then resampled when the effective sample size drops below
// config().resample_ess * N. Below config().multiply_min_ess * N the reweighting counts as
// collapsed and the fallback of the value's type takes over (multiply_fallback.cpp).
#include <ces/engine.hpp>

#include <cmath>
#include <vector>

#include "core/density.hpp"
#include "core/multiply_strategies.hpp"

namespace ces::detail {
namespace {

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

} // namespace

prob<double> reweight_by_own_density(const prob<double>& x, const prob<double>& y) {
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
  return grid_product(x, y, log_density_of(x), log_density_of(y));
}

prob<double> reweight_by_estimate(const prob<double>& x, const prob<double>& y) {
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
  return grid_product(x, y, log_density_of(x), [&k](double v) { return k.log_density(v); });
}

prob<std::vector<double>> reweight_by_density(const prob<std::vector<double>>& x,
                                              const prob<std::vector<double>>& y) {
  const auto lqy = log_density_of(y);
  std::vector<double> w;
  if (reweight(x, y, lqy, w))
    return resample_if_degenerate(x.values(), std::move(w), decay_scores(x.scores()));
  return balanced_mixture(x, y, log_density_of(x), lqy);
}

} // namespace ces::detail
