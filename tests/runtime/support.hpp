// Shared helpers for the runtime tests.
#pragma once

#include <ces/ces.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <string>
#include <vector>

namespace ces_test {

// Turns the parametric form (gaussian.hpp) on or off for one scope, restoring it afterwards.
class parametric_scope {
public:
  explicit parametric_scope(bool on) : old_(ces::config().parametric) {
    ces::config().parametric = on;
  }
  ~parametric_scope() { ces::config().parametric = old_; }
  parametric_scope(const parametric_scope&) = delete;
  parametric_scope& operator=(const parametric_scope&) = delete;

private:
  bool old_;
};

// The share of bin b of a k-bin histogram over [0, 1] that lies above 0.5: 1 for the upper bins,
// 0 for the lower ones, and half of the middle bin when k is odd (exact losses of "h > 0.5").
inline double share_above_half(std::size_t b, std::size_t k) {
  return 2 * b >= k ? 1.0 : 2 * b + 1 == k ? 0.5 : 0.0;
}

// Central finite differences of loss() in every parameter of net (training mode off while it runs,
// back on after, so the loss is evaluated without bookkeeping).
template <class Net, class Loss>
std::vector<double> finite_differences(Net& net, Loss&& loss) {
  ces::set_training(false);
  auto params = net.model().parameters();
  std::vector<double> fd(params.size());
  const double h = 1e-6;
  for (std::size_t j = 0; j < params.size(); ++j) {
    const double keep = params[j];
    params[j] = keep + h;
    const double up = loss();
    params[j] = keep - h;
    const double down = loss();
    params[j] = keep;
    fd[j] = (up - down) / (2 * h);
  }
  ces::set_training(true);
  return fd;
}

// Sets the sample count (and seeds the engine) for one test, restoring both afterwards.
class sampling {
public:
  explicit sampling(std::size_t n, std::uint64_t seed = 20261214)
      : old_(ces::config().samples), old_seed_(ces::current_seed()) {
    ces::config().samples = n;
    // CES_TEST_SEED re-runs the statistical tests under other seeds (to check that their
    // tolerances are calibrated, not lucky); CI uses the fixed default.
    if (const char* other = std::getenv("CES_TEST_SEED")) seed ^= std::strtoull(other, nullptr, 10);
    ces::seed(seed);
  }
  ~sampling() {
    ces::config().samples = old_;
    ces::seed(old_seed_);
  }
  sampling(const sampling&) = delete;
  sampling& operator=(const sampling&) = delete;

private:
  std::size_t old_;
  std::uint64_t old_seed_;
};

// |estimate - truth| <= k standard errors, with a message that shows all three.
inline void check_within(double estimate, double truth, double standard_error, double k = 5.0) {
  INFO("estimate " << estimate << ", truth " << truth << ", standard error " << standard_error
                   << ", allowed " << k << " SE");
  CHECK(std::abs(estimate - truth) <= k * standard_error);
}

// Normal density.
inline double normal_pdf(double x, double mean, double var) {
  return std::exp(-0.5 * (x - mean) * (x - mean) / var) / std::sqrt(2.0 * M_PI * var);
}

// Share of effective samples when N(m0, v0) samples are reweighted by the likelihood
// N(x; m1, v1): (E w)^2 / E w^2, by quadrature.
inline double ess_fraction(double m0, double v0, double m1, double v1) {
  double ew = 0.0, ew2 = 0.0;
  const double sd = std::sqrt(v0), dx = sd / 200.0;
  for (double x = m0 - 12 * sd; x <= m0 + 12 * sd; x += dx) {
    const double p = normal_pdf(x, m0, v0) * dx;
    const double w = normal_pdf(x, m1, v1);
    ew += p * w;
    ew2 += p * w * w;
  }
  return ew * ew / ew2;
}

template <class T>
std::string str(const ces::prob<T>& x) {
  return fmt::format("{}", x);
}

} // namespace ces_test
