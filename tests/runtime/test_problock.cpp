// The problock engine's semantics (spec §4), through the function cesc emits.
#include "support.hpp"

#include <stdexcept>
#include <vector>

using namespace ces;
using ces_test::str;

TEST_CASE("outputs start as a draw of their current value, and weights multiply", "[problock]") {
  prob<int> x = BERNOULLI(0.3);
  prob<int> z = {{1, 0.5}, {2, 0.5}};
  problock(inputs(x), outputs(z), [&](int& x, int& z) {
    if (x) z = 10;
  });
  CHECK(str(z) == "{{1, 0.35}, {2, 0.35}, {10, 0.3}}");
}

TEST_CASE("the same variable named twice is the same draw", "[problock]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  prob<int> d;
  problock(inputs(x, x), outputs(d), [&](int& a, int& b, int& d) { d = a - b; });
  CHECK(str(d) == "{{0, 1}}");

  ces_test::sampling s(2000);
  prob<double> g = NORMAL1D(0.0, 1.0);
  prob<double> e;
  problock(inputs(g, g), outputs(e), [&](double& a, double& b, double& e) { e = a - b; });
  CHECK(str(e) == "{{0, 1}}");
}

TEST_CASE("an input that is also an output is one draw", "[problock]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  prob<int> seen;
  problock(inputs(x), outputs(x, seen), [&](int& in, int& out, int& seen) {
    seen = in - out; // same draw: always 0
    out = in * 10;
  });
  CHECK(str(seen) == "{{0, 1}}");
  CHECK(str(x) == "{{10, 0.5}, {20, 0.5}}");
}

TEST_CASE("an input is a copy: changing it changes nothing outside or in other evaluations",
          "[problock]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  double plain = 5.0;
  int calls = 0;
  prob<double> y;
  problock(inputs(x, plain), outputs(y), [&](int& x, double& plain, double& y) {
    ++calls;
    y = x + plain; // plain must be 5 in every evaluation
    x = 100;
    plain = -1.0;
  });
  CHECK(calls == 2);
  CHECK(plain == 5.0);
  CHECK(str(x) == "{{1, 0.5}, {2, 0.5}}");
  CHECK(str(y) == "{{6, 0.5}, {7, 0.5}}");
}

TEST_CASE("plain arrays are inputs by copy", "[problock]") {
  double scan[3] = {1.0, 2.0, 3.0};
  prob<int> i = {{0, 0.5}, {2, 0.5}};
  prob<double> r;
  problock(inputs(i, scan), outputs(r), [&](int& i, double(&scan)[3], double& r) {
    r = scan[i];
    scan[0] = 99.0;
  });
  CHECK(scan[0] == 1.0);
  CHECK(str(r) == "{{1, 0.5}, {3, 0.5}}");
}

TEST_CASE("an exception from the body propagates and leaves the outputs as they were",
          "[problock]") {
  prob<int> x = {{1, 0.5}, {2, 0.5}};
  prob<int> y = 7;
  prob<int> w = 8;
  CHECK_THROWS_AS(problock(inputs(x), outputs(y, w),
                           [&](int& x, int& y, int& w) {
                             y = x;
                             w = x;
                             if (x == 2) throw std::runtime_error("boom");
                           }),
                  std::runtime_error);
  CHECK(str(y) == "{{7, 1}}");
  CHECK(str(w) == "{{8, 1}}");
}

TEST_CASE("structs, vectors, loops, calls and nested problocks in a body", "[problock]") {
  struct pose {
    double x, y;
  };
  prob<int> steps = {{1, 0.5}, {3, 0.5}};
  prob<pose> p = pose{0.0, 0.0};
  prob<std::vector<double>> v(2);
  auto advance = [](pose q) { return pose{q.x + 1.0, q.y + 0.5}; };
  problock(inputs(steps), outputs(p, v), [&](int& steps, pose& p, std::vector<double>& v) {
    for (int k = 0; k < steps; ++k) p = advance(p);
    v[0] = p.x;
    prob<int> inner;
    problock(inputs(steps), outputs(inner), [&](int& s, int& inner) { inner = s * 2; });
    v[1] = double(inner); // point mass inside: the nested block sees one plain value
  });
  REQUIRE(p.is_exact());
  REQUIRE(p.size() == 2);
  CHECK(str(v) == "{{[1, 2], 0.5}, {[3, 6], 0.5}}");
}

TEST_CASE("sampled problock: a branch on a Gaussian", "[problock][statistics]") {
  const std::size_t n = 100000;
  ces_test::sampling s(n);
  prob<double> x = NORMAL1D(0.0, 1.0);
  prob<int> c;
  prob<double> sq;
  problock(inputs(x), outputs(c, sq), [&](double& x, int& c, double& sq) {
    c = x > 1.0 ? 1 : 0;
    sq = x * x;
  });
  CHECK_FALSE(c.is_exact());
  CHECK(c.size() == n);
  const double p = 0.15865525393145707; // P(N(0,1) > 1)
  ces_test::check_within(mean(c), p, std::sqrt(p * (1 - p) / n));
  ces_test::check_within(mean(sq), 1.0, std::sqrt(2.0 / n));
  CHECK(support(c).size() == 2);
}

TEST_CASE("sampled problock: weighted inputs carry their weights", "[problock][statistics]") {
  const std::size_t n = 100000;
  ces_test::sampling s(n);
  // A weighted sampled input: a uniform reweighted by a linear likelihood, without resampling.
  std::vector<double> vals(n), w(n);
  prob<double> u = UNIFORM1D(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    vals[i] = u.values()[i];
    w[i] = vals[i];
  }
  prob<double> tilted = prob<double>::from_samples(vals, w); // density 2v on [0, 1]: mean 2/3
  prob<double> out;
  problock(inputs(tilted), outputs(out), [&](double& t, double& out) { out = 3.0 * t; });
  REQUIRE_FALSE(out.weights().empty());
  // Weighted estimate with weights v on uniform samples: n_eff = (E v)^2 / E v^2 * n = 0.75 n.
  const double var = 9.0 * (0.5 - 4.0 / 9.0);
  ces_test::check_within(mean(out), 2.0, std::sqrt(var / (0.75 * n)));
}

TEST_CASE("a problock over exact inputs with too many combinations is sampled", "[problock]") {
  ces_test::sampling s(50);
  prob<int> a = UNIFORMINT(0, 9);
  prob<int> b = UNIFORMINT(0, 9);
  prob<int> sum;
  problock(inputs(a, b), outputs(sum), [&](int& a, int& b, int& sum) { sum = a + b; });
  CHECK_FALSE(sum.is_exact());
  CHECK(sum.size() == 50);
}
