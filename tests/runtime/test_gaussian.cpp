// The Gaussian form of prob<double> (gaussian.hpp): each exact rule against its closed form, the
// samples it stands for against the eager operations bit for bit, and each fallback to samples
// statistically (fixed seed, 5 standard errors from N).
#include "support.hpp"

#include <functional>
#include <thread>

using namespace ces;
using ces_test::check_within;

namespace {

constexpr std::size_t n = 100000;
const double sqrt_n = std::sqrt(double(n));

// The values a computation produces (each result's values, then one more draw, which shows that
// the engine stands where it stood), with the parametric form on or off, from one seed.
std::vector<std::vector<double>> run(bool on, const std::function<std::vector<prob<double>>()>& f) {
  ces_test::sampling s(2001, 7); // odd: Box-Muller's last pair is cut
  ces_test::parametric_scope p(on);
  std::vector<std::vector<double>> out;
  for (const auto& x : f()) out.push_back(x.values());
  out.push_back(UNIFORM1D(0.0, 1.0).values());
  return out;
}

// Sample variance standard error of a normal with variance v.
double normal_var_se(double v) {
  return v * std::sqrt(2.0 / double(n));
}

} // namespace

TEST_CASE("NORMAL1D is a Gaussian with exact moments", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> x = NORMAL1D(1.5, 4.0);
  CHECK(form(x) == prob_form::gaussian);
  CHECK(is_gaussian(x));
  CHECK(std::string(form_name(form(x))) == "gaussian");
  CHECK(mean(x) == 1.5);
  CHECK(variance(x) == 4.0);
  CHECK(stddev(x) == 2.0);
  CHECK(double(x) == 1.5);
  CHECK(x.size() == 1000);
  CHECK(!x.is_exact());
  CHECK(form(NORMAL1D(1.5, 0.0)) == prob_form::exact); // variance 0: the point mass
  CHECK(form(UNIFORM1D(0.0, 1.0)) == prob_form::sampled);
  ces_test::parametric_scope off(false);
  CHECK(form(NORMAL1D(1.5, 4.0)) == prob_form::sampled);
}

TEST_CASE("affine operations on a Gaussian are exact", "[gaussian]") {
  ces_test::sampling s(1000);
  const double m = 0.7, v = 2.5;
  const prob<double> x = NORMAL1D(m, v);
  const std::vector<std::pair<prob<double>, std::pair<double, double>>> cases = {
      {x + 3.0, {m + 3.0, v}},
      {3.0 + x, {3.0 + m, v}},
      {x - 2.0, {m - 2.0, v}},
      {2.0 - x, {2.0 - m, v}},
      {x * -1.5, {m * -1.5, v * -1.5 * -1.5}},
      {4 * x, {m * 4, v * 4 * 4}},
      {x / 8.0, {m / 8.0, v / (8.0 * 8.0)}},
      {-x, {-m, v}},
      {+x, {m, v}},
      {prob<double>(5.0) + x, {5.0 + m, v}},
      {x - prob<double>(5.0), {m - 5.0, v}},
      {prob<double>(2.0) * x, {2.0 * m, v * 2.0 * 2.0}},
  };
  for (const auto& [r, mv] : cases) {
    CHECK(is_gaussian(r));
    CHECK(mean(r) == mv.first);
    CHECK(variance(r) == mv.second);
  }
  prob<double> y = x;
  y += 1.0;
  y *= 2.0;
  CHECK(is_gaussian(y));
  CHECK(mean(y) == (m + 1.0) * 2.0);
  CHECK(variance(y) == v * 2.0 * 2.0);
}

TEST_CASE("sums and differences of independent Gaussians are exact", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> x = NORMAL1D(1.0, 2.0), y = NORMAL1D(-3.0, 0.5);
  const prob<double> a = x + y, d = x - y;
  CHECK(is_gaussian(a));
  CHECK(mean(a) == -2.0);
  CHECK(variance(a) == 2.5);
  CHECK(mean(d) == 4.0);
  CHECK(variance(d) == 2.5);
  // Type-I operands are independent draws, also the same variable twice (as on samples).
  CHECK(variance(x + x) == 4.0);
  CHECK(mean(x - x) == 0.0);
  CHECK(variance(x - x) == 4.0);
}

TEST_CASE("a Gaussian's samples are the eager operations' samples, bit for bit", "[gaussian]") {
  const auto program = [] {
    const prob<double> x = NORMAL1D(1.0, 4.0);
    const prob<double> y = NORMAL1D(0.0, 0.01);
    const prob<double> rotation = prob<double>(0.3) + y; // the mail robot's probRotation
    const prob<double> z = 2.0 * (x + rotation) - 1.0;
    const prob<double> w = 3.0 - z / 4.0;
    const prob<double> u = UNIFORM1D(0.0, 1.0) + rotation; // a Gaussian meeting samples
    const prob<double> q = -(w - x) * 0.5;
    return std::vector<prob<double>>{x, y, rotation, z, w, u, q, sin(q), multiply(u, rotation)};
  };
  const auto lazy = run(true, program), eager = run(false, program);
  REQUIRE(lazy.size() == eager.size());
  for (std::size_t i = 0; i < lazy.size(); ++i) {
    INFO("result " << i);
    CHECK(lazy[i] == eager[i]);
  }
}

TEST_CASE("a long chain of affine steps keeps its samples and its exact moments", "[gaussian]") {
  const auto program = [] {
    prob<double> x = NORMAL1D(0.0, 1.0);
    for (int k = 0; k < 300; ++k) x = (x + NORMAL1D(0.1, 0.01)) * 0.99;
    return std::vector<prob<double>>{x};
  };
  const auto lazy = run(true, program), eager = run(false, program);
  CHECK(lazy == eager);
  ces_test::sampling s(1000);
  prob<double> x = NORMAL1D(0.0, 1.0);
  double m = 0.0, v = 1.0;
  for (int k = 0; k < 300; ++k) {
    x = (x + NORMAL1D(0.1, 0.01)) * 0.99;
    m = (m + 0.1) * 0.99;
    v = (v + 0.01) * 0.99 * 0.99;
  }
  CHECK(is_gaussian(x));
  CHECK(mean(x) == m);
  CHECK(variance(x) == v);
}

TEST_CASE("a Gaussian's samples have its moments", "[gaussian][statistics]") {
  ces_test::sampling s(n);
  const prob<double> x = NORMAL1D(1.0, 2.0), y = NORMAL1D(-3.0, 0.5);
  for (const prob<double>& r : {x, x - y, 3.0 * x + 1.0, x + x}) {
    double sm = 0.0, sv = 0.0;
    for (double v : r.values()) sm += v;
    sm /= double(n);
    for (double v : r.values()) sv += (v - sm) * (v - sm);
    sv /= double(n);
    check_within(sm, mean(r), std::sqrt(variance(r)) / sqrt_n);
    check_within(sv, variance(r), normal_var_se(variance(r)));
  }
}

TEST_CASE("multiply of two Gaussians is the exact product", "[gaussian]") {
  ces_test::sampling s(n);
  const double m1 = 1.0, v1 = 4.0, m2 = 3.0, v2 = 1.0;
  const prob<double> p = multiply(NORMAL1D(m1, v1), NORMAL1D(m2, v2));
  REQUIRE(is_gaussian(p));
  const double v = v1 * v2 / (v1 + v2), m = (m1 * v2 + m2 * v1) / (v1 + v2);
  CHECK(mean(p) == m);
  CHECK(variance(p) == v);
  // Its samples are a draw of N(m, v) (sample moments, by the general observers' formulas).
  double sm = 0.0;
  for (double x : p.values()) sm += x;
  sm /= double(n);
  check_within(sm, m, std::sqrt(v) / sqrt_n);
  // The sampled multiply reaches the same product (importance weights: effective sample size).
  ces_test::parametric_scope off(false);
  const prob<double> q = multiply(NORMAL1D(m1, v1), NORMAL1D(m2, v2));
  CHECK(form(q) == prob_form::sampled);
  const double ess = ces_test::ess_fraction(m1, v1, m2, v2) * double(n);
  check_within(mean(q), m, std::sqrt(v / ess));
}

TEST_CASE("normal_likelihood is the Kalman update on a Gaussian, a likelihood otherwise",
          "[gaussian]") {
  ces_test::sampling s(n);
  const double m = 2.0, P = 3.0, z = 5.0, r = 0.5, h = 2.0;
  double log_evidence = 0.0;
  const prob<double> post = multiply(NORMAL1D(m, P), normal_likelihood(z, r, h), &log_evidence);
  REQUIRE(is_gaussian(post));
  const double S = h * h * P + r, K = P * h / S;
  CHECK(mean(post) == Approx(m + K * (z - h * m)).epsilon(1e-15));
  CHECK(variance(post) == Approx((1.0 - K * h) * P).epsilon(1e-15));
  CHECK(log_evidence == Approx(std::log(ces_test::normal_pdf(z, h * m, S))).epsilon(1e-14));
  // On samples (the eager NORMAL1D) the same update by reweighting.
  ces_test::parametric_scope off(false);
  const prob<double> q = multiply(NORMAL1D(m, P), normal_likelihood(z, r, h));
  CHECK(form(q) == prob_form::sampled);
  const double v = (1.0 - K * h) * P;
  const double ess = ces_test::ess_fraction(m, P, z / h, r / (h * h)) * double(n);
  check_within(mean(q), m + K * (z - h * m), std::sqrt(v / ess));
  CHECK_THROWS_AS(normal_likelihood(0.0, 0.0), error);
}

TEST_CASE("operations without a Gaussian result fall back to samples", "[gaussian][statistics]") {
  ces_test::sampling s(n);
  const double v = 0.5;
  const prob<double> x = NORMAL1D(0.0, v), y = NORMAL1D(2.0, 1.0);
  const prob<double> c = cos(x); // E cos(x) = exp(-v / 2), Var = (1 + e^{-2v}) / 2 - e^{-v}
  CHECK(form(c) == prob_form::sampled);
  check_within(mean(c), std::exp(-v / 2),
               std::sqrt((1 + std::exp(-2 * v)) / 2 - std::exp(-v)) / sqrt_n);
  const prob<double> xy = x * y; // E = 0, Var = v (1 + 4)
  CHECK(form(xy) == prob_form::sampled);
  check_within(mean(xy), 0.0, std::sqrt(5 * v) / sqrt_n);
  const prob<double> mix = prob<double>{{0.0, 0.5}, {10.0, 0.5}} + y; // a mixture
  CHECK(form(mix) == prob_form::mixture); // exact atoms and a Gaussian: gaussian_mixture.hpp
  check_within(mean(mix), 7.0, std::sqrt(1.0 + 25.0) / sqrt_n);
  CHECK(form(1.0 / y) == prob_form::sampled);
  CHECK(form(x * 0.0) == prob_form::exact); // every sample is 0: the point mass, as before
  const prob<double> u = UNIFORM1D(0.0, 1.0) + y;
  CHECK(form(u) == prob_form::sampled);
  check_within(mean(u), 2.5, std::sqrt(1.0 + 1.0 / 12) / sqrt_n);
  // multiply of a Gaussian by samples: the sampled rule (x's samples by y's density).
  const prob<double> w = multiply(UNIFORM1D(-3.0, 3.0), NORMAL1D(1.0, 0.25));
  CHECK(form(w) == prob_form::sampled);
  prob<double> t = NORMAL1D(0.0, 1.0);
  t.truncate(0.01);
  CHECK(form(t) == prob_form::sampled);
}

TEST_CASE("a 1-D Kalman filter of Gaussians is the closed-form filter", "[gaussian]") {
  ces_test::sampling s(1000);
  // x' = a x + w, w ~ N(0, q); z = x + e, e ~ N(0, r); readings from a fixed sequence.
  const double a = 0.95, q = 0.04, r = 0.25;
  prob<double> x = NORMAL1D(0.0, 1.0);
  double m = 0.0, P = 1.0;
  for (int k = 0; k < 200; ++k) {
    const double z = std::sin(0.1 * k) + 0.3 * std::cos(1.7 * k);
    x = a * x + NORMAL1D(0.0, q);
    x = multiply(x, NORMAL1D(z, r));
    const double Pp = a * a * P + q;
    m = (a * m * r + z * Pp) / (Pp + r);
    P = Pp * r / (Pp + r);
  }
  REQUIRE(is_gaussian(x));
  CHECK(mean(x) == Approx(m).epsilon(1e-13));
  CHECK(variance(x) == Approx(P).epsilon(1e-13));
}

TEST_CASE("copies of a Gaussian are read, extended and dropped on several threads", "[gaussian]") {
  // The threads copy one recipe (atomic counts), read its samples (computed once, by whichever
  // thread comes first), make closed-form steps of their own and hand some back: nodes made on
  // one thread are freed on another (each thread caches its freed nodes).
  const auto program = [] {
    const prob<double> x = NORMAL1D(1.0, 4.0);
    return std::vector<prob<double>>{x, 2.0 * x - 1.0, 3.0 - (2.0 * x - 1.0) / 4.0};
  };
  const auto eager = run(false, program);
  ces_test::sampling s(2001, 7); // as run(): the same draws
  ces_test::parametric_scope p(true);
  const std::vector<prob<double>> shared = program();
  constexpr std::size_t thread_count = 4, rounds = 200;
  std::vector<std::vector<prob<double>>> handed_back(thread_count);
  std::vector<int> mismatches(thread_count, 0);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < thread_count; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t round = 0; round < rounds; ++round) {
        const std::vector<prob<double>> mine = shared;
        for (std::size_t i = 0; i < mine.size(); ++i)
          if (mine[i].values() != eager[i]) ++mismatches[t];
        const prob<double> y = 2.0 * mine[0] - 1.0;
        if (!is_gaussian(y) || y.values() != eager[1]) ++mismatches[t];
        if (round % 10 == 0) handed_back[t].push_back(y);
      }
    });
  for (auto& th : threads) th.join();
  for (std::size_t t = 0; t < thread_count; ++t) {
    INFO("thread " << t);
    CHECK(mismatches[t] == 0);
    REQUIRE(handed_back[t].size() == rounds / 10);
    CHECK(handed_back[t].back().values() == eager[1]);
  }
  handed_back.clear(); // the threads' nodes, freed on this one
  CHECK(shared[2].values() == eager[2]);
}
