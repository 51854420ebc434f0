// The Adam optimiser: the update rule against a reference written from docs/learning.md,
// clipping, refusals, and that it actually minimises (a quadratic; a tiny regression with a
// twoLayerNeuronet).
#include <ces/approximator.hpp>
#include <ces/error.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

using Catch::Matchers::Contains;

namespace {

// Adam as documented: clip the gradient's Euclidean norm to `clip`, then the bias-corrected step.
struct reference_adam {
  double rate, b1 = 0.9, b2 = 0.999, eps = 1e-8, clip = 10.0;
  int t = 0;
  std::vector<double> m, v;
  reference_adam(std::size_t n, double r) : rate(r), m(n, 0.0), v(n, 0.0) {}
  void step(std::vector<double>& p, std::vector<double> g) {
    double n2 = 0;
    for (double x : g) n2 += x * x;
    const double norm = std::sqrt(n2);
    if (norm > clip)
      for (double& x : g) x *= clip / norm;
    ++t;
    for (std::size_t k = 0; k < p.size(); ++k) {
      m[k] = b1 * m[k] + (1 - b1) * g[k];
      v[k] = b2 * v[k] + (1 - b2) * g[k] * g[k];
      const double mh = m[k] / (1 - std::pow(b1, t)), vh = v[k] / (1 - std::pow(b2, t));
      p[k] -= rate * mh / (std::sqrt(vh) + eps);
    }
  }
};

} // namespace

TEST_CASE("Adam follows the documented update, with bias correction and clipping", "[optimizer]") {
  std::mt19937_64 g(5);
  std::normal_distribution<double> n01;
  const std::size_t n = 6;
  ces::optimizer opt(n, 0.01);
  reference_adam ref(n, 0.01);
  std::vector<double> p(n), q;
  for (double& x : p) x = n01(g);
  q = p;
  // The first step of bias-corrected Adam moves every parameter by ~rate against its gradient's
  // sign.
  {
    std::vector<double> grad{3.0, -0.001, 50.0, -7.0, 1e-4, 2.0}; // norm > 10: clipped too
    const std::vector<double> before = p;
    opt.step(p, grad);
    ref.step(q, grad);
    for (std::size_t k = 0; k < n; ++k) {
      CHECK(p[k] == Approx(q[k]).epsilon(1e-14).margin(1e-15));
      CHECK(before[k] - p[k] == Approx(grad[k] > 0 ? 0.01 : -0.01).epsilon(1e-3));
    }
  }
  for (int s = 0; s < 200; ++s) {
    std::vector<double> grad(n);
    const double scale = s % 7 == 0 ? 100.0 : 1.0; // some gradients beyond the clip norm
    for (double& x : grad) x = scale * n01(g);
    opt.step(p, grad);
    ref.step(q, grad);
  }
  for (std::size_t k = 0; k < n; ++k) CHECK(p[k] == Approx(q[k]).epsilon(1e-12).margin(1e-14));
}

TEST_CASE("clipping: a gradient of norm 100 acts like the same direction with norm 10",
          "[optimizer]") {
  // Two steps (first with a huge gradient, then a small one): the second step shows the clipped
  // moments. Compare against the same run with the first gradient pre-scaled to norm 10.
  std::vector<double> a{1.0, 2.0}, b = a;
  ces::optimizer oa(2, 0.1), ob(2, 0.1);
  oa.step(a, std::vector<double>{60.0, 80.0}); // norm 100
  ob.step(b, std::vector<double>{6.0, 8.0});   // norm 10
  oa.step(a, std::vector<double>{0.5, -0.25});
  ob.step(b, std::vector<double>{0.5, -0.25});
  CHECK(a[0] == Approx(b[0]).epsilon(1e-14));
  CHECK(a[1] == Approx(b[1]).epsilon(1e-14));
  // Without clipping, the second step would differ: check the scaling mattered.
  std::vector<double> c{1.0, 2.0};
  ces::optimizer oc(2, 0.1);
  oc.step(c, std::vector<double>{6.0, 8.0});
  oc.step(c, std::vector<double>{5.0, -2.5}); // a second step ten times larger
  CHECK(c[0] != Approx(a[0]).epsilon(1e-6));
  // Entries near the largest double do not overflow the norm.
  std::vector<double> d{0.0, 0.0};
  ces::optimizer od(2, 0.1);
  od.step(d, std::vector<double>{1e300, -1e300});
  CHECK(d[0] == Approx(-0.1).epsilon(1e-6));
  CHECK(d[1] == Approx(0.1).epsilon(1e-6));
}

TEST_CASE("Adam minimises a badly scaled quadratic", "[optimizer]") {
  // f(x) = sum a_i (x_i - c_i)^2 with curvatures from 0.01 to 100 (condition number 1e4).
  const std::size_t n = 10;
  std::vector<double> a(n), c(n), x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = std::pow(10.0, -2.0 + 4.0 * double(i) / double(n - 1));
    c[i] = std::sin(1.0 + double(i)) * 3.0;
  }
  auto f = [&] {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += a[i] * (x[i] - c[i]) * (x[i] - c[i]);
    return s;
  };
  const double f0 = f();
  ces::optimizer opt(n, 0.1);
  std::vector<double> grad(n);
  for (int s = 0; s < 3000; ++s) {
    if (s == 2000) opt.set_learning_rate(0.01); // a smaller step for the last stretch
    for (std::size_t i = 0; i < n; ++i) grad[i] = 2 * a[i] * (x[i] - c[i]);
    opt.step(x, grad);
  }
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::fabs(x[i] - c[i]));
  std::printf("Adam on a quadratic: f %.3g -> %.3g after 3000 steps, max |x - c| %.3g\n", f0, f(),
              worst);
  CHECK(opt.learning_rate() == 0.01);
  CHECK(f() < 1e-6 * f0);
  CHECK(worst < 1e-3);
}

TEST_CASE("Adam trains a twoLayerNeuronet on a tiny regression", "[optimizer]") {
  // y = sin(2x) on 32 points in [-1.5, 1.5]; loss = mean of (f(x) - y)^2 / 2, full batch.
  auto net = ces::make_approximator(ces::twoLayerNeuronet, 1, 1, {16}, 7);
  const std::size_t n = 32;
  std::vector<double> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = -1.5 + 3.0 * double(i) / double(n - 1);
    ys[i] = std::sin(2 * xs[i]);
  }
  const std::size_t P = net->parameters().size();
  ces::optimizer opt(P, 0.01);
  std::vector<double> grad(P);
  auto loss = [&] {
    double s = 0, y;
    for (std::size_t i = 0; i < n; ++i) {
      net->forward(&xs[i], &y);
      s += 0.5 * (y - ys[i]) * (y - ys[i]);
    }
    return s / double(n);
  };
  const double l0 = loss();
  for (int step = 0; step < 3000; ++step) {
    std::fill(grad.begin(), grad.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      double y;
      net->forward(&xs[i], &y);
      const double v = (y - ys[i]) / double(n);
      net->backward(&xs[i], &v, grad.data());
    }
    opt.step(net->parameters(), grad);
  }
  const double l1 = loss();
  std::printf("Adam on sin(2x) with twoLayerNeuronet(1, 16, 1): loss %.4g -> %.4g in 3000 steps\n",
              l0, l1);
  CHECK(l0 > 0.1);
  CHECK(l1 < 1e-3);
}

TEST_CASE("learning rates must be finite and > 0", "[optimizer]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {0.0, -1e-3, nan, inf, -inf}) {
    REQUIRE_THROWS_AS(ces::optimizer(3, bad), ces::error);
    ces::optimizer opt(3, 0.02);
    REQUIRE_THROWS_WITH(opt.set_learning_rate(bad),
                        Contains("learning rate must be a finite number > 0"));
    CHECK(opt.learning_rate() == 0.02);
  }
  ces::optimizer opt(3);
  CHECK(opt.learning_rate() == 1e-3);
  opt.set_learning_rate(0.5);
  CHECK(opt.learning_rate() == 0.5);
  REQUIRE_THROWS_WITH(opt.set_learning_rate(-2), Contains("-2"));
}

TEST_CASE("step refuses wrong sizes and non-finite gradients without changing anything",
          "[optimizer]") {
  ces::optimizer opt(3, 0.1);
  std::vector<double> p{1, 2, 3};
  REQUIRE_THROWS_WITH(opt.step(p, std::vector<double>{1, 2}),
                      Contains("3 parameters") && Contains("gradient of 2"));
  std::vector<double> p4{1, 2, 3, 4};
  REQUIRE_THROWS_AS(opt.step(p4, std::vector<double>{1, 2, 3, 4}), ces::error);
  REQUIRE_THROWS_WITH(
      opt.step(p, std::vector<double>{1, std::numeric_limits<double>::quiet_NaN(), 3}),
      Contains("gradient entry 1") && Contains("not finite"));
  CHECK(p == std::vector<double>{1, 2, 3});
  // The refused steps left no trace: the next step is a first step (moves by ~rate).
  opt.step(p, std::vector<double>{1, 1, 1});
  CHECK(p[0] == Approx(0.9).epsilon(1e-6));
}
