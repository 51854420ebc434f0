// What every strategy of multiply() computes (multiply_strategies.hpp): weights from log
// densities, normalised with their effective sample size in one pass, and the scores a kernel
// density estimate passes on.
#include <ces/engine.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/density.hpp"
#include "core/multiply_strategies.hpp"

namespace ces::detail {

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

bool weights_from_logs(std::vector<double>& lw, double* ess) {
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

scores_ptr kde_scores(const prob<double>& of, const std::vector<double>& points, const kde1d* k) {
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

} // namespace ces::detail
