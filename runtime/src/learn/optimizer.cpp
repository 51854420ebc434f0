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
  // Norm without overflow: scale by the largest magnitude first.
  double amax = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = std::fabs(gradient[k]);
    if (!std::isfinite(a))
      throw error(fmt::format("optimizer: gradient entry {} is {} (not finite); no step taken",
                              k, gradient[k]));
    if (a > amax) amax = a;
  }
  double scale = 1.0;
  if (amax > 0.0) {
    double sum = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = gradient[k] / amax;
      sum += r * r;
    }
    const double norm = amax * std::sqrt(sum);
    if (norm > clip_) scale = clip_ / norm;
  }
  ++t_;
  const double c1 = 1.0 - std::pow(beta1_, double(t_));
  const double c2 = 1.0 - std::pow(beta2_, double(t_));
  for (std::size_t k = 0; k < n; ++k) {
    const double g = gradient[k] * scale;
    m_[k] = beta1_ * m_[k] + (1.0 - beta1_) * g;
    v_[k] = beta2_ * v_[k] + (1.0 - beta2_) * g * g;
    parameters[k] -= rate_ * (m_[k] / c1) / (std::sqrt(v_[k] / c2) + eps_);
  }
}

} // namespace ces
