// The shipped approximator kinds: forward against an independent reference of the documented
// parameter layout, backward against central finite differences of forward (every parameter),
// initialisation (determinism, Glorot scale) and the size errors.
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

using Catch::Matchers::Contains;

namespace {

std::vector<double> uniform(std::mt19937_64& g, std::size_t n, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  std::vector<double> v(n);
  for (double& x : v) x = d(g);
  return v;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

std::vector<double> run(const ces::approximator& a, const std::vector<double>& x) {
  std::vector<double> y(a.output_size());
  a.forward(x.data(), y.data());
  return y;
}

// Reference forward passes written from docs/learning.md's layout, with plain loops.
std::vector<double> reference_two_layer(const std::vector<double>& p, std::size_t I, std::size_t H,
                                        std::size_t O, const std::vector<double>& x) {
  std::vector<double> h(H), y(O);
  for (std::size_t j = 0; j < H; ++j) {
    double s = p[H * I + j];
    for (std::size_t i = 0; i < I; ++i) s += p[j * I + i] * x[i];
    h[j] = std::tanh(s);
  }
  const std::size_t w2 = H * I + H, b2 = w2 + O * H;
  for (std::size_t o = 0; o < O; ++o) {
    double s = p[b2 + o];
    for (std::size_t j = 0; j < H; ++j) s += p[w2 + o * H + j] * h[j];
    y[o] = s;
  }
  return y;
}

std::vector<double> reference_linear(const std::vector<double>& p, std::size_t I, std::size_t O,
                                     const std::vector<double>& x) {
  std::vector<double> y(O);
  for (std::size_t o = 0; o < O; ++o) {
    double s = p[O * I + o];
    for (std::size_t i = 0; i < I; ++i) s += p[o * I + i] * x[i];
    y[o] = s;
  }
  return y;
}

struct fd_result {
  double max_abs = 0, max_rel = 0;
  std::size_t checked = 0, failed = 0;
};

// Compares backward() with central differences of v . forward(theta) for every parameter, at
// several random inputs and v. Tolerance per parameter: |g - fd| <= tol * (1 + |fd|).
fd_result check_backward(ces::approximator& a, std::mt19937_64& g, int trials, double tol) {
  fd_result r;
  auto theta = a.parameters();
  const std::size_t P = theta.size();
  // Random parameters (not just the initialisation, whose biases are 0).
  for (double& t : theta) t = std::uniform_real_distribution<double>(-1.0, 1.0)(g);
  for (int trial = 0; trial < trials; ++trial) {
    const auto x = uniform(g, a.input_size(), -2.0, 2.0);
    const auto v = uniform(g, a.output_size(), -1.0, 1.0);
    // backward accumulates: start from a non-zero gradient and subtract it afterwards.
    const auto start = uniform(g, P, -5.0, 5.0);
    std::vector<double> grad = start;
    a.backward(x.data(), v.data(), grad.data());
    for (std::size_t k = 0; k < P; ++k) {
      const double keep = theta[k];
      const double h = 1e-6 * std::max(1.0, std::fabs(keep));
      theta[k] = keep + h;
      const double fp = dot(v, run(a, x));
      theta[k] = keep - h;
      const double fm = dot(v, run(a, x));
      theta[k] = keep;
      const double fd = (fp - fm) / (2 * h);
      const double got = grad[k] - start[k];
      const double err = std::fabs(got - fd);
      r.max_abs = std::max(r.max_abs, err);
      r.max_rel = std::max(r.max_rel, err / (1 + std::fabs(fd)));
      ++r.checked;
      if (err > tol * (1 + std::fabs(fd))) ++r.failed;
    }
  }
  return r;
}

} // namespace

TEST_CASE("twoLayerNeuronet forward follows the documented layout", "[approximators]") {
  std::mt19937_64 g(11);
  for (auto [I, H, O] : {std::array<std::size_t, 3>{1, 1, 1}, {3, 5, 2}, {24, 16, 1}, {7, 3, 9}}) {
    auto a = ces::make_approximator(ces::twoLayerNeuronet, I, O, {H}, 42);
    CHECK(a->kind() == "twoLayerNeuronet");
    CHECK(a->input_size() == I);
    CHECK(a->output_size() == O);
    CHECK(a->shape() == std::vector<std::size_t>{I, H, O});
    REQUIRE(a->parameters().size() == H * I + H + O * H + O);
    auto theta = a->parameters();
    for (double& t : theta) t = std::uniform_real_distribution<double>(-1.0, 1.0)(g);
    const std::vector<double> p(theta.begin(), theta.end());
    for (int trial = 0; trial < 5; ++trial) {
      const auto x = uniform(g, I, -3.0, 3.0);
      const auto y = run(*a, x), ref = reference_two_layer(p, I, H, O, x);
      for (std::size_t o = 0; o < O; ++o)
        CHECK(y[o] == Approx(ref[o]).epsilon(1e-12).margin(1e-12));
    }
  }
}

TEST_CASE("linear forward is W in + b in the documented layout", "[approximators]") {
  std::mt19937_64 g(12);
  for (auto [I, O] : {std::array<std::size_t, 2>{1, 1}, {3, 2}, {10, 4}}) {
    auto a = ces::make_approximator(ces::linear, I, O, {}, 3);
    CHECK(a->kind() == "linear");
    CHECK(a->shape() == std::vector<std::size_t>{I, O});
    REQUIRE(a->parameters().size() == O * I + O);
    auto theta = a->parameters();
    for (double& t : theta) t = std::uniform_real_distribution<double>(-1.0, 1.0)(g);
    const std::vector<double> p(theta.begin(), theta.end());
    const auto x = uniform(g, I, -3.0, 3.0);
    const auto y = run(*a, x), ref = reference_linear(p, I, O, x);
    for (std::size_t o = 0; o < O; ++o) CHECK(y[o] == Approx(ref[o]).epsilon(1e-12).margin(1e-12));
  }
}

TEST_CASE("backward matches central finite differences, every parameter", "[approximators]") {
  // Tolerance 1e-7 * (1 + |fd|) for 100% of the parameters: the central difference's truncation
  // error is O(h^2) ~ 1e-12 and its rounding error ~ 1e-16 / h ~ 1e-10 at h = 1e-6.
  const double tol = 1e-7;
  std::mt19937_64 g(2024);
  struct shape {
    ces::approximator_kind kind;
    std::size_t in, out;
    std::vector<std::size_t> hidden;
  };
  const std::vector<shape> shapes = {{ces::twoLayerNeuronet, 1, 1, {1}},
                                     {ces::twoLayerNeuronet, 3, 2, {5}},
                                     {ces::twoLayerNeuronet, 24, 3, {16}},
                                     {ces::twoLayerNeuronet, 4, 7, {2}},
                                     {ces::linear, 1, 1, {}},
                                     {ces::linear, 5, 3, {}},
                                     {ces::linear, 24, 2, {}}};
  for (const shape& s : shapes) {
    auto a = ces::make_approximator(s.kind, s.in, s.out, s.hidden, 5);
    const fd_result r = check_backward(*a, g, 4, tol);
    std::printf("finite differences %s in %zu out %zu: %zu checks, max |err| %.3g, max rel %.3g\n",
                a->kind().c_str(), s.in, s.out, r.checked, r.max_abs, r.max_rel);
    INFO(a->kind() << " in " << s.in << " out " << s.out << ": max |err| " << r.max_abs);
    CHECK(r.checked == 4 * a->parameters().size());
    CHECK(r.failed == 0);
  }
}

TEST_CASE("backward adds J^T v: two calls add twice, v = 0 adds nothing", "[approximators]") {
  auto a = ces::make_approximator(ces::twoLayerNeuronet, 3, 2, {4}, 9);
  const std::vector<double> x{0.3, -1.2, 0.8}, v{0.7, -0.4}, zero{0.0, 0.0};
  std::vector<double> once(a->parameters().size(), 0.0), twice = once, none = once;
  a->backward(x.data(), v.data(), once.data());
  a->backward(x.data(), v.data(), twice.data());
  a->backward(x.data(), v.data(), twice.data());
  a->backward(x.data(), zero.data(), none.data());
  for (std::size_t k = 0; k < once.size(); ++k) {
    CHECK(twice[k] == Approx(2 * once[k]).margin(1e-15));
    CHECK(none[k] == 0.0);
  }
  // Output biases get exactly v.
  const std::size_t P = once.size();
  CHECK(once[P - 2] == v[0]);
  CHECK(once[P - 1] == v[1]);
}

TEST_CASE("initialisation: the same seed gives the same parameters", "[approximators]") {
  auto same = [](ces::approximator_kind k, std::vector<std::size_t> h, unsigned long long s1,
                 unsigned long long s2) {
    auto a = ces::make_approximator(k, 6, 3, h, s1);
    auto b = ces::make_approximator(k, 6, 3, h, s2);
    const auto pa = a->parameters(), pb = b->parameters();
    return std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)) == 0;
  };
  CHECK(same(ces::twoLayerNeuronet, {8}, 1, 1));
  CHECK(same(ces::linear, {}, 77, 77));
  CHECK_FALSE(same(ces::twoLayerNeuronet, {8}, 1, 2));
  CHECK_FALSE(same(ces::linear, {}, 77, 78));
}

TEST_CASE("initialisation: Glorot-uniform weights from the documented rule, zero biases",
          "[approximators]") {
  const std::size_t I = 40, H = 60, O = 20;
  auto a = ces::make_approximator(ces::twoLayerNeuronet, I, O, {H}, 123);
  const auto p = a->parameters();
  // Re-derive from the documented rule: mt19937_64(seed), u = (x >> 11) 2^-53, w = a (2u - 1).
  std::mt19937_64 gen(123);
  const double a1 = std::sqrt(6.0 / double(I + H)), a2 = std::sqrt(6.0 / double(H + O));
  auto next = [&](double scale) { return scale * (2.0 * (double(gen() >> 11) * 0x1.0p-53) - 1.0); };
  for (std::size_t k = 0; k < H * I; ++k) REQUIRE(p[k] == next(a1));
  for (std::size_t k = 0; k < H; ++k) REQUIRE(p[H * I + k] == 0.0);
  const std::size_t w2 = H * I + H;
  for (std::size_t k = 0; k < O * H; ++k) REQUIRE(p[w2 + k] == next(a2));
  for (std::size_t k = 0; k < O; ++k) REQUIRE(p[w2 + O * H + k] == 0.0);
  // Scale: the variance of U(-a, a) is a^2 / 3.
  double s2 = 0;
  for (std::size_t k = 0; k < H * I; ++k) s2 += p[k] * p[k];
  CHECK(s2 / double(H * I) == Approx(a1 * a1 / 3).epsilon(0.05));

  auto l = ces::make_approximator(ces::linear, 5, 4, {}, 9);
  std::mt19937_64 g2(9);
  const double al = std::sqrt(6.0 / 9.0);
  const auto q = l->parameters();
  for (std::size_t k = 0; k < 20; ++k)
    REQUIRE(q[k] == al * (2.0 * (double(g2() >> 11) * 0x1.0p-53) - 1.0));
  for (std::size_t k = 20; k < 24; ++k) REQUIRE(q[k] == 0.0);
}

TEST_CASE("bad sizes and structure parameters are refused with ces::error", "[approximators]") {
  using ces::make_approximator;
  REQUIRE_THROWS_AS(make_approximator(ces::twoLayerNeuronet, 0, 1, {4}, 1), ces::error);
  REQUIRE_THROWS_WITH(make_approximator(ces::twoLayerNeuronet, 0, 1, {4}, 1),
                      Contains("twoLayerNeuronet") && Contains("inputs 0"));
  REQUIRE_THROWS_WITH(make_approximator(ces::twoLayerNeuronet, 3, 0, {4}, 1),
                      Contains("outputs 0"));
  REQUIRE_THROWS_WITH(make_approximator(ces::linear, 0, 2, {}, 1),
                      Contains("linear") && Contains("inputs 0"));
  REQUIRE_THROWS_WITH(make_approximator(ces::linear, 2, 0, {}, 1), Contains("outputs 0"));
  REQUIRE_THROWS_WITH(make_approximator(ces::twoLayerNeuronet, 3, 1, {}, 1),
                      Contains("one structure parameter") && Contains("got 0"));
  REQUIRE_THROWS_WITH(make_approximator(ces::twoLayerNeuronet, 3, 1, {4, 5}, 1),
                      Contains("one structure parameter") && Contains("got 2"));
  REQUIRE_THROWS_WITH(make_approximator(ces::twoLayerNeuronet, 3, 1, {0}, 1),
                      Contains("hidden units must be at least 1"));
  REQUIRE_THROWS_WITH(make_approximator(ces::linear, 3, 1, {4}, 1),
                      Contains("linear takes no structure parameters") && Contains("got 1"));
  REQUIRE_THROWS_AS(make_approximator(ces::twoLayerNeuronet, std::size_t(1) << 40, 1, {1 << 20}, 1),
                    ces::error);
  REQUIRE_THROWS_AS(make_approximator(static_cast<ces::approximator_kind>(99), 1, 1, {}, 1),
                    ces::error);
}
