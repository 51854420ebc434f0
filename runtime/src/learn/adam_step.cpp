// Adam (Kingma & Ba 2015) with bias correction and gradient-norm clipping, one per approximator.
//
//   g   <- g * min(1, clip / |g|)            (Euclidean norm over all parameters; clip = 10)
//   t   <- t + 1
//   m   <- beta1 m + (1 - beta1) g           (beta1 = 0.9)
//   v   <- beta2 v + (1 - beta2) g^2         (beta2 = 0.999)
//   p   <- p - rate * (m / (1 - beta1^t)) / (sqrt(v / (1 - beta2^t)) + eps)   (eps = 1e-8)
//
// A gradient with a NaN or infinite entry is refused (ces::error) before anything changes: one
// bad step would otherwise poison the moment estimates, and every later step, for good.
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>

namespace ces {
namespace {

void check_rate(double r) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw error(fmt::format("learning rate must be a finite number > 0, got {}", r));
}

} // namespace

optimizer::optimizer(std::size_t parameter_count, double learning_rate)
    : rate_(learning_rate), m_(parameter_count, 0.0), v_(parameter_count, 0.0) {
  check_rate(learning_rate);
}

void optimizer::set_learning_rate(double r) {
  check_rate(r);
  rate_ = r;
}

void optimizer::step(std::span<double> parameters, std::span<const double> gradient) {
  const std::size_t n = m_.size();
  if (parameters.size() != n || gradient.size() != n)
    throw error("optimizer made for " + std::to_string(n) + " parameters was given " +
                std::to_string(parameters.size()) + " parameters and a gradient of " +
                std::to_string(gradient.size()));
  // Locals, not members, in the loops: parameters may alias *this as far as the compiler knows,
  // and it reloaded every member on every parameter.
  const double* g = gradient.data();
  double* p = parameters.data();
  double* m = m_.data();
  double* v = v_.data();
  // Norm without overflow: scale by the largest magnitude first. Finiteness is a flag checked
  // after the loop (a throw inside kept the loop from being vectorised).
  double amax = 0.0;
  bool finite = true;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = std::fabs(g[k]);
    finite = finite && a <= std::numeric_limits<double>::max();
    amax = a > amax ? a : amax;
  }
  if (!finite) {
    std::size_t k = 0;
    while (std::isfinite(g[k])) ++k;
    throw error(
        fmt::format("optimizer: gradient entry {} is {} (not finite); no step taken", k, g[k]));
  }
  double scale = 1.0;
  if (amax > 0.0) {
    double sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = g[k] / amax;
      sum += r * r;
    }
    const double norm = amax * std::sqrt(sum);
    if (norm > clip_) scale = clip_ / norm;
  }
  ++t_;
  const double b1 = beta1_, b2 = beta2_, rate = rate_, eps = eps_;
  const double c1 = 1.0 - std::pow(b1, double(t_));
  const double c2 = 1.0 - std::pow(b2, double(t_));
  // The same operations in the same order as one parameter at a time (IEEE division and square
  // root round the same in SIMD lanes), so vectorising changes no result.
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const double gk = g[k] * scale;
    m[k] = b1 * m[k] + (1.0 - b1) * gk;
    v[k] = b2 * v[k] + (1.0 - b2) * gk * gk;
    p[k] -= rate * (m[k] / c1) / (std::sqrt(v[k] / c2) + eps);
  }
}

} // namespace ces
