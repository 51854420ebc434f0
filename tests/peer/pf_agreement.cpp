// CES and Orocos BFL filter the same scenario (bench/pf_filters.hpp, the models the benchmark
// times) to the same posterior: the mean and the spread of every coordinate agree within five
// standard errors derived from N, and each filter's mean is near the true state. In 1-D the
// model is linear and Gaussian, so the exact posterior (a Kalman filter) is the reference too.
//
// Standard errors: a particle filter's estimate of a posterior mean has variance c * sd^2 / N,
// sd the posterior's spread, where c >= 1 grows with the weight variance and the resampling
// steps behind it (for N i.i.d. draws c = 1; for the spread, c * sd^2 / (2N)). c depends on the
// filter and the scenario, not on N; the values below are measured (docs/performance.md, "The
// particle-filter peer") and rounded up. CES_TEST_SEED re-runs the test under other seeds (the
// scenario, the CES engine, and an offset into BFL's own generator, which cannot be reseeded).
#include "pf_filters.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace {

constexpr std::size_t particles = 20000;
constexpr std::size_t steps = 20;
constexpr double z_bound = 5.0;

// Variance inflations c (header comment). Measured over 60 seeded scenarios at N = 10^3 and at
// 10^4 (mean squared z-scores; the 2-D ones from pairs of filters of one kind): 1-D means 2.2-3.2,
// spreads at most 1.9; 2-D pose means 8.2-12.4, spreads at most 6.9, alike for CES and BFL. The
// 2-D means are heavy-tailed: single scenarios reach z^2 = 392 (N = 10^4) and, with
// CES_TEST_SEED=19 here, 812 against a mean of 8-16, for BFL against BFL as for CES against BFL;
// their bound is set from those (z_bound^2 * (c_ces_2d + c_bfl_2d) / 2 = 1000).
constexpr double c_ces_1d = 4.0, c_bfl_1d = 4.0;
constexpr double c_ces_2d = 40.0, c_bfl_2d = 40.0;
constexpr double c_spread_1d = 2.0, c_spread_2d = 8.0;

std::uint64_t test_seed() {
  const char* other = std::getenv("CES_TEST_SEED");
  return other ? std::strtoull(other, nullptr, 10) : 0;
}

// Advances BFL's process-wide generator by a seed-dependent number of draws.
void offset_bfl_generator(std::uint64_t seed) {
  for (std::uint64_t k = 0; k < 1000 * seed; ++k) (void)BFL::runif();
}

} // namespace

TEST_CASE("pf 1-D: CES and BFL reach the Kalman filter's posterior") {
  const std::uint64_t seed = test_seed();
  const auto s = ces::pf::make_scenario1d(steps, 31 + seed);
  ces::seed(20261217 ^ seed);
  offset_bfl_generator(seed);
  ces::pf::ces_filter1d ces_pf(s, particles);
  ces::pf::bfl_filter1d bfl_pf(s, particles);
  double m = s.prior_mean, P = s.prior_var; // the exact posterior
  for (std::size_t k = 0; k < steps; ++k) {
    ces_pf.update(s.z[k]);
    bfl_pf.update(s.z[k]);
    m += s.u;
    P += s.q;
    const double gain = P / (P + s.r);
    m += gain * (s.z[k] - m);
    P *= 1.0 - gain;
  }
  const double sd = std::sqrt(P), n = double(particles);
  const auto c = ces_pf.posterior(), b = bfl_pf.posterior();
  INFO("exact " << m << " +- " << sd << ", CES " << c.mean << " +- " << c.sd << ", BFL " << b.mean
                << " +- " << b.sd << ", truth " << s.truth.back());
  CHECK(std::abs(c.mean - m) <= z_bound * sd * std::sqrt(c_ces_1d / n));
  CHECK(std::abs(b.mean - m) <= z_bound * sd * std::sqrt(c_bfl_1d / n));
  CHECK(std::abs(c.mean - b.mean) <= z_bound * sd * std::sqrt((c_ces_1d + c_bfl_1d) / n));
  CHECK(std::abs(c.sd - sd) <= z_bound * sd * std::sqrt(c_spread_1d / (2 * n)));
  CHECK(std::abs(b.sd - sd) <= z_bound * sd * std::sqrt(c_spread_1d / (2 * n)));
  // The truth is one draw from the exact posterior.
  CHECK(std::abs(c.mean - s.truth.back()) <= z_bound * sd);
  CHECK(std::abs(b.mean - s.truth.back()) <= z_bound * sd);
}

TEST_CASE("pf 2-D pose: CES and BFL agree on the posterior") {
  const std::uint64_t seed = test_seed();
  const auto s = ces::pf::make_scenario2d(steps, 47 + seed);
  ces::seed(20261218 ^ seed);
  offset_bfl_generator(seed);
  ces::pf::ces_filter2d ces_pf(s, particles);
  ces::pf::bfl_filter2d bfl_pf(s, particles);
  for (std::size_t k = 0; k < steps; ++k) {
    ces_pf.update(s.z[k]);
    bfl_pf.update(s.z[k]);
  }
  const double n = double(particles);
  for (std::size_t d = 0; d < 3; ++d) {
    const auto c = ces_pf.posterior(d), b = bfl_pf.posterior(d);
    const double sd = b.sd;
    INFO("coordinate " << d << ": CES " << c.mean << " +- " << c.sd << ", BFL " << b.mean << " +- "
                       << b.sd << ", truth " << s.truth.back()[d]);
    CHECK(std::abs(c.mean - b.mean) <= z_bound * sd * std::sqrt((c_ces_2d + c_bfl_2d) / n));
    CHECK(std::abs(c.sd - b.sd) <= z_bound * sd * std::sqrt(2 * c_spread_2d / (2 * n)));
    CHECK(std::abs(c.mean - s.truth.back()[d]) <= z_bound * c.sd);
    CHECK(std::abs(b.mean - s.truth.back()[d]) <= z_bound * b.sd);
  }
}
