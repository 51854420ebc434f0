// The Gaussian-mixture form of prob<double> (gaussian_mixture.hpp): each rule against its closed
// form to round-off, the bound on components and the samples statistically (fixed seed, 5
// standard errors from the sample size), and the fallbacks to samples.
#include "support.hpp"

#include <ces/gaussian_mixture.hpp>

using namespace ces;
using ces_test::check_within;

namespace {

// Relative round-off: a few ulps of the operands' scale.
void check_close(double a, double b, double scale = 1.0) {
  INFO(a << " against " << b);
  CHECK(std::abs(a - b) <= 1e-14 * std::max({1.0, std::abs(b), scale}));
}

void check_components(const prob<double>& x, const std::vector<mixture_component>& want) {
  const auto got = mixture_components(x);
  REQUIRE(got.size() == want.size());
  for (std::size_t k = 0; k < want.size(); ++k) {
    INFO("component " << k);
    check_close(got[k].weight, want[k].weight);
    check_close(got[k].mean, want[k].mean);
    check_close(got[k].variance, want[k].variance);
  }
}

// The mixture's exact moments.
double mix_mean(const std::vector<mixture_component>& c) {
  double m = 0;
  for (const auto& k : c) m += k.weight * k.mean;
  return m;
}
double mix_var(const std::vector<mixture_component>& c) {
  const double m = mix_mean(c);
  double v = 0;
  for (const auto& k : c) v += k.weight * (k.variance + (k.mean - m) * (k.mean - m));
  return v;
}

const prob<double> two_atoms = {{0.0, 0.3}, {10.0, 0.7}};

} // namespace

TEST_CASE("a Gaussian meeting an exact value of several atoms is a mixture", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> x = NORMAL1D(1.0, 0.5);
  const prob<double> m = x + two_atoms;
  CHECK(form(m) == prob_form::mixture);
  CHECK(std::string(form_name(form(m))) == "mixture");
  CHECK(is_mixture(m));
  CHECK(!is_gaussian(m));
  CHECK(!m.is_exact());
  CHECK(m.size() == 1000);
  check_components(m, {{0.3, 1.0, 0.5}, {0.7, 11.0, 0.5}});
  check_close(mean(m), 0.3 * 1.0 + 0.7 * 11.0);
  check_close(variance(m), 0.5 + 0.3 * 0.7 * 100.0, 21.5);
  check_components(two_atoms - x, {{0.3, -1.0, 0.5}, {0.7, 9.0, 0.5}});
  check_components(x - two_atoms, {{0.3, 1.0, 0.5}, {0.7, -9.0, 0.5}});
  const prob<double> gains = {{2.0, 0.25}, {-1.0, 0.75}};
  check_components(x * gains, {{0.75, -1.0, 0.5}, {0.25, 2.0, 2.0}}); // atoms sorted
  check_components(x / gains, {{0.75, -1.0, 0.5}, {0.25, 0.5, 0.125}});
  // BERNOULLI scaled: the door / no-door hypothesis of tests/programs/doors.ces.
  check_components(x - 0.5 * BERNOULLI(0.2), {{0.8, 1.0, 0.5}, {0.2, 0.5, 0.5}});
}

TEST_CASE("affine steps and sums with Gaussians map every component exactly", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> m = NORMAL1D(1.0, 0.5) + two_atoms;
  check_components(2.0 * m + 1.0, {{0.3, 3.0, 2.0}, {0.7, 23.0, 2.0}});
  check_components(-m, {{0.3, -1.0, 0.5}, {0.7, -11.0, 0.5}});
  check_components(m / 4.0 - 1.0, {{0.3, -0.75, 0.03125}, {0.7, 1.75, 0.03125}});
  check_components(5.0 - m, {{0.3, 4.0, 0.5}, {0.7, -6.0, 0.5}});
  const prob<double> g = NORMAL1D(-2.0, 0.25);
  check_components(m + g, {{0.3, -1.0, 0.75}, {0.7, 9.0, 0.75}});
  check_components(g - m, {{0.3, -3.0, 0.75}, {0.7, -13.0, 0.75}});
  prob<double> y = m;
  y += 1.0;
  y *= 2.0;
  check_components(y, {{0.3, 4.0, 2.0}, {0.7, 24.0, 2.0}});
  // Two mixtures: every pair of components, independent.
  const prob<double> w = m + (NORMAL1D(0.0, 1.0) + prob<double>{{0.0, 0.5}, {1.0, 0.5}});
  check_components(w, {{0.15, 1.0, 1.5}, {0.15, 2.0, 1.5}, {0.35, 11.0, 1.5}, {0.35, 12.0, 1.5}});
  check_close(mean(w), mix_mean(mixture_components(w)));
  check_close(variance(w), mix_var(mixture_components(w)), 30.0);
}

TEST_CASE("multiply of a mixture by a normal likelihood is the Kalman update of every component",
          "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> m = NORMAL1D(1.0, 0.5) + two_atoms;
  const double z = 7.0, r = 4.0, h = 0.8;
  double log_ev = 0;
  const prob<double> p = multiply(m, normal_likelihood(z, r, h), &log_ev);
  std::vector<mixture_component> want;
  double total = 0;
  for (const auto& c : mixture_components(m)) {
    const double S = h * h * c.variance + r, K = c.variance * h / S;
    const double ev = ces_test::normal_pdf(z, h * c.mean, S);
    want.push_back({c.weight * ev, c.mean + K * (z - h * c.mean), (1 - K * h) * c.variance});
    total += c.weight * ev;
  }
  for (auto& c : want) c.weight /= total;
  check_components(p, want);
  check_close(log_ev, std::log(total));
  // A component whose weight underflows to 0 is dropped: one left is the Gaussian form.
  const prob<double> far = NORMAL1D(0.0, 0.5) + prob<double>{{0.0, 0.5}, {100.0, 0.5}};
  const prob<double> one = multiply(far, normal_likelihood(100.0, 0.5));
  CHECK(form(one) == prob_form::gaussian);
}

TEST_CASE("multiply of a mixture by a Gaussian or a mixture multiplies every pair", "[gaussian]") {
  ces_test::sampling s(1000);
  const prob<double> m = NORMAL1D(1.0, 0.5) + two_atoms;
  const prob<double> g = NORMAL1D(8.0, 9.0);
  std::vector<mixture_component> want;
  double total = 0;
  for (const auto& c : mixture_components(m)) {
    const double S = c.variance + 9.0;
    const double w = c.weight * ces_test::normal_pdf(c.mean, 8.0, S);
    want.push_back({w, (c.mean * 9.0 + 8.0 * c.variance) / S, c.variance * 9.0 / S});
    total += w;
  }
  for (auto& c : want) c.weight /= total;
  check_components(multiply(m, g), want);
  check_components(multiply(g, m), want);
  // Two mixtures: pair (i, j) is the product of components i and j, weighted by N(m_i; m_j, s).
  const auto mm = multiply(m, m);
  CHECK(form(mm) == prob_form::mixture);
  std::vector<mixture_component> pairs;
  total = 0;
  for (const auto& a : mixture_components(m))
    for (const auto& b : mixture_components(m)) {
      const double S = a.variance + b.variance;
      const double w = a.weight * b.weight * ces_test::normal_pdf(a.mean, b.mean, S);
      pairs.push_back(
          {w, (a.mean * b.variance + b.mean * a.variance) / S, a.variance * b.variance / S});
      total += w;
    }
  for (auto& c : pairs) c.weight /= total;
  check_components(mm, pairs);
}

TEST_CASE("a mixture keeps at most its bound of components, unbiased", "[gaussian][statistics]") {
  // B = 8 (exact_limit 0: the sample count). 4 x 4 components between readings are all kept
  // (growth 16 B); a reading bounds them to 8, drawn systematically by weight.
  ces_test::sampling s(8);
  const prob<double> four = {{0.0, 0.1}, {1.0, 0.2}, {2.0, 0.3}, {3.0, 0.4}};
  const double z = 2.0, r = 1.0;
  // The unbounded posterior mean, from the exact product's components.
  double exact_mean = 0;
  {
    ces_test::sampling big(1000);
    const prob<double> m = NORMAL1D(0.0, 0.5) + four + four;
    CHECK(mixture_components(m).size() == 16);
    exact_mean = mean(multiply(m, normal_likelihood(z, r)));
  }
  const int runs = 4000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < runs; ++i) {
    const prob<double> m = NORMAL1D(0.0, 0.5) + four + four;
    REQUIRE(mixture_components(m).size() == 16);
    const prob<double> p = multiply(m, normal_likelihood(z, r));
    const auto c = mixture_components(p);
    REQUIRE(c.size() <= 8);
    for (const auto& k : c) CHECK(std::abs(k.weight * 8 - std::round(k.weight * 8)) < 1e-12);
    const double e = mean(p);
    sum += e;
    sum2 += e * e;
  }
  const double avg = sum / runs, sd = std::sqrt(sum2 / runs - avg * avg);
  check_within(avg, exact_mean, sd / std::sqrt(double(runs)));
}

TEST_CASE("a mixture's samples are draws of the mixture", "[gaussian][statistics]") {
  constexpr std::size_t n = 100000;
  ces_test::sampling s(n);
  const prob<double> m = NORMAL1D(1.0, 0.5) + two_atoms;
  const auto& v = m.values();
  REQUIRE(v.size() == n);
  double sum = 0, high = 0;
  for (double x : v) {
    sum += x;
    high += x > 6.0 ? 1.0 : 0.0;
  }
  check_within(sum / n, mean(m), std::sqrt(variance(m) / n));
  check_within(high / n, 0.7, std::sqrt(0.7 * 0.3 / n)); // the components' split
  // Read twice, or from a copy: the same samples.
  const prob<double> c = m;
  CHECK(c.values() == v);
}

TEST_CASE("operations without a mixture result fall back to the mixture's samples",
          "[gaussian][statistics]") {
  constexpr std::size_t n = 100000;
  ces_test::sampling s(n);
  const prob<double> m = NORMAL1D(0.0, 0.5) + prob<double>{{0.0, 0.5}, {2.0, 0.5}};
  const prob<double> c = cos(m);
  CHECK(form(c) == prob_form::sampled);
  // E cos(X) for X ~ N(mu, v): cos(mu) exp(-v / 2); variance below 1.
  const double want = 0.5 * (1.0 + std::cos(2.0)) * std::exp(-0.25);
  check_within(mean(c), want, 1.0 / std::sqrt(double(n)));
  const prob<double> sq = m * m; // a product of two distributions
  CHECK(form(sq) == prob_form::sampled);
  check_within(mean(sq), mean(m) * mean(m), std::sqrt(8.0 / n));
  CHECK(form(m + UNIFORM1D(0.0, 1.0)) == prob_form::sampled);
  CHECK(form(m * 0.0) == prob_form::exact); // every component's variance 0: samples, then a point
  prob<double> t = m;
  t.truncate(0.01);
  CHECK(form(t) == prob_form::sampled);
  // A sampled value by the mixture's exact density: uniform samples on [-3, 5) weighted by it
  // (the mass outside is below 1e-5). Effective share of the samples 1 / (8 integral of p^2),
  // with integral p^2 = (N(0; 0, 1) + N(0; 2, 1)) / 2 for this mixture.
  const prob<double> w = multiply(UNIFORM1D(-3.0, 5.0), m);
  CHECK(form(w) == prob_form::sampled);
  const double p2 =
      0.5 * (ces_test::normal_pdf(0.0, 0.0, 1.0) + ces_test::normal_pdf(0.0, 2.0, 1.0));
  check_within(mean(w), mean(m), std::sqrt(variance(m) * 8.0 * p2 / double(n)));
}

TEST_CASE("with the parametric form off there are no mixtures", "[gaussian]") {
  ces_test::sampling s(1000);
  prob<double> m;
  {
    ces_test::parametric_scope off(false);
    m = NORMAL1D(1.0, 0.5) + two_atoms;
  }
  CHECK(form(m) == prob_form::sampled);
}
