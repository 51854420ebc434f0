// Learning through program code (spec §5): exact gradients of exact expected losses, compared
// with finite differences to rounding, and learning tasks whose only path from the network to
// the target goes through program code.
//
// Over ~400 lines: a list of independent test cases, each a gradient check or a learning task.
#include "support.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

using namespace ces;

namespace {

struct training_mode {
  training_mode() { ces::set_training(true); }
  ~training_mode() { ces::set_training(false); }
};

// The gradient the machinery computes for -log P(x == target), without applying it.
template <class Net>
std::vector<double> machinery_gradient(Net& net, const prob<int>& x, int target) {
  double pt = mass(x, target);
  std::vector<double> g(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    g[i] = -x.weight(i) * ((x.values()[i] == target ? 1.0 / pt : 0.0) - 1.0);
  auto& st = net.detail_state();
  detail::accumulate_gradient(x.scores(), g);
  std::vector<double> grad = st.pending;
  std::fill(st.pending.begin(), st.pending.end(), 0.0);
  return grad;
}

using ces_test::finite_differences;

void require_close(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t j = 0; j < a.size(); ++j) {
    INFO("parameter " << j << ": machinery " << a[j] << ", finite difference " << b[j]);
    CHECK(a[j] == Approx(b[j]).margin(1e-7).epsilon(1e-5));
  }
}

} // namespace

TEST_CASE("exact gradient of a categorical output", "[learning]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"cat"}, twoLayerNeuronet, 3, 3, 4);
  const std::vector<double> in{0.3, -0.7, 1.1};
  const prob<int> y = net.eval(in);
  REQUIRE(y.is_exact());
  REQUIRE(y.scores());
  const auto grad = machinery_gradient(net, y, 2);
  const auto fd = finite_differences(net, [&] { return -std::log(mass(net.eval(in), 2)); });
  require_close(grad, fd);
}

TEST_CASE("exact gradient through type-I arithmetic and merged atoms", "[learning]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> a(fa_name{"a"}, linear, 2, 3);
  fa<std::vector<double>, prob<int>> b(fa_name{"b"}, linear, 2, 2);
  const std::vector<double> in{0.5, -0.2};
  auto program = [&] {
    prob<int> s = a.eval(in) + b.eval(in) * 2; // atoms merge: 0+2 == 2+0
    return s;
  };
  const prob<int> s = program();
  REQUIRE(s.is_exact());
  // One accumulation reaches both approximators.
  const auto ga = machinery_gradient(a, s, 2);
  const auto gb = b.detail_state().pending;
  std::fill(b.detail_state().pending.begin(), b.detail_state().pending.end(), 0.0);
  const auto fa_ = finite_differences(a, [&] { return -std::log(mass(program(), 2)); });
  require_close(ga, fa_);
  const auto fb = finite_differences(b, [&] { return -std::log(mass(program(), 2)); });
  require_close(gb, fb);
}

TEST_CASE("exact gradient through a branch in a problock", "[learning]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"branch"}, twoLayerNeuronet, 2, 3, 3);
  const std::vector<double> in{1.0, 0.25};
  prob<int> offset = {{0, 0.3}, {5, 0.7}};
  auto program = [&] {
    prob<int> c = net.eval(in);
    prob<int> cmd;
    problock(inputs(c, offset), outputs(cmd), [&](int& c, int& offset, int& cmd) {
      if (c == 2)
        cmd = 1;
      else if (offset > 2)
        cmd = 0;
      else
        cmd = 1;
    });
    return cmd;
  };
  const prob<int> cmd = program();
  REQUIRE(cmd.scores());
  const auto g = machinery_gradient(net, cmd, 1);
  const auto fd = finite_differences(net, [&] { return -std::log(mass(program(), 1)); });
  require_close(g, fd);
}

TEST_CASE("exact gradient through multiply of exact values", "[learning]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"bayes"}, linear, 1, 3);
  const std::vector<double> in{0.8};
  prob<int> prior = {{0, 0.2}, {1, 0.3}, {2, 0.5}};
  auto program = [&] { return multiply(prior, net.eval(in)); };
  const prob<int> post = program();
  const auto g = machinery_gradient(net, post, 0);
  const auto fd = finite_differences(net, [&] { return -std::log(mass(program(), 0)); });
  require_close(g, fd);
}

TEST_CASE("learning through a branch in a problock only", "[learning][statistics]") {
  // The network sees a feature u; the program decides cmd = (h > 0.5) inside a problock on the
  // network's output distribution h over [0, 1]; only cmd is trained, towards [u > 0].
  ces_test::sampling s(200, 11);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"decider"}, twoLayerNeuronet, 1, 1, 6);
  net.learning_rate(0.02);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto decide = [&](double feature) {
    prob<double> h = net.eval(std::vector<double>{feature});
    prob<int> cmd;
    problock(inputs(h), outputs(cmd), [&](double& h, int& cmd) { cmd = h > 0.5 ? 1 : 0; });
    return cmd;
  };
  for (int step = 0; step < 3000; ++step) {
    const double f = u(rng);
    decide(f).train(f > 0.0 ? 1 : 0);
  }
  ces::set_training(false);
  int correct = 0;
  const int tests = 400;
  for (int t = 0; t < tests; ++t) {
    const double f = u(rng);
    correct += (P(decide(f) == 1) > 0.5) == (f > 0.0);
  }
  // Chance is 50%; the task is separable but for the inputs next to 0.
  CHECK(correct >= 0.9 * tests);
}

TEST_CASE("learning a Bayes filter's likelihood through multiply", "[learning][statistics]") {
  // A prior over [0, 1] is multiplied with the network's output; the posterior is trained on
  // the true value, which the feature determines. Gradients reach the network only through
  // multiply's kernel-density responsibilities.
  ces_test::sampling s(300, 12);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"sensor"}, twoLayerNeuronet, 1, 1, 8);
  net.learning_rate(0.02);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  auto posterior = [&](double truth) {
    prob<double> prior = UNIFORM1D(0.0, 1.0) + 0.0; // sampled, no density
    return multiply(prior, net.eval(std::vector<double>{truth * 2.0 - 1.0}));
  };
  double before = 0.0, after = 0.0;
  const int tests = 100;
  {
    ces::set_training(false);
    std::mt19937_64 test_rng(77);
    for (int t = 0; t < tests; ++t) {
      const double truth = u(test_rng);
      before += std::abs(mean(posterior(truth)) - truth);
    }
    ces::set_training(true);
  }
  for (int step = 0; step < 3000; ++step) {
    const double truth = u(rng);
    posterior(truth).train(truth);
  }
  ces::set_training(false);
  std::mt19937_64 test_rng(77);
  for (int t = 0; t < tests; ++t) {
    const double truth = u(test_rng);
    after += std::abs(mean(posterior(truth)) - truth);
  }
  before /= tests;
  after /= tests;
  INFO("mean absolute error before " << before << ", after " << after);
  CHECK(after < 0.5 * before);
  CHECK(after < 0.08);
}

TEST_CASE(
    "an approximator evaluated on an input carrying many other evaluations' scores still learns",
    "[learning]") {
  // Table 1's netX reads newSonar, which carries the scores of many evaluations of netSonar. A
  // value keeps at most 24 parts; the youngest are kept, and among equally young ones the newest
  // evaluation, so the approximator that made the value always has its own part. (Ties kept in
  // list order would drop the appended newest part, and netX would get no gradient at all.)
  ces_test::sampling s(200, 5);
  training_mode on;
  fa<std::vector<double>, prob<double>> a(fa_name{"upstream"}, twoLayerNeuronet, 1, 1, 3);
  fa<prob<double>, prob<int>> b(fa_name{"downstream"}, twoLayerNeuronet, 1, 2, 3);
  prob<double> in = a.eval(std::vector<double>{0.3});
  for (int k = 1; k < 30; ++k) in = in + a.eval(std::vector<double>{0.01 * k}); // 30 parts, all new
  REQUIRE(in.scores());
  CHECK(in.scores()->parts.size() == 24);
  const prob<int> y = b.eval(in);
  REQUIRE(y.scores());
  const auto& parts = y.scores()->parts;
  CHECK(parts.size() == 24);
  CHECK(std::count_if(parts.begin(), parts.end(), [&](const detail::score_part& p) {
          return p.rec->owner.get() == &b.detail_state();
        }) == 1);
  const auto params = b.model().parameters();
  const std::vector<double> before(params.begin(), params.end());
  y.train(1);
  const auto now = b.model().parameters();
  CHECK(std::vector<double>(now.begin(), now.end()) != before);
}

TEST_CASE("a problock output that keeps its draws is a value rebuilt from itself: its scores age",
          "[learning]") {
  // An output's current draws start every evaluation; one that is not also an input and is left
  // as it was carries its old scores forward like multiply()'s first operand: times 0.8, one
  // update older, dropped after 16 (docs/learning.md, eligibility trace).
  ces_test::sampling s(200, 6);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"kept"}, twoLayerNeuronet, 1, 1, 3);
  prob<double> out = net.eval(std::vector<double>{0.5});
  prob<double> coin = UNIFORM1D(0.0, 1.0);
  auto step = [&] {
    problock(inputs(coin), outputs(out), [](double& c, double& o) {
      if (c > 2.0) o = c; // never: every draw of out is carried on unchanged
    });
  };
  step();
  REQUIRE(out.scores());
  REQUIRE(out.scores()->parts.size() == 1);
  CHECK(out.scores()->parts[0].age == 1);
  CHECK(out.scores()->parts[0].scale == 0.8);
  for (int k = 1; k < 16; ++k) step();
  REQUIRE(out.scores());
  CHECK(out.scores()->parts[0].age == 16);
  step();
  CHECK(!out.scores()); // past the horizon: the dependence is gone
}

TEST_CASE("outside training mode train() records errors and changes nothing", "[learning]") {
  ces::set_training(false);
  ces::clear_recorded_errors();
  fa<std::vector<double>, prob<int>> net(fa_name{"frozen"}, linear, 1, 2);
  const std::vector<double> before(net.model().parameters().begin(),
                                   net.model().parameters().end());
  const prob<int> y = net.eval(std::vector<double>{1.0});
  REQUIRE_FALSE(y.scores());
  y.train(1, "target");
  y.train(0, "target");
  const std::vector<double> after(net.model().parameters().begin(), net.model().parameters().end());
  CHECK(before == after);
  const auto rec = ces::recorded_errors();
  REQUIRE(rec.size() == 1);
  CHECK(rec[0].label == "target");
  CHECK(rec[0].count == 2);
  CHECK(rec[0].sum_abs == 1.0); // one of the two targets is not the most probable class
}

TEST_CASE("approximator sizes are checked and named", "[learning][errors]") {
  using Catch::Matchers::Contains;
  fa<std::vector<double>, prob<int>> net(fa_name{"netLeft"}, twoLayerNeuronet, 5);
  (void)net.eval(std::vector<double>(300, 0.0));
  CHECK_THROWS_WITH(net.eval(std::vector<double>(299, 0.0)),
                    Contains("netLeft") && Contains("299") && Contains("300"));
  CHECK_THROWS_WITH((fa<std::vector<double>, prob<double>>(fa_name{"wide"}, linear, 4, 3)),
                    Contains("wide") && Contains("one-dimensional"));
  CHECK_THROWS_WITH((fa<std::vector<double>, prob<int>>(fa_name{"odd"}, twoLayerNeuronet, 1, 2)),
                    Contains("odd") && Contains("twoLayerNeuronet takes 1 or 3 numbers"));
  CHECK_THROWS_WITH(net.learning_rate(-1.0), Contains("netLeft") && Contains("learning rate"));
}

TEST_CASE("exact gradient of an expectation, and a plain number trained (paper §3.2)",
          "[learning]") {
  training_mode on;
  fa<std::vector<double>, prob<int>> net(fa_name{"orientation"}, twoLayerNeuronet, 2, 4, 3);
  const std::vector<double> in{0.1, 0.9};
  auto program = [&] {
    prob<double> orientation = prob<double>(net.eval(in)) * 0.5;
    tracked_double turn_cmd = expectation(orientation) + 3.1415;
    return turn_cmd;
  };
  const tracked_double t = program();
  REQUIRE(t.gradient());
  const double target = 4.0;
  // Gradient of (t - target)^2 / 2 from the tracked gradient's entries.
  std::vector<double> grad(net.model().parameters().size(), 0.0);
  for (const auto& e : t.gradient()->entries) {
    std::vector<double> v(e.coeff);
    for (double& c : v) c *= (t.value() - target);
    net.model().backward(e.rec->inputs.data() + e.row * net.model().input_size(), v.data(),
                         grad.data());
  }
  const auto fd = finite_differences(net, [&] {
    const double v = program().value();
    return 0.5 * (v - target) * (v - target);
  });
  require_close(grad, fd);
}

TEST_CASE("a plain number computed from an expectation learns with .train()", "[learning]") {
  // Paper §3.2: the network estimates an orientation, the turn command is computed from it in
  // plain code, and only the turn command is trained.
  ces_test::sampling s(200, 21);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"wall"}, twoLayerNeuronet, 2, 1, 6);
  net.learning_rate(0.02);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(0.2, 2.9);
  auto turn = [&](double a) {
    prob<double> orientation = net.eval(std::vector<double>{std::cos(a), std::sin(a)}) * M_PI;
    tracked_double turn_cmd = expectation(orientation) + 3.1415;
    return turn_cmd;
  };
  auto error_over = [&](int n) {
    std::mt19937_64 test(99);
    double e = 0.0;
    for (int i = 0; i < n; ++i) {
      const double a = angle(test);
      e += std::abs(turn(a).value() - (a + 3.1415));
    }
    return e / n;
  };
  ces::set_training(false);
  const double before = error_over(100);
  ces::set_training(true);
  for (int step = 0; step < 3000; ++step) {
    const double a = angle(rng);
    turn(a).train(a + 3.1415);
  }
  ces::set_training(false);
  const double after = error_over(100);
  INFO("mean absolute turn error before " << before << " rad, after " << after << " rad");
  CHECK(after < 0.25 * before);
  CHECK(after < 0.15);
}

TEST_CASE("sampled gradient through a branch matches the exact gradient",
          "[learning][statistics]") {
  // h = net(in) is a histogram over [0, 1]; cmd = (h > 0.5) in a problock. The exact expected
  // loss -log P(cmd = 1) = -log(mass above 0.5: the upper bins, and half of a middle bin when
  // the count is odd) has an exact gradient by finite differences. The machinery's estimate from N
  // stratified draws must match it: stated tolerance 2% of the largest gradient entry, for at least
  // 95% of the parameters (as Birch's test_grad states a tolerance and a share).
  ces_test::sampling s(20000, 31);
  training_mode on;
  fa<std::vector<double>, prob<double>> net(fa_name{"histogram"}, twoLayerNeuronet, 2, 1, 4);
  const std::vector<double> in{0.4, -0.3};
  auto branch = [&] {
    prob<double> h = net.eval(in);
    prob<int> cmd;
    problock(inputs(h), outputs(cmd), [&](double& h, int& cmd) { cmd = h > 0.5 ? 1 : 0; });
    return cmd;
  };
  const prob<int> cmd = branch();
  REQUIRE_FALSE(cmd.is_exact());
  const auto grad = machinery_gradient(net, cmd, 1);
  auto exact_loss = [&] {
    std::vector<double> a(net.model().output_size());
    net.model().forward(in.data(), a.data());
    const double m = *std::max_element(a.begin(), a.end());
    double all = 0.0, upper = 0.0;
    const std::size_t k = a.size();
    for (std::size_t b = 0; b < k; ++b) {
      const double e = std::exp(a[b] - m);
      all += e;
      upper += ces_test::share_above_half(b, k) * e;
    }
    return -std::log(upper / all);
  };
  const auto fd = finite_differences(net, exact_loss);
  double largest = 0.0;
  for (double g : fd) largest = std::max(largest, std::abs(g));
  std::size_t within = 0;
  for (std::size_t j = 0; j < fd.size(); ++j) within += std::abs(grad[j] - fd[j]) <= 0.02 * largest;
  INFO(within << " of " << fd.size() << " parameters within tolerance");
  CHECK(double(within) >= 0.95 * double(fd.size()));
}

TEST_CASE("prob<vector<double>> outputs: independent histograms, gradient through a branch",
          "[learning][statistics]") {
  ces_test::sampling s(20000, 41);
  training_mode on;
  fa<std::vector<double>, prob<std::vector<double>>> net(fa_name{"pair"}, twoLayerNeuronet, 2, 2,
                                                         3);
  const std::vector<double> in{-0.2, 0.6};
  auto branch = [&] {
    prob<std::vector<double>> v = net.eval(in);
    prob<int> cmd;
    problock(inputs(v), outputs(cmd), [&](std::vector<double>& v, int& cmd) {
      cmd = v.at(0) > 0.5 && v.at(1) < 0.5 ? 1 : 0;
    });
    return cmd;
  };
  // The two elements are drawn independently, so the joint event is not stratified. Tolerance:
  // 5 standard errors of the mean over repetitions (the estimator's measured spread,
  // docs/learning.md) plus 0.5% of the largest gradient entry for the O(1/N) bias
  // of the self-normalised estimate; at least 95% of the parameters must meet it.
  const int reps = 8;
  std::vector<std::vector<double>> runs;
  for (int r = 0; r < reps; ++r) runs.push_back(machinery_gradient(net, branch(), 1));
  auto exact_loss = [&] {
    std::vector<double> a(net.model().output_size());
    REQUIRE(a.size() == 2 * fa_histogram_bins);
    net.model().forward(in.data(), a.data());
    double p = 1.0;
    for (std::size_t d = 0; d < 2; ++d) {
      const double* block = a.data() + d * fa_histogram_bins;
      const double m = *std::max_element(block, block + fa_histogram_bins);
      double all = 0.0, part = 0.0;
      for (std::size_t b = 0; b < fa_histogram_bins; ++b) {
        const double e = std::exp(block[b] - m);
        all += e;
        const double above = ces_test::share_above_half(b, fa_histogram_bins);
        part += e * (d == 0 ? above : 1.0 - above);
      }
      p *= part / all;
    }
    return -std::log(p);
  };
  const auto fd = finite_differences(net, exact_loss);
  double largest = 0.0;
  for (double g : fd) largest = std::max(largest, std::abs(g));
  std::size_t within = 0;
  for (std::size_t j = 0; j < fd.size(); ++j) {
    double mean = 0.0, var = 0.0;
    for (const auto& r : runs) mean += r[j] / reps;
    for (const auto& r : runs) var += (r[j] - mean) * (r[j] - mean) / (reps - 1);
    within += std::abs(mean - fd[j]) <= 5.0 * std::sqrt(var / reps) + 0.005 * largest;
  }
  INFO(within << " of " << fd.size() << " parameters within tolerance");
  CHECK(double(within) >= 0.95 * double(fd.size()));
}

TEST_CASE("weight files (--weights): a training run saves, the next run loads by name, mismatches "
          "are refused",
          "[learning][weights]") {
  using Catch::Matchers::Contains;
  const std::string path = "ces_test_weights.json";
  std::remove(path.c_str());
  std::vector<double> trained;
  {
    training_mode on;
    use_weights_file(path); // no file yet: a training run starts one
    fa<std::vector<double>, prob<int>> netLeft(fa_name{"netLeft"}, twoLayerNeuronet, 5);
    const prob<int> g = netLeft.eval(std::vector<double>(6, 0.5));
    g.train(1);
    trained.assign(netLeft.model().parameters().begin(), netLeft.model().parameters().end());
    finish_weights(); // saves
  }
  auto file_bytes = [&] {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string saved = file_bytes();
  REQUIRE_FALSE(saved.empty());
  {
    // The next run: Table 1's form learns its shape from the entry, before any input.
    use_weights_file(path);
    fa<std::vector<double>, prob<int>> netLeft(fa_name{"netLeft"}, twoLayerNeuronet, 5);
    const std::vector<double> loaded(netLeft.model().parameters().begin(),
                                     netLeft.model().parameters().end());
    CHECK(loaded == trained);
    CHECK_THROWS_WITH(netLeft.eval(std::vector<double>(7, 0.0)),
                      Contains("netLeft") && Contains("7"));
    finish_weights(); // not training: nothing saved
  }
  CHECK(file_bytes() == saved);
  {
    use_weights_file(path);
    CHECK_THROWS_WITH(
        (fa<std::vector<double>, prob<int>>(fa_name{"netRight"}, twoLayerNeuronet, 5)),
        Contains(path) && Contains("netRight") && Contains("no approximator"));
    CHECK_THROWS_WITH((fa<std::vector<double>, prob<int>>(fa_name{"netLeft"}, twoLayerNeuronet, 4)),
                      Contains("netLeft") && Contains("shape"));
    CHECK_THROWS_WITH(finish_weights(), Contains("netLeft") && Contains("did not create"));
  }
  CHECK(file_bytes() == saved);
  CHECK_THROWS_WITH(use_weights_file("does_not_exist.json"), Contains("does not exist"));
  std::remove(path.c_str());
}

TEST_CASE("a NaN target is an unknown truth outside training mode, an error in it", "[learning]") {
  using Catch::Matchers::Contains;
  const double nan = std::nan("");
  fa<std::vector<double>, prob<double>> net(fa_name{"unknown"}, linear, 1, 1);
  ces::set_training(false);
  ces::clear_recorded_errors();
  const prob<double> y = net.eval(std::vector<double>{1.0});
  y.train(nan, "x"); // a robot without a teacher: nothing recorded
  CHECK(ces::recorded_errors().empty());
  y.train(0.5, "x");
  REQUIRE(ces::recorded_errors().size() == 1); // a known truth is recorded as before
  CHECK(ces::recorded_errors()[0].count == 1);
  CHECK_THROWS_WITH(y.train(std::numeric_limits<double>::infinity(), "x"), Contains("not finite"));
  {
    training_mode on;
    const prob<double> z = net.eval(std::vector<double>{1.0});
    CHECK_THROWS_WITH(z.train(nan, "x"), Contains("the target nan is not finite"));
  }
  ces::clear_recorded_errors();
}
