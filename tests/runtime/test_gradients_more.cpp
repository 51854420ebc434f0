// Gradient checks against finite differences of the exact expected loss, for the operation
// classes test_learning.cpp does not check: lifted <cmath> functions, truncation, resampling,
// loop iterations (a value re-derived from itself) and assignment.
//
// As Birch's test_grad does, every check states a tolerance and the share of parameters that
// must meet it:
//   * exact cases (exact categoricals, exact results): the machinery's gradient against central
//     finite differences (h = 1e-6) of the exact loss, relative tolerance 1e-5 (absolute 1e-7),
//     required of 100% of the parameters;
//   * sampled cases (histogram outputs, N = 20000 draws, fixed seed): the mean of R = 8
//     independent estimates against finite differences of the exact expected loss, computed in
//     closed form from the bin probabilities; tolerance 5 standard errors of that mean (the
//     estimator's measured spread) plus 0.5% of the largest gradient entry (the O(1/N) bias of
//     self-normalised estimates), required of at least 95% of the parameters.
//
// Over ~400 lines: a list of independent gradient checks sharing one checker.
#include "support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

using namespace ces;

namespace {

constexpr std::size_t K = fa_histogram_bins;

// Finite differences test the gradient at fixed inputs: no input statistics learning between
// the evaluations (docs/learning.md, "Input standardisation").
struct training_mode {
  training_mode() {
    ces::set_training(true);
    ces::config().standardize_inputs = false;
  }
  ~training_mode() {
    ces::set_training(false);
    ces::config().standardize_inputs = true;
  }
};

template <class Net>
std::vector<double> take_pending(Net& net) {
  auto& st = net.detail_state();
  std::vector<double> g = st.pending;
  if (g.empty()) g.assign(net.model().parameters().size(), 0.0);
  std::fill(st.pending.begin(), st.pending.end(), 0.0);
  return g;
}

// The machinery's gradient of -log P(x == target) (train.hpp's formula), not applied.
template <class Net, class T>
std::vector<double> nll_gradient(Net& net, const prob<T>& x, const T& target) {
  REQUIRE(x.scores());
  double pt = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x.values()[i] == target) pt += x.weight(i);
  std::vector<double> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    g[i] = -x.weight(i) * ((x.values()[i] == target ? 1.0 / pt : 0.0) - 1.0);
  detail::accumulate_gradient(x.scores(), g);
  return take_pending(net);
}

// The machinery's gradient of (t - target)^2 / 2 for a tracked number, not applied.
template <class Net>
std::vector<double> squared_error_gradient(Net& net, const tracked_double& t, double target) {
  REQUIRE(t.gradient());
  std::vector<double> grad(net.model().parameters().size(), 0.0);
  for (const auto& e : t.gradient()->entries) {
    REQUIRE(e.rec->owner.get() == &net.detail_state());
    std::vector<double> v(e.coeff);
    for (double& c : v) c *= (t.value() - target);
    net.model().backward(e.rec->inputs.data() + e.row * net.model().input_size(), v.data(),
                         grad.data());
  }
  return grad;
}

using ces_test::finite_differences;

// Exact cases: every parameter within 1e-5 relative (1e-7 absolute).
void require_close(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  double largest = 0.0;
  for (double v : b) largest = std::max(largest, std::abs(v));
  CHECK(largest > 1e-3); // the check is not vacuous
  for (std::size_t j = 0; j < a.size(); ++j) {
    INFO("parameter " << j << ": machinery " << a[j] << ", finite difference " << b[j]);
    CHECK(a[j] == Approx(b[j]).margin(1e-7).epsilon(1e-5));
  }
}

// Sampled cases: mean of the runs within 5 standard errors + 0.5% of the largest entry, for at
// least 95% of the parameters.
void require_statistically_close(const std::vector<std::vector<double>>& runs,
                                 const std::vector<double>& fd) {
  const std::size_t reps = runs.size();
  REQUIRE(reps >= 2);
  double largest = 0.0;
  for (double g : fd) largest = std::max(largest, std::abs(g));
  REQUIRE(largest > 1e-3);
  std::size_t within = 0;
  double worst = 0.0;
  for (std::size_t j = 0; j < fd.size(); ++j) {
    double mean = 0.0, var = 0.0;
    for (const auto& r : runs) mean += r[j] / double(reps);
    for (const auto& r : runs) var += (r[j] - mean) * (r[j] - mean) / double(reps - 1);
    const double allowed = 5.0 * std::sqrt(var / double(reps)) + 0.005 * largest;
    within += std::abs(mean - fd[j]) <= allowed;
    worst = std::max(worst, std::abs(mean - fd[j]) / largest);
  }
  INFO(within << " of " << fd.size() << " parameters within tolerance; largest error " << worst
              << " of the largest gradient entry");
  std::printf(
      "sampled gradient check: %zu of %zu parameters within tolerance, largest error %.4f of "
      "the largest gradient entry\n",
      within, fd.size(), worst);
  CHECK(double(within) >= 0.95 * double(fd.size()));
}

// The histogram output's bin probabilities at `in`, from the raw outputs (exact).
template <class Net>
std::vector<double> bins_of(Net& net, const std::vector<double>& in) {
  std::vector<double> a(net.model().output_size());
  net.model().forward(in.data(), a.data());
  const double m = *std::max_element(a.begin(), a.end());
  double s = 0.0;
  for (double& v : a) s += (v = std::exp(v - m));
  for (double& v : a) v /= s;
  return a;
}

// -log P(h > 0.5) for a histogram output: the upper half of the bins.
template <class Net>
double exact_upper_nll(Net& net, const std::vector<double>& in) {
  const auto p = bins_of(net, in);
  double upper = 0.0;
  for (std::size_t b = 0; b < K; ++b) upper += ces_test::share_above_half(b, K) * p[b];
  return -std::log(upper);
}

prob<int> branch_upper(const prob<double>& v) {
  prob<int> cmd;
  problock(inputs(v), outputs(cmd), [](double& v, int& cmd) { cmd = v > 0.5 ? 1 : 0; });
  return cmd;
}

} // namespace

// ---- lifted <cmath> functions ----

TEST_CASE("exact gradient through lifted cos and exp of a net output", "[learning][gradient]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"lifted"}, twoLayerNeuronet, 2, 3, 3);
  const std::vector<double> in{0.6, -0.4};
  const double target = 2.0;
  auto program = [&] {
    prob<double> angle = prob<double>(net.eval(in)) * 0.7;
    prob<double> y = exp(cos(angle)); // atoms e^cos(0), e^cos(0.7), e^cos(1.4)
    return expectation(y);
  };
  const tracked_double t = program();
  const auto grad = squared_error_gradient(net, t, target);
  const auto fd = finite_differences(net, [&] {
    const double v = program().value();
    return 0.5 * (v - target) * (v - target);
  });
  require_close(grad, fd);
}

TEST_CASE("sampled gradient through a lifted cos of a histogram output",
          "[learning][gradient][statistics]") {
  // y = cos(pi h), h the net's histogram over [0, 1]; loss (E[y] - 0.3)^2 / 2. Exact:
  // E[y] = sum_b p_b * mean of cos(pi u) over bin b = sum_b p_b K/pi (sin(pi (b+1)/K) - sin(pi
  // b/K)).
  ces_test::sampling s(20000, 51);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"cosine"}, twoLayerNeuronet, 2, 1, 4);
  const std::vector<double> in{0.3, 0.8};
  const double target = 0.3;
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 8; ++r) {
    prob<double> y = cos(net.eval(in) * M_PI);
    REQUIRE_FALSE(y.is_exact());
    runs.push_back(squared_error_gradient(net, expectation(y), target));
  }
  auto exact_loss = [&] {
    const auto p = bins_of(net, in);
    double e = 0.0;
    for (std::size_t b = 0; b < K; ++b)
      e += p[b] * double(K) / M_PI *
           (std::sin(M_PI * double(b + 1) / K) - std::sin(M_PI * double(b) / K));
    return 0.5 * (e - target) * (e - target);
  };
  require_statistically_close(runs, finite_differences(net, exact_loss));
}

// ---- truncation ----

TEST_CASE("exact gradient through truncate of an exact categorical", "[learning][gradient]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"trunc"}, linear, 2, 4);
  const std::vector<double> in{1.5, -1.0};
  // eps between the smallest class probability and the next: one atom is dropped, the rest
  // renormalised (away from the threshold, so the dropped set does not change under h).
  std::vector<double> p(4);
  {
    const prob<int> c = net.eval(in);
    for (int k = 0; k < 4; ++k) p[k] = mass(c, k);
  }
  std::vector<double> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  REQUIRE(sorted[1] - sorted[0] > 1e-3);
  const double eps = 0.5 * (sorted[0] + sorted[1]);
  const int target = int(std::max_element(p.begin(), p.end()) - p.begin());
  auto program = [&] { return probtrunc(net.eval(in), eps); };
  const prob<int> c = program();
  REQUIRE(c.size() == 3);
  SECTION("negative log-likelihood") {
    const auto grad = nll_gradient(net, c, target);
    const auto fd = finite_differences(net, [&] { return -std::log(mass(program(), target)); });
    require_close(grad, fd);
  }
  SECTION("expectation") {
    const auto grad = squared_error_gradient(net, expectation(c), 0.5);
    const auto fd = finite_differences(net, [&] {
      const double v = mean(program());
      return 0.5 * (v - 0.5) * (v - 0.5);
    });
    require_close(grad, fd);
  }
}

TEST_CASE("sampled gradient through truncate and its resampling",
          "[learning][gradient][statistics]") {
  // v is the net's histogram h with probability 0.97 and, with probability 0.03, a far value
  // (uniform on [10, 1000], no approximator). truncate(0.0301) drops the lowest-density 3.01%
  // of the mass, which is the far component (its kernel density is ~1e-3 of h's) and then
  // resamples back to N; the result is h's distribution, so the exact expected loss of the
  // branch cmd = (v > 0.5) is -log P(h > 0.5), in closed form from the bins.
  ces_test::sampling s(20000, 52);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"mixture"}, twoLayerNeuronet, 2, 1, 4);
  const std::vector<double> in{-0.5, 0.2};
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 8; ++r) {
    prob<double> h = net.eval(in);
    prob<int> far_coin = BERNOULLI(0.03);
    prob<double> far = UNIFORM1D(10.0, 1000.0);
    prob<double> v;
    problock(inputs(h, far_coin, far), outputs(v),
             [](double& h, int& coin, double& far, double& v) { v = coin ? far : h; });
    REQUIRE(ces::quantile(v, 0.99) > 10.0);
    v.truncate(0.0301);
    REQUIRE(v.size() == 20000);
    REQUIRE(v.weights().empty());          // resampled
    REQUIRE(ces::quantile(v, 1.0) <= 1.0); // the far component is gone
    runs.push_back(nll_gradient(net, branch_upper(v), 1));
  }
  require_statistically_close(runs,
                              finite_differences(net, [&] { return exact_upper_nll(net, in); }));
}

TEST_CASE("sampled gradient through truncate of a sampled discrete value",
          "[learning][gradient][statistics]") {
  // c in a problock: the class of h's bin, classes of 3, 10, 11 and K - 24 bins (so class masses
  // are apart); a sampled prob<int>. truncate(eps) with eps between the smallest class mass and the
  // next drops that class and resamples back to N. Exact: -log(q_t / sum of the kept q).
  ces_test::sampling s(20000, 55);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"quarters"}, twoLayerNeuronet, 2, 1, 4);
  const std::vector<double> in{1.2, -0.7};
  static_assert(K > 27);
  auto class_of_bin = [](int b) { return b < 3 ? 0 : b < 13 ? 1 : b < 24 ? 2 : 3; };
  auto quarters = [&] {
    const auto p = bins_of(net, in);
    std::vector<double> q(4, 0.0);
    for (std::size_t b = 0; b < K; ++b) q[class_of_bin(int(b))] += p[b];
    return q;
  };
  const auto q0 = quarters();
  const int low = int(std::min_element(q0.begin(), q0.end()) - q0.begin());
  double next = 1.0;
  for (int k = 0; k < 4; ++k)
    if (k != low) next = std::min(next, q0[k]);
  REQUIRE(next - q0[low] > 0.02); // far from the threshold at N = 20000
  const double eps = 0.5 * (q0[low] + next);
  const int target = int(std::max_element(q0.begin(), q0.end()) - q0.begin());
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 8; ++r) {
    prob<double> h = net.eval(in);
    prob<int> c;
    problock(inputs(h), outputs(c), [&](double& h, int& c) {
      c = class_of_bin(std::min(int(K) - 1, int(h * double(K))));
    });
    REQUIRE_FALSE(c.is_exact());
    c.truncate(eps);
    REQUIRE(c.size() == 20000);
    REQUIRE(mass(c, low) == 0.0);
    runs.push_back(nll_gradient(net, c, target));
  }
  auto exact_loss = [&] {
    const auto q = quarters();
    double kept = 0.0;
    for (int k = 0; k < 4; ++k)
      if (k != low) kept += q[k];
    return -std::log(q[target] / kept);
  };
  require_statistically_close(runs, finite_differences(net, exact_loss));
}

// ---- resampling ----

TEST_CASE("sampled gradient through a Bayes update that resamples",
          "[learning][gradient][statistics]") {
  // post = multiply(h, NORMAL1D(0.7, 0.01)): h's samples reweighted by the exact normal density
  // (effective sample size ~35% < 50%, so the result is resampled and the scores follow the
  // copies). Exact: P(post > 0.75) = sum_b p_b Z_b(>0.75) / sum_b p_b Z_b, Z_b the normal mass
  // of bin b. The documented eligibility trace multiplies the scores a multiply() carries
  // forward by 0.8 (docs/learning.md), so the machinery's gradient is 0.8 times the exact one.
  ces_test::sampling s(20000, 53);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"resampled"}, twoLayerNeuronet, 2, 1, 4);
  const std::vector<double> in{0.9, 0.1};
  auto cut = [](const prob<double>& v) {
    prob<int> cmd;
    problock(inputs(v), outputs(cmd), [](double& v, int& cmd) { cmd = v > 0.75 ? 1 : 0; });
    return cmd;
  };
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 8; ++r) {
    const prob<double> post = multiply(net.eval(in), NORMAL1D(0.7, 0.01));
    REQUIRE_FALSE(post.is_exact());
    REQUIRE(post.weights().empty()); // resampled
    auto g = nll_gradient(net, cut(post), 1);
    for (double& v : g) v /= 0.8;
    runs.push_back(g);
  }
  auto exact_loss = [&] {
    const auto p = bins_of(net, in);
    const double sd = 0.1;
    auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - 0.7) / (sd * std::sqrt(2.0))); };
    double all = 0.0, upper = 0.0;
    for (std::size_t b = 0; b < K; ++b) {
      const double lo = double(b) / K, hi = double(b + 1) / K;
      all += p[b] * (cdf(hi) - cdf(lo));
      const double from = std::max(lo, 0.75);
      if (hi > from) upper += p[b] * (cdf(hi) - cdf(from));
    }
    return -std::log(upper / all);
  };
  require_statistically_close(runs, finite_differences(net, exact_loss));
}

// ---- loop iterations: a value re-derived from itself ----

TEST_CASE("exact gradient through loop iterations", "[learning][gradient]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"loop"}, twoLayerNeuronet, 1, 3, 3);
  const std::vector<std::vector<double>> ins{{0.4}, {-0.9}, {1.3}};
  SECTION("x = x + net output, three iterations (the approximator contributes three times)") {
    auto program = [&] {
      prob<int> x = 0;
      for (const auto& in : ins) x = x + net.eval(in);
      return x;
    };
    const prob<int> x = program();
    REQUIRE(x.is_exact());
    const auto grad = nll_gradient(net, x, 3);
    require_close(grad, finite_differences(net, [&] { return -std::log(mass(program(), 3)); }));
  }
  SECTION("a problock whose output is also its input, three iterations") {
    auto program = [&] {
      prob<int> x = 1;
      for (const auto& in : ins) {
        prob<int> c = net.eval(in);
        problock(inputs(x, c), outputs(x),
                 [](int& x, int& c, int& out) { out = c == 2 ? x * 2 : x + c; });
      }
      return x;
    };
    const prob<int> x = program();
    REQUIRE(x.is_exact());
    const auto grad = nll_gradient(net, x, 2);
    require_close(grad, finite_differences(net, [&] { return -std::log(mass(program(), 2)); }));
  }
  SECTION("a = multiply(a, net output), three iterations") {
    const prob<int> prior = {{0, 0.2}, {1, 0.3}, {2, 0.5}};
    auto program = [&] {
      prob<int> a = prior;
      for (const auto& in : ins) a = multiply(a, net.eval(in));
      return a;
    };
    const prob<int> a = program();
    REQUIRE(a.is_exact());
    const auto grad = nll_gradient(net, a, 0);
    require_close(grad, finite_differences(net, [&] { return -std::log(mass(program(), 0)); }));
  }
}

TEST_CASE("sampled gradient through loop iterations: x = x + histogram output",
          "[learning][gradient][statistics]") {
  // x = h_1 + h_2 + h_3, each h_t the net's histogram at its own input, drawn independently;
  // loss (E[x] - 1)^2 / 2 with E[x] = sum_t sum_b p_b^t (b + 1/2) / K exactly.
  ces_test::sampling s(20000, 54);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"accumulate"}, twoLayerNeuronet, 1, 1, 4);
  const std::vector<std::vector<double>> ins{{0.4}, {-0.9}, {1.3}};
  const double target = 1.0;
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < 8; ++r) {
    prob<double> x = 0.0;
    for (const auto& in : ins) x = x + net.eval(in);
    REQUIRE_FALSE(x.is_exact());
    runs.push_back(squared_error_gradient(net, expectation(x), target));
  }
  auto exact_loss = [&] {
    double e = 0.0;
    for (const auto& in : ins) {
      const auto p = bins_of(net, in);
      for (std::size_t b = 0; b < K; ++b) e += p[b] * (double(b) + 0.5) / K;
    }
    return 0.5 * (e - target) * (e - target);
  };
  require_statistically_close(runs, finite_differences(net, exact_loss));
}

// ---- assignment ----

TEST_CASE("exact gradient through assignments: converting, copying, compound",
          "[learning][gradient]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> a(fa_name{"assign_a"}, twoLayerNeuronet, 2, 3, 3);
  fa<std::vector<double>, prob<int>> b(fa_name{"assign_b"}, linear, 2, 2);
  const std::vector<double> in{-0.3, 0.7};
  const double target = 1.5;
  auto program = [&] {
    prob<double> y;
    y = a.eval(in);                // prob<int> -> prob<double>, assigned
    prob<double> z = y;            // copied
    z += prob<double>(b.eval(in)); // compound assignment with another approximator's output
    prob<double> w(0.0);
    w = z * 0.5; // assigned over an earlier value
    return expectation(w);
  };
  const tracked_double t = program();
  REQUIRE(t.gradient());
  // Both approximators receive their share; each is checked against its own finite differences.
  std::vector<double> ga(a.model().parameters().size(), 0.0),
      gb(b.model().parameters().size(), 0.0);
  for (const auto& e : t.gradient()->entries) {
    std::vector<double> v(e.coeff);
    for (double& c : v) c *= (t.value() - target);
    const bool is_a = e.rec->owner.get() == &a.detail_state();
    auto& m = is_a ? a.model() : b.model();
    m.backward(e.rec->inputs.data() + e.row * m.input_size(), v.data(), (is_a ? ga : gb).data());
  }
  auto loss = [&] {
    const double v = program().value();
    return 0.5 * (v - target) * (v - target);
  };
  require_close(ga, finite_differences(a, loss));
  require_close(gb, finite_differences(b, loss));
}
