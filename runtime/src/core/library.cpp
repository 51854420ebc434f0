// The distribution library (see library.hpp). NORMALND's factor and draw are in
// core/gaussian_nd.cpp (with Eigen, which stays out of the public headers).
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/gaussian.hpp>
#include <ces/gaussian_nd.hpp>
#include <ces/library.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "kernels/random.hpp"

namespace ces {
namespace {

constexpr double neg_inf = -std::numeric_limits<double>::infinity();

void require(bool ok, const char* message) {
  if (!ok) throw error(message);
}
// The message is formatted only when the check fails, in a function of its own: a library call
// in a filter's loop (a Gaussian NORMAL1D is a few tens of nanoseconds) pays one comparison.
template <class... A>
[[noreturn, gnu::cold, gnu::noinline]] void fail(fmt::format_string<A...> message, A&&... args) {
  throw error(fmt::format(message, std::forward<A>(args)...));
}
template <class... A>
[[gnu::always_inline]] inline void require(bool ok, fmt::format_string<A...> message, A&&... args) {
  if (!ok) [[unlikely]]
    fail(message, std::forward<A>(args)...);
}
void require_finite(const char* fn, const char* param, double v) {
  require(std::isfinite(v), "{}: {} = {} must be a finite number", fn, param, v);
}

template <class F>
struct density_fn final : detail::log_density<double> {
  explicit density_fn(F f) : f(f) {}
  double operator()(const double& v) const override { return f(v); }
  void evaluate(const double* v, std::size_t n, double* out) const override {
    for (std::size_t i = 0; i < n; ++i) out[i] = f(v[i]);
  }
  F f;
};
template <class F>
struct mass_fn final : detail::log_density<int> {
  explicit mass_fn(F f) : f(f) {}
  double operator()(const int& v) const override { return f(v); }
  F f;
};

// N values drawn in bulk by fill(out, n) (random.hpp), with the density log_pdf. The bulk draws
// are finite by construction (their uniforms are never 0 where a logarithm is taken).
template <class Fill, class F>
prob<double> sampled_bulk(Fill fill, F log_pdf) {
  const std::size_t n = detail::sample_count();
  std::vector<double> v(n);
  fill(v.data(), n);
  return prob<double>::from_checked_samples(std::move(v), {},
                                            std::make_shared<density_fn<F>>(log_pdf));
}

template <class Dist, class F>
prob<double> sampled_continuous(Dist dist, F log_pdf) {
  const std::size_t n = detail::sample_count();
  std::vector<double> v(n);
  auto& eng = detail::engine();
  for (double& x : v) x = dist(eng);
  return prob<double>::from_samples(std::move(v), {}, std::make_shared<density_fn<F>>(log_pdf));
}

template <class Dist, class F>
prob<int> sampled_discrete(Dist dist, F log_pmf) {
  const std::size_t n = detail::sample_count();
  std::vector<int> v(n);
  auto& eng = detail::engine();
  for (int& x : v) x = static_cast<int>(dist(eng));
  return prob<int>::from_samples(std::move(v), {}, std::make_shared<mass_fn<F>>(log_pmf));
}

double log_binomial_pmf(int n, double p, int k) {
  if (k < 0 || k > n) return neg_inf;
  const double lc = std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
  const double a = k == 0 ? 0.0 : k * std::log(p);
  const double b = k == n ? 0.0 : (n - k) * std::log1p(-p);
  return lc + a + b;
}

} // namespace

prob<double> UNIFORM1D(double a, double b) {
  require_finite("UNIFORM1D", "a", a);
  require_finite("UNIFORM1D", "b", b);
  require(b > a, "UNIFORM1D(a, b): b = {} must be greater than a = {}", b, a);
  const double log_p = -std::log(b - a);
  return sampled_bulk([a, b](double* out, std::size_t n) { detail::draw_uniform(out, n, a, b); },
                      [a, b, log_p](double v) { return v >= a && v <= b ? log_p : neg_inf; });
}

prob<double> NORMAL1D(double mean, double variance) {
  require_finite("NORMAL1D", "mean", mean);
  require_finite("NORMAL1D", "variance", variance);
  require(variance >= 0.0,
          "NORMAL1D(mean, variance): variance = {} is negative (the "
          "second argument is the variance, not the deviation)",
          variance);
  if (variance == 0.0) return prob<double>(mean);
  if (detail::parametric_enabled()) return detail::normal_parametric(mean, variance);
  const double sd = std::sqrt(variance);
  const double log_norm = -0.5 * std::log(2.0 * M_PI * variance);
  return sampled_bulk(
      [mean, sd](double* out, std::size_t n) { detail::draw_normal(out, n, mean, sd); },
      [mean, variance, log_norm](double v) {
        return log_norm - 0.5 * (v - mean) * (v - mean) / variance;
      });
}

prob<int> BERNOULLI(double p) {
  require(p >= 0.0 && p <= 1.0, "BERNOULLI(p): p = {} is outside [0, 1]", p);
  return prob<int>::from_weighted_atoms({0, 1}, {1.0 - p, p});
}

prob<int> UNIFORMINT(int a, int b) {
  require(b >= a, "UNIFORMINT(a, b): b = {} is less than a = {}", b, a);
  const long long count = static_cast<long long>(b) - a + 1;
  if (static_cast<unsigned long long>(count) <= config().effective_exact_limit()) {
    std::vector<int> v(static_cast<std::size_t>(count));
    std::vector<double> p(v.size(), 1.0 / static_cast<double>(count));
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = a + static_cast<int>(i);
    return prob<int>::from_weighted_atoms(std::move(v), std::move(p));
  }
  const double log_p = -std::log(static_cast<double>(count));
  return sampled_discrete(std::uniform_int_distribution<int>(a, b),
                          [a, b, log_p](int v) { return v >= a && v <= b ? log_p : neg_inf; });
}

prob<double> EXPONENTIAL(double rate) {
  require(std::isfinite(rate) && rate > 0.0,
          "EXPONENTIAL(rate): rate = {} must be a finite number > 0", rate);
  const double log_rate = std::log(rate);
  return sampled_bulk(
      [rate](double* out, std::size_t n) { detail::draw_exponential(out, n, rate); },
      [rate, log_rate](double v) { return v >= 0.0 ? log_rate - rate * v : neg_inf; });
}

prob<double> GAMMA(double shape, double scale) {
  require(std::isfinite(shape) && shape > 0.0,
          "GAMMA(shape, scale): shape = {} must be a finite number > 0", shape);
  require(std::isfinite(scale) && scale > 0.0,
          "GAMMA(shape, scale): scale = {} must be a finite number > 0", scale);
  const double log_norm = -std::lgamma(shape) - shape * std::log(scale);
  return sampled_continuous(
      std::gamma_distribution<double>(shape, scale), [shape, scale, log_norm](double v) {
        return v > 0.0 ? log_norm + (shape - 1.0) * std::log(v) - v / scale : neg_inf;
      });
}

prob<double> BETA(double a, double b) {
  require(std::isfinite(a) && a > 0.0, "BETA(a, b): a = {} must be a finite number > 0", a);
  require(std::isfinite(b) && b > 0.0, "BETA(a, b): b = {} must be a finite number > 0", b);
  // X / (X + Y) with X ~ Gamma(a), Y ~ Gamma(b) is Beta(a, b).
  struct beta_dist {
    std::gamma_distribution<double> x, y;
    double operator()(detail::scalar_engine& e) {
      const double gx = x(e), gy = y(e);
      return gx / (gx + gy);
    }
  };
  const double log_norm = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b);
  return sampled_continuous(
      beta_dist{std::gamma_distribution<double>(a, 1.0), std::gamma_distribution<double>(b, 1.0)},
      [a, b, log_norm](double v) {
        return v > 0.0 && v < 1.0 ? log_norm + (a - 1.0) * std::log(v) + (b - 1.0) * std::log1p(-v)
                                  : neg_inf;
      });
}

prob<int> POISSON(double mean) {
  require(std::isfinite(mean) && mean >= 0.0,
          "POISSON(mean): mean = {} must be a finite number >= 0", mean);
  if (mean == 0.0) return prob<int>(0);
  return sampled_discrete(std::poisson_distribution<int>(mean), [mean](int k) {
    return k >= 0 ? k * std::log(mean) - mean - std::lgamma(k + 1.0) : neg_inf;
  });
}

prob<int> BINOMIAL(int n, double p) {
  require(n >= 0, "BINOMIAL(n, p): n = {} is negative", n);
  require(p >= 0.0 && p <= 1.0, "BINOMIAL(n, p): p = {} is outside [0, 1]", p);
  if (p == 0.0) return prob<int>(0);
  if (p == 1.0) return prob<int>(n);
  if (static_cast<std::size_t>(n) + 1 <= config().effective_exact_limit()) {
    std::vector<int> v(static_cast<std::size_t>(n) + 1);
    std::vector<double> w(v.size());
    for (int k = 0; k <= n; ++k) {
      v[static_cast<std::size_t>(k)] = k;
      w[static_cast<std::size_t>(k)] = std::exp(log_binomial_pmf(n, p, k));
    }
    return prob<int>::from_weighted_atoms(std::move(v), std::move(w));
  }
  return sampled_discrete(std::binomial_distribution<int>(n, p),
                          [n, p](int k) { return log_binomial_pmf(n, p, k); });
}

prob<int> CATEGORICAL(const std::vector<double>& weights) {
  require(!weights.empty(), "CATEGORICAL: needs at least one weight");
  double sum = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    require(std::isfinite(weights[i]) && weights[i] >= 0.0,
            "CATEGORICAL: weight {} of category {} is not a finite number >= 0", weights[i], i);
    sum += weights[i];
  }
  require(sum > 0.0, "CATEGORICAL: the weights sum to 0");
  std::vector<int> v(weights.size());
  std::vector<double> p(weights.size());
  for (std::size_t i = 0; i < weights.size(); ++i) {
    v[i] = static_cast<int>(i);
    p[i] = weights[i] / sum;
  }
  return prob<int>::from_weighted_atoms(std::move(v), std::move(p));
}

prob<std::vector<double>> NORMALND(const std::vector<double>& mean,
                                   const std::vector<std::vector<double>>& covariance) {
  const std::size_t d = mean.size();
  require(d > 0, "NORMALND: the mean is empty");
  require(covariance.size() == d, "NORMALND: the covariance has {} rows for a mean of size {}",
          covariance.size(), d);
  std::vector<double> c(d * d);
  double scale = 1.0, asymmetry = 0.0;
  for (std::size_t i = 0; i < d; ++i) {
    require_finite("NORMALND", "mean element", mean[i]);
    require(covariance[i].size() == d, "NORMALND: covariance row {} has {} entries, not {}", i,
            covariance[i].size(), d);
    for (std::size_t j = 0; j < d; ++j) {
      require_finite("NORMALND", "covariance entry", covariance[i][j]);
      c[i * d + j] = covariance[i][j];
      scale = std::max(scale, std::abs(covariance[i][j]));
    }
  }
  for (std::size_t i = 0; i < d; ++i)
    for (std::size_t j = 0; j < i; ++j)
      asymmetry = std::max(asymmetry, std::abs(c[i * d + j] - c[j * d + i]));
  require(asymmetry <= 1e-9 * scale, "NORMALND: the covariance is not symmetric");
  // Both forms draw the d N normals in one bulk draw and factor the covariance there
  // (core/gaussian_nd.cpp): the Gaussian form's samples, when read, are the eager ones.
  return detail::normal_nd(mean, std::move(c));
}

} // namespace ces
