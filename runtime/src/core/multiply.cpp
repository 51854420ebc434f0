// multiply() for double and vector<double>: the one dispatcher (design in ces/multiply.hpp).
// It picks the strategy by the operands' forms, in this order, and each strategy lives in a file
// of its own (multiply_strategies.hpp): both Gaussian, the closed-form product (gaussian.cpp,
// gaussian_nd_rules.cpp);
// both exact, by mass; one exact, its atoms by the other's density; both sampled, x's samples
// reweighted by y's own density or by y's kernel density estimate, each handing over to its
// fallback when the reweighting collapses.
#include <ces/gaussian.hpp>
#include <ces/gaussian_mixture.hpp>
#include <ces/gaussian_nd.hpp>
#include <ces/multiply.hpp>

#include "core/multiply_strategies.hpp"

namespace ces::detail {

prob<double> multiply_double(const prob<double>& x, const prob<double>& y) {
  if (x.gaussian_form() && y.gaussian_form())
    if (auto g = gaussian_multiply(x, y)) return prob<double>::from_gaussian(std::move(g));
  if (x.mixture_form() || y.mixture_form()) // with a Gaussian or a mixture: every pair
    if (auto r = mixture_multiply(x, y)) return std::move(*r);
  if (x.is_exact() && y.is_exact()) return multiply_by_mass(x, y);
  if (x.is_exact()) return exact_by_density(x, y);
  if (y.is_exact()) return exact_by_density(y, x);
  if (y.density()) return reweight_by_own_density(x, y);
  return reweight_by_estimate(x, y);
}

prob<std::vector<double>> multiply_vector(const prob<std::vector<double>>& x,
                                          const prob<std::vector<double>>& y) {
  if (x.gaussian_form() && y.gaussian_form())
    if (auto r = gaussian_nd_multiply(x, y)) return std::move(*r);
  if (x.is_exact() && y.is_exact()) return multiply_by_mass(x, y);
  if (x.is_exact()) return exact_by_density(x, y);
  if (y.is_exact()) return exact_by_density(y, x);
  return reweight_by_density(x, y);
}

} // namespace ces::detail
