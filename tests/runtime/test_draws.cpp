// The engine's draws (random.hpp, docs/runtime.md "Random draws"): the bulk draws of UNIFORM1D,
// NORMAL1D and EXPONENTIAL and the scalar draws have the right mean, variance and distribution
// (Kolmogorov-Smirnov or chi-square) under the default seed and 20 others, and the bulk draws are
// bit-identical for 1, 2 and 3 threads.
#include <ces/ces.hpp>
#include <ces/parallel.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include "support.hpp"

using namespace ces;

namespace {

constexpr std::size_t n_draws = 200000;
// The default seed and 20 others: every tolerance below must hold for all of them.
std::vector<std::uint64_t> seeds() {
  std::vector<std::uint64_t> s{20261214};
  for (std::uint64_t i = 1; i <= 20; ++i) s.push_back(1000003 * i + 7);
  return s;
}

struct moments {
  double mean = 0.0, variance = 0.0;
};
moments moments_of(const std::vector<double>& v) {
  moments m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.variance += (x - m.mean) * (x - m.mean);
  m.variance /= static_cast<double>(v.size() - 1);
  return m;
}

// The Kolmogorov-Smirnov distance between the sample v and the distribution function cdf.
double ks_distance(std::vector<double> v, const std::function<double(double)>& cdf) {
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  double d = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double f = cdf(v[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return d;
}
// sqrt(n) D exceeds 1.95 with probability 0.001 (the Kolmogorov distribution): one false alarm in
// 1000 draws, so 21 seeds x 4 distributions fail by chance with probability below 0.1.
constexpr double ks_limit = 1.95;

// Mean within 5 standard errors (sd / sqrt(n)), variance within 5 of its own (sqrt((mu4 -
// sigma^4) / n), mu4 the fourth central moment), and the KS distance below ks_limit / sqrt(n).
void check_draw(const std::vector<double>& v, double mean, double variance, double mu4,
                const std::function<double(double)>& cdf) {
  REQUIRE(v.size() == n_draws);
  const double n = static_cast<double>(v.size());
  const moments m = moments_of(v);
  CHECK(std::abs(m.mean - mean) < 5.0 * std::sqrt(variance / n));
  CHECK(std::abs(m.variance - variance) < 5.0 * std::sqrt((mu4 - variance * variance) / n));
  CHECK(ks_distance(v, cdf) * std::sqrt(n) < ks_limit);
}

double normal_cdf(double x, double mean, double sd) {
  return 0.5 * std::erfc(-(x - mean) / (sd * std::sqrt(2.0)));
}

struct thread_count {
  explicit thread_count(std::size_t n) : old(threads()) { set_threads(n); }
  ~thread_count() { set_threads(old); }
  std::size_t old;
};

bool same_bits(const std::vector<double>& p, const std::vector<double>& q) {
  return p.size() == q.size() && std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
}

} // namespace

TEST_CASE("NORMAL1D's bulk draws: mean, variance, KS, under 21 seeds", "[draws][statistics]") {
  for (const std::uint64_t seed : seeds()) {
    INFO("seed " << seed);
    ces_test::sampling s(n_draws, seed);
    const double mean = -1.5, variance = 4.0, sd = 2.0;
    check_draw(NORMAL1D(mean, variance).values(), mean, variance, 3.0 * variance * variance,
               [&](double x) { return normal_cdf(x, mean, sd); });
  }
}

TEST_CASE("UNIFORM1D's bulk draws: mean, variance, KS, under 21 seeds", "[draws][statistics]") {
  for (const std::uint64_t seed : seeds()) {
    INFO("seed " << seed);
    ces_test::sampling s(n_draws, seed);
    const double a = -2.0, b = 3.0, w = b - a;
    const std::vector<double> v = UNIFORM1D(a, b).values();
    CHECK(*std::min_element(v.begin(), v.end()) >= a);
    CHECK(*std::max_element(v.begin(), v.end()) <= b);
    check_draw(v, (a + b) / 2, w * w / 12, std::pow(w, 4) / 80,
               [&](double x) { return std::clamp((x - a) / w, 0.0, 1.0); });
  }
}

TEST_CASE("EXPONENTIAL's bulk draws: mean, variance, KS, under 21 seeds", "[draws][statistics]") {
  for (const std::uint64_t seed : seeds()) {
    INFO("seed " << seed);
    ces_test::sampling s(n_draws, seed);
    const double rate = 2.5;
    const std::vector<double> v = EXPONENTIAL(rate).values();
    CHECK(*std::min_element(v.begin(), v.end()) >= 0.0);
    check_draw(v, 1 / rate, 1 / (rate * rate), 9 / std::pow(rate, 4),
               [&](double x) { return x <= 0 ? 0.0 : -std::expm1(-rate * x); });
  }
}

TEST_CASE("the scalar draws: uniform01, standard_normal, uniform_index, under 21 seeds",
          "[draws][statistics]") {
  for (const std::uint64_t seed : seeds()) {
    INFO("seed " << seed);
    ces_test::sampling s(n_draws, seed);
    std::vector<double> u(n_draws), z(n_draws);
    for (double& x : u) x = detail::uniform01();
    for (double& x : z) x = detail::standard_normal();
    check_draw(u, 0.5, 1.0 / 12, 1.0 / 80, [](double x) { return std::clamp(x, 0.0, 1.0); });
    check_draw(z, 0.0, 1.0, 3.0, [](double x) { return normal_cdf(x, 0.0, 1.0); });
    // uniform_index(7): chi-square with 6 degrees of freedom; P(chi2 > 27.9) = 1e-4.
    std::vector<double> count(7, 0.0);
    for (std::size_t i = 0; i < n_draws; ++i) {
      const std::uint64_t k = detail::uniform_index(7);
      REQUIRE(k < 7);
      count[k] += 1;
    }
    const double expected = static_cast<double>(n_draws) / 7;
    double chi2 = 0.0;
    for (double c : count) chi2 += (c - expected) * (c - expected) / expected;
    CHECK(chi2 < 27.9);
  }
}

TEST_CASE("Box-Muller's pairs are uncorrelated: draws 2p and 2p + 1 of NORMAL1D",
          "[draws][statistics]") {
  ces_test::sampling s(n_draws);
  const std::vector<double> v = NORMAL1D(0.0, 1.0).values();
  double sum = 0.0;
  for (std::size_t p = 0; p + 1 < v.size(); p += 2) sum += v[p] * v[p + 1];
  // The mean of n/2 products of independent standard normals: standard error sqrt(2 / n).
  CHECK(std::abs(sum / (n_draws / 2)) < 5.0 * std::sqrt(2.0 / n_draws));
}

TEST_CASE("bulk draws at N = 200000 are bit-identical with 1, 2 and 3 threads",
          "[draws][threads]") {
  auto draw = [](std::size_t n_threads) {
    thread_count t(n_threads);
    ces_test::sampling s(n_draws, 99);
    std::vector<std::vector<double>> r;
    r.push_back(NORMAL1D(0.5, 2.0).values());
    r.push_back(UNIFORM1D(-1.0, 4.0).values());
    r.push_back(EXPONENTIAL(0.7).values());
    {
      // An odd count: the last Box-Muller pair is cut in half.
      ces_test::sampling odd(n_draws + 1, 98);
      r.push_back(NORMAL1D(0.0, 1.0).values());
    }
    r.push_back({detail::uniform01(), detail::standard_normal()});
    return r;
  };
  const auto one = draw(1), two = draw(2), three = draw(3);
  for (std::size_t i = 0; i < one.size(); ++i) {
    INFO("draw " << i);
    CHECK(same_bits(one[i], two[i]));
    CHECK(same_bits(one[i], three[i]));
  }
}

TEST_CASE("the same seed gives the same draws, scalar and bulk interleaved in program order",
          "[draws]") {
  auto run = [] {
    ces_test::sampling s(50001, 7);
    std::vector<double> r = NORMAL1D(0.0, 1.0).values();
    r.push_back(detail::uniform01());
    const std::vector<double> u = UNIFORM1D(0.0, 1.0).values();
    r.insert(r.end(), u.begin(), u.end());
    r.push_back(detail::standard_normal());
    return r;
  };
  const std::vector<double> a = run(), b = run();
  CHECK(same_bits(a, b));
  ces_test::sampling s(50001, 8);
  const std::vector<double> first(a.begin(), a.begin() + 50001);
  CHECK(same_bits(first, [] {
    ces_test::sampling again(50001, 7);
    return NORMAL1D(0.0, 1.0).values();
  }()));
  CHECK_FALSE(same_bits(first, NORMAL1D(0.0, 1.0).values())); // another seed, other draws
}
