// Sampled operations checked statistically: fixed seed, tolerances of 5 standard errors derived
// from the sample size (and, after reweighting, from the effective sample size).
#include "support.hpp"

#include <algorithm>

using namespace ces;
using ces_test::check_within;

namespace {
constexpr std::size_t n = 100000;
const double sqrt_n = std::sqrt(double(n));

// Standard error of a sample variance of a distribution with variance v and fourth central
// moment m4.
double var_se(double v, double m4, double n_eff) {
  return std::sqrt((m4 - v * v) / n_eff);
}
// Standard error of the q-quantile of a distribution with density f there.
double quantile_se(double q, double f) {
  return std::sqrt(q * (1 - q) / n) / f;
}
} // namespace

TEST_CASE("library distributions have their moments", "[statistics]") {
  ces_test::sampling s(n);
  const prob<double> u = UNIFORM1D(2.0, 5.0);
  check_within(mean(u), 3.5, std::sqrt(0.75) / sqrt_n);
  check_within(variance(u), 0.75, var_se(0.75, 81.0 / 80.0, n));
  const prob<double> g = NORMAL1D(1.0, 4.0);
  check_within(mean(g), 1.0, 2.0 / sqrt_n);
  check_within(variance(g), 4.0, var_se(4.0, 48.0, n));
  check_within(quantile(g, 0.975), 1.0 + 2.0 * 1.959963984540054,
               quantile_se(0.975, ces_test::normal_pdf(1.0 + 2.0 * 1.959963984540054, 1.0, 4.0)));
  const prob<double> e = EXPONENTIAL(2.0);
  check_within(mean(e), 0.5, 0.5 / sqrt_n);
  const prob<double> ga = GAMMA(3.0, 2.0); // mean 6, variance 12
  check_within(mean(ga), 6.0, std::sqrt(12.0) / sqrt_n);
  const prob<double> b = BETA(2.0, 3.0); // mean 0.4, variance 0.04
  check_within(mean(b), 0.4, 0.2 / sqrt_n);
  const prob<int> po = POISSON(3.0);
  check_within(mean(po), 3.0, std::sqrt(3.0) / sqrt_n);
  const prob<std::vector<double>> mv = NORMALND({1.0, -1.0}, {{1.0, 0.5}, {0.5, 2.0}});
  const std::vector<double> m = mean(mv);
  check_within(m[0], 1.0, 1.0 / sqrt_n);
  check_within(m[1], -1.0, std::sqrt(2.0) / sqrt_n);
  double cov = 0.0;
  for (const auto& v : mv.values()) cov += (v[0] - m[0]) * (v[1] - m[1]);
  cov /= double(n);
  // Var of the product of two jointly normal centred variables: s11 s22 + s12^2.
  check_within(cov, 0.5, std::sqrt(1.0 * 2.0 + 0.25) / sqrt_n);
}

TEST_CASE("sums and differences of independent samples", "[statistics]") {
  ces_test::sampling s(n);
  const prob<double> x = UNIFORM1D(0.0, 1.0);
  const prob<double> y = NORMAL1D(0.0, 1.0);
  const prob<double> z = x + y;
  const double v = 1.0 / 12.0 + 1.0;
  check_within(mean(z), 0.5, std::sqrt(v) / sqrt_n);
  // Fourth central moment of a sum of independent variables: m4x + 6 vx vy + m4y.
  const double m4 = 1.0 / 80.0 + 6.0 * (1.0 / 12.0) + 3.0;
  check_within(variance(z), v, var_se(v, m4, n));
  // x - x: two independent draws, variance 2/12, not 0.
  const prob<double> d = x - x;
  check_within(variance(d), 2.0 / 12.0, var_se(2.0 / 12.0, 2.0 / 80.0 + 6.0 / 144.0, n));
  const prob<double> yy = y - y; // N(0, 2)
  check_within(variance(yy), 2.0, var_se(2.0, 12.0, n));
  check_within(quantile(yy, 0.5), 0.0, quantile_se(0.5, ces_test::normal_pdf(0.0, 0.0, 2.0)));
  check_within(
      quantile(yy, 0.9), 1.2815515655446004 * std::sqrt(2.0),
      quantile_se(0.9, ces_test::normal_pdf(1.2815515655446004 * std::sqrt(2.0), 0.0, 2.0)));
}

TEST_CASE("products of independent samples", "[statistics]") {
  ces_test::sampling s(n);
  const prob<double> x = NORMAL1D(1.0, 0.25);
  const prob<double> y = UNIFORM1D(1.0, 3.0);
  const prob<double> z = x * y;
  const double ex2 = 1.25, ey2 = 1.0 / 3.0 + 4.0;
  const double v = ex2 * ey2 - 4.0;
  check_within(mean(z), 2.0, std::sqrt(v) / sqrt_n);
  // Var of a sample variance needs the fourth moment: bound it by the Gaussian-free estimate
  // from the samples themselves (its own estimate is consistent at this n).
  double m4 = 0.0;
  const double m = mean(z);
  for (double t : z.values()) m4 += std::pow(t - m, 4);
  m4 /= double(n);
  check_within(variance(z), v, var_se(v, m4, n));
}

TEST_CASE("lifted functions of samples", "[statistics]") {
  ces_test::sampling s(n);
  const prob<double> a = UNIFORM1D(0.0, M_PI);
  const prob<double> c = cos(a); // mean 0, variance 1/2, E cos^4 = 3/8
  check_within(mean(c), 0.0, std::sqrt(0.5) / sqrt_n);
  check_within(variance(c), 0.5, var_se(0.5, 3.0 / 8.0, n));
  const prob<double> e = exp(NORMAL1D(0.0, 1.0)); // lognormal: mean e^0.5, var (e-1)e
  check_within(mean(e), std::exp(0.5), std::sqrt((M_E - 1.0) * M_E) / sqrt_n);
  const prob<double> t = NORMAL1D(0.0, 1.0);
  const prob<double> r = t * cos(UNIFORM1D(0.0, 2.0 * M_PI)); // mean 0, variance 1/2
  check_within(mean(r), 0.0, std::sqrt(0.5) / sqrt_n);
  check_within(P(fabs(t) < 1.0), 0.6826894921370859, std::sqrt(0.2176 / n));
}

TEST_CASE("a sampled operand with an exact operand", "[statistics]") {
  ces_test::sampling s(n);
  const prob<int> coin = {{0, 0.5}, {1, 0.5}};
  const prob<double> a = UNIFORM1D(0.0, 1.0);
  const prob<double> z = a + coin * M_PI; // Table 1, lines 35-40, as a type-I expression
  check_within(mean(z), 0.5 + M_PI / 2, std::sqrt(1.0 / 12 + M_PI * M_PI / 4) / sqrt_n);
  // Stratified: exactly half of the samples took each atom.
  std::size_t high = 0;
  for (double v : z.values()) high += v > 2.0;
  CHECK(high == n / 2);
}

TEST_CASE("multiply of Gaussians matches the closed-form posterior", "[statistics][multiply]") {
  ces_test::sampling s(n);
  const prob<double> prior = NORMAL1D(0.0, 1.0);
  const prob<double> lik = NORMAL1D(1.0, 0.5);
  const prob<double> post = multiply(prior, lik);
  const double pv = 1.0 / (1.0 + 2.0), pm = pv * 2.0;
  const double n_eff = 1.0 / (1.0 / (ces_test::ess_fraction(0.0, 1.0, 1.0, 0.5) * n) + 1.0 / n);
  check_within(mean(post), pm, std::sqrt(pv / n_eff));
  check_within(variance(post), pv, var_se(pv, 3 * pv * pv, n_eff));
}

TEST_CASE("multiply of sampled Gaussians without densities (kernel density)",
          "[statistics][multiply]") {
  ces_test::sampling s(n);
  const prob<double> prior = NORMAL1D(0.0, 1.0) + 0.0; // + 0.0: no density any more
  const prob<double> lik = NORMAL1D(1.0, 0.5) + 0.0;
  REQUIRE_FALSE(lik.density());
  const prob<double> post = multiply(prior, lik);
  const double pv = 1.0 / 3.0, pm = 2.0 / 3.0;
  const double n_eff = 1.0 / (1.0 / (ces_test::ess_fraction(0.0, 1.0, 1.0, 0.5) * n) + 1.0 / n);
  check_within(mean(post), pm, std::sqrt(pv / n_eff));
  check_within(variance(post), pv, var_se(pv, 3 * pv * pv, n_eff));
}

TEST_CASE("multiply of poorly overlapping Gaussians does not collapse", "[statistics][multiply]") {
  ces_test::sampling s(n);
  // 6 prior standard deviations apart: plain reweighting keeps a handful of samples.
  const prob<double> prior = NORMAL1D(0.0, 1.0);
  const prob<double> lik = NORMAL1D(6.0, 0.25);
  REQUIRE(ces_test::ess_fraction(0.0, 1.0, 6.0, 0.25) < 0.01);
  const prob<double> post = multiply(prior, lik);
  const double pv = 1.0 / (1.0 + 4.0), pm = pv * 24.0;
  CHECK(post.size() == n);
  check_within(mean(post), pm, std::sqrt(pv / n));
  check_within(variance(post), pv, var_se(pv, 3 * pv * pv, n));
  // Ten standard deviations apart, and narrow: still the closed form.
  const prob<double> far = multiply(NORMAL1D(0.0, 1.0), NORMAL1D(10.0, 0.01));
  const double fv = 1.0 / (1.0 + 100.0), fm = fv * 1000.0;
  check_within(mean(far), fm, std::sqrt(fv / n));
  check_within(variance(far), fv, var_se(fv, 3 * fv * fv, n));
}

TEST_CASE("multiply of poorly overlapping samples without densities stays between them",
          "[statistics][multiply]") {
  ces_test::sampling s(n);
  const prob<double> a = NORMAL1D(0.0, 1.0) + 0.0;
  const prob<double> b = NORMAL1D(8.0, 1.0) + 0.0;
  const prob<double> post = multiply(a, b);
  CHECK(post.size() == n);
  // The product of the two kernel estimates lives between their extreme samples.
  const auto [amin, amax] = std::minmax_element(a.values().begin(), a.values().end());
  const auto [bmin, bmax] = std::minmax_element(b.values().begin(), b.values().end());
  CHECK(quantile(post, 0.01) > *amin);
  CHECK(quantile(post, 0.99) < *bmax);
  CHECK(mean(post) > 2.0);
  CHECK(mean(post) < 6.0);
  CHECK(std::isfinite(variance(post)));
}

TEST_CASE("multiply of a point mass with a sampled value keeps the point mass", "[multiply]") {
  ces_test::sampling s(1000);
  const prob<double> x = 2.0;
  const prob<double> m = multiply(x, NORMAL1D(0.0, 1.0));
  CHECK(ces_test::str(m) == "{{2, 1}}");
  const prob<double> m2 = multiply(NORMAL1D(0.0, 1.0) + 0.0, prob<double>{{-1.0, 0.5}, {3.0, 0.5}});
  REQUIRE(m2.is_exact());
  CHECK(mass(m2, -1.0) > 0.95); // -1 is far more likely under N(0, 1) than 3
}

TEST_CASE("multiply of sampled vectors matches the closed form", "[statistics][multiply]") {
  const std::size_t m = 20000;
  ces_test::sampling s(m);
  const prob<std::vector<double>> prior = NORMALND({0.0, 0.0}, {{1.0, 0.0}, {0.0, 1.0}});
  const prob<std::vector<double>> lik = NORMALND({1.0, -1.0}, {{1.0, 0.0}, {0.0, 1.0}});
  const auto post = multiply(prior, lik);
  const auto pm = mean(post); // closed form (0.5, -0.5), variance 0.5 per dimension
  const double n_eff = 1.0 / (1.0 / (ces_test::ess_fraction(0.0, 1.0, 1.0, 1.0) *
                                     ces_test::ess_fraction(0.0, 1.0, -1.0, 1.0) * m) +
                              1.0 / m);
  check_within(pm[0], 0.5, std::sqrt(0.5 / n_eff));
  check_within(pm[1], -0.5, std::sqrt(0.5 / n_eff));
}

TEST_CASE("truncate drops the least likely mass of samples", "[statistics][truncate]") {
  ces_test::sampling s(n);
  prob<double> x = NORMAL1D(0.0, 1.0);
  x.truncate(0.05);
  CHECK(x.size() == n);
  // What is left is N(0, 1) restricted to |x| < 1.96: variance 1 - 2 z phi(z) / 0.95.
  const double z = 1.959963984540054;
  const double v = 1.0 - 2.0 * z * ces_test::normal_pdf(z, 0.0, 1.0) / 0.95;
  // Resampling back to N duplicates samples: about half as many independent ones.
  check_within(mean(x), 0.0, std::sqrt(v / (n / 2.0)));
  check_within(variance(x), v, var_se(v, 3 * v * v, n / 2.0));
  double far = 0.0;
  for (double t : x.values()) far = std::max(far, std::fabs(t));
  CHECK(far < z + 0.02);
  // Without a density (kernel estimate) the same holds.
  prob<double> y = probtrunc(NORMAL1D(0.0, 1.0) + 0.0, 0.05);
  check_within(variance(y), v, var_se(v, 3 * v * v, n / 2.0));
}
