// Written only from the spec's §1-§3 names: checks what the spec promises and exits non-zero
// with a message when something differs.
#include <ces/ces.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace {
int failures = 0;
void expect(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what.c_str());
    ++failures;
  }
}
} // namespace

int main() {
  using namespace ces;
  seed(3);
  config().samples = 20000;

  prob<int> x = {{1, 0.2}, {2, 0.8}};
  prob<int> y = {{1, 0.5}, {2, 0.5}};
  expect(fmt::format("{}", x * y) == "{{1, 0.1}, {2, 0.5}, {4, 0.4}}", "type-I x * y");
  expect(fmt::format("{}", multiply(x, y)) == "{{1, 0.2}, {2, 0.8}}", "type-II multiply");

  prob<double> e = {{1, 0.3}, {2, 0.7}};
  double ev = e;
  expect(std::abs(ev - 1.7) < 1e-12, "conversion is the expectation");

  prob<double> a = NORMAL1D(0.0, 1.0);
  prob<double> b = UNIFORM1D(-1.0, 1.0);
  prob<double> s = a + b;
  expect(!s.is_exact() && s.size() == 20000, "sampled sum has N samples");
  expect(std::abs(mean(s)) < 5 * std::sqrt((1.0 + 1.0 / 3) / 20000), "mean of the sum");
  expect(std::abs(variance(a - a) - 2.0) < 5 * 2.0 * std::sqrt(2.0 / 20000),
         "x - x is independent");

  prob<double> post = multiply(NORMAL1D(0.0, 1.0), NORMAL1D(2.0, 1.0));
  expect(std::abs(mean(post) - 1.0) < 0.05, "Bayes rule with Gaussians");

  prob<int> coin = BERNOULLI(0.5);
  prob<double> theta;
  problock(inputs(coin, b), outputs(theta), [&](int& coin, double& b, double& theta) {
    if (coin)
      theta = b;
    else
      theta = b + M_PI;
  });
  expect(std::abs(P(theta > 2.0) - 0.5) < 5 * std::sqrt(0.25 / 20000), "problock over a coin");

  prob<double> t = probtrunc(NORMAL1D(0.0, 1.0), 0.05);
  expect(quantile(t, 1.0) < 2.0, "probtrunc drops the tails");

  bool threw = false;
  try {
    (void)UNIFORM1D(1.0, 0.0);
  } catch (const ces::error& err) {
    threw = std::string(err.what()).find("UNIFORM1D") != std::string::npos;
  }
  expect(threw, "bad parameters throw ces::error");

  std::printf("%s\n", failures ? "consumer: FAILED" : "consumer: all checks passed");
  return failures ? 1 : 0;
}
