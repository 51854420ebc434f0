// multiply(x, f) and multiply(x, log_likelihood(f)): Bayes rule with a measurement model
// (likelihood.hpp). Exact cases against the closed form to rounding, sampled cases against the
// posterior's moments within 5 standard errors (the weights' effective sample size), and the
// thread-count invariance bit for bit.
#include <ces/ces.hpp>
#include <ces/parallel.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "support.hpp"

using namespace ces;

TEST_CASE("likelihood update of an exact value is Bayes rule on its atoms") {
  const prob<int> x = {{1, 0.2}, {2, 0.3}, {3, 0.5}};
  double log_evidence = 0.0;
  const prob<int> z = multiply(
      x, [](int v) { return double(v); }, &log_evidence);
  REQUIRE(z.is_exact());
  REQUIRE(z.size() == 3);
  const double evidence = 0.2 * 1 + 0.3 * 2 + 0.5 * 3; // 2.3
  // The weights pass through log and exp: equal to the closed form to a few ulps.
  CHECK(z.weights()[0] == Approx(0.2 / evidence).epsilon(1e-14));
  CHECK(z.weights()[1] == Approx(0.6 / evidence).epsilon(1e-14));
  CHECK(z.weights()[2] == Approx(1.5 / evidence).epsilon(1e-14));
  CHECK(log_evidence == Approx(std::log(evidence)).epsilon(1e-14));
}

TEST_CASE("the log-domain form gives the same posterior as the likelihood form") {
  const prob<int> x = {{0, 0.25}, {1, 0.25}, {2, 0.5}};
  const prob<int> a = multiply(x, [](int v) { return std::exp(-0.5 * v * v); });
  const prob<int> b = multiply(x, log_likelihood([](int v) { return -0.5 * v * v; }));
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a.values()[i] == b.values()[i]);
    CHECK(a.weights()[i] == Approx(b.weights()[i]).epsilon(1e-14));
  }
}

TEST_CASE("atoms of likelihood 0 leave an exact posterior, and all 0 is an error") {
  const prob<int> x = {{1, 0.5}, {2, 0.25}, {3, 0.25}};
  const prob<int> z = multiply(x, [](int v) { return v == 2 ? 0.0 : 1.0; });
  REQUIRE(z.size() == 2);
  CHECK(mass(z, 1) == Approx(2.0 / 3.0).epsilon(1e-14));
  CHECK(mass(z, 2) == 0.0);
  CHECK_THROWS_WITH(multiply(x, [](int) { return 0.0; }),
                    Catch::Contains("the likelihood is 0 for every value"));
  CHECK_THROWS_WITH(multiply(x, log_likelihood([](int) { return -INFINITY; })),
                    Catch::Contains("impossible under every value"));
}

TEST_CASE("a negative or NaN likelihood is refused, naming the value") {
  const prob<int> x = {{1, 0.5}, {2, 0.5}};
  CHECK_THROWS_WITH(multiply(x, [](int v) { return v == 2 ? -1.0 : 1.0; }),
                    Catch::Contains("likelihood of value 1 is -1"));
  CHECK_THROWS_WITH(multiply(x, log_likelihood([](int) { return NAN; })),
                    Catch::Contains("log likelihood of value 0 is nan"));
}

TEST_CASE("a sampled normal prior times a normal likelihood has the closed-form posterior") {
  // Prior N(0, 1), reading z = 1 with noise N(0, 1): posterior N(0.5, 0.5).
  const std::size_t n = 20000;
  ces_test::sampling s(n, 424242);
  const prob<double> x = NORMAL1D(0.0, 1.0);
  double log_evidence = 0.0;
  const prob<double> z = multiply(
      x, log_likelihood([](double v) { return -0.5 * (v - 1.0) * (v - 1.0); }), &log_evidence);
  REQUIRE(z.size() == n);
  // The weights' effective sample size is 0.733 N here (above resample_ess: not resampled).
  const double ess = detail::effective_sample_size(z.weights(), n);
  CHECK(ess > 0.7 * double(n));
  ces_test::check_within(mean(z), 0.5, std::sqrt(0.5 / ess));
  ces_test::check_within(variance(z), 0.5, 0.5 * std::sqrt(2.0 / ess));
  // log E[exp(-(v-1)^2/2)] under N(0, 1) = log(exp(-1/4) / sqrt(2)); its estimate's relative
  // standard error is sqrt(N / ess - 1) / sqrt(N).
  ces_test::check_within(log_evidence, -0.25 - 0.5 * std::log(2.0),
                         std::sqrt(double(n) / ess - 1.0) / std::sqrt(double(n)));
}

TEST_CASE("a likelihood update that degenerates resamples back to equal weights") {
  ces_test::sampling s(4000, 99);
  const prob<double> x = UNIFORM1D(0.0, 10.0);
  const prob<double> z = multiply(x, [](double v) { return v < 1.0 ? 1.0 : 0.0; });
  CHECK(z.size() == 4000);
  CHECK(z.weights().empty()); // resampled: equal weights
  for (double v : z.values()) CHECK(v < 1.0);
}

TEST_CASE("the likelihood update is bit-identical for 1 and 2 threads") {
  auto run = [](std::size_t threads) {
    const std::size_t old = ces::threads();
    set_threads(threads);
    ces_test::sampling s(50000, 7);
    const prob<double> x = NORMAL1D(0.0, 4.0);
    double ev = 0.0;
    const prob<double> z = multiply(
        x, log_likelihood([](double v) { return -std::abs(v - 1.5) - 0.1 * std::sin(v); }), &ev);
    set_threads(old);
    std::vector<double> out = z.values();
    out.insert(out.end(), z.weights().begin(), z.weights().end());
    out.push_back(ev);
    return out;
  };
  const std::vector<double> one = run(1), two = run(2);
  REQUIRE(one.size() == two.size());
  CHECK(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)) == 0);
}
