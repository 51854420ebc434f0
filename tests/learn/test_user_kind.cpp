// A user-defined approximator kind (spec §5: "a user can add a kind by implementing the
// documented approximator interface"): a quadratic model defined here, outside the runtime,
// used by fa<> through both new constructor forms (a factory, a ready instance). It must
// evaluate, have its gradient computed through the machinery (checked against finite
// differences), learn a task a linear model cannot, and round-trip through a weight file, whose
// refusals work for it as for the shipped kinds.
#include <ces/ces.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

using Catch::Matchers::Contains;
using ces::fa;
using ces::prob;

namespace {

// out_k = sum_i (a_ki x_i^2 + b_ki x_i) + c_k.  Parameters, flat: A (O x I, row-major),
// B (O x I, row-major), c (O). Shape for weight files: [I, O] (input size first, as fa<>
// requires of every kind).
class quadratic final : public ces::approximator {
public:
  quadratic(std::size_t in, std::size_t out, double init = 0.1)
      : in_(in), out_(out), p_(2 * in * out + out, 0.0) {
    // Small deterministic starting weights of the user's choosing.
    for (std::size_t k = 0; k < 2 * in * out; ++k) p_[k] = init * std::sin(1.0 + double(k));
  }
  std::string kind() const override { return "quadratic"; }
  std::size_t input_size() const override { return in_; }
  std::size_t output_size() const override { return out_; }
  std::vector<std::size_t> shape() const override { return {in_, out_}; }
  std::span<double> parameters() override { return p_; }
  std::span<const double> parameters() const override { return p_; }
  void forward(const double* x, double* y) const override {
    const double* a = p_.data();
    const double* b = a + in_ * out_;
    const double* c = b + in_ * out_;
    for (std::size_t k = 0; k < out_; ++k) {
      double s = c[k];
      for (std::size_t i = 0; i < in_; ++i)
        s += a[k * in_ + i] * x[i] * x[i] + b[k * in_ + i] * x[i];
      y[k] = s;
    }
  }
  void backward(const double* x, const double* v, double* g) const override {
    double* ga = g;
    double* gb = ga + in_ * out_;
    double* gc = gb + in_ * out_;
    for (std::size_t k = 0; k < out_; ++k) {
      for (std::size_t i = 0; i < in_; ++i) {
        ga[k * in_ + i] += v[k] * x[i] * x[i];
        gb[k * in_ + i] += v[k] * x[i];
      }
      gc[k] += v[k];
    }
  }

private:
  std::size_t in_, out_;
  std::vector<double> p_;
};

std::unique_ptr<ces::approximator> make_quadratic(std::size_t in, std::size_t out) {
  return std::make_unique<quadratic>(in, out);
}

struct training_mode {
  training_mode() { ces::set_training(true); }
  ~training_mode() { ces::set_training(false); }
};

std::string temp_file(const std::string& stem) {
  return (std::filesystem::temp_directory_path() /
          (stem + "_" + std::to_string(::getpid()) + ".json"))
      .string();
}

std::string bytes_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

} // namespace

TEST_CASE("a user kind through a factory: sizes, evaluation, the machinery's gradient",
          "[user kind]") {
  // The factory is called with the input size and the number of raw outputs fa<> needs.
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  auto factory = [&](std::size_t in, std::size_t out) {
    calls.emplace_back(in, out);
    return make_quadratic(in, out);
  };
  fa<std::vector<double>, prob<int>> given(ces::fa_name{"given"}, factory, 3, 4);
  REQUIRE(calls.size() == 1);
  CHECK(calls[0] == std::pair<std::size_t, std::size_t>{3, 4});
  fa<std::vector<double>, prob<double>> inferred(ces::fa_name{"inferred"}, factory);
  CHECK(calls.size() == 1); // Table 1 form: made at the first eval
  (void)inferred.eval(std::vector<double>{0.1, 0.2});
  REQUIRE(calls.size() == 2);
  CHECK(calls[1] == std::pair<std::size_t, std::size_t>{2, ces::fa_histogram_bins});
  CHECK(inferred.model().kind() == "quadratic");
  CHECK_THROWS_WITH(inferred.eval(std::vector<double>{0.1}),
                    Contains("inferred") && Contains("1") && Contains("2"));
  fa<double, double> plain(factory, 1, 1);
  CHECK(plain.eval(2.0) == Approx(4 * 0.1 * std::sin(1.0) + 2 * 0.1 * std::sin(2.0)));

  // Exact categorical output: the machinery's gradient of -log P(y == 1), through the user's
  // backward(), against central finite differences of the exact loss (every parameter,
  // relative tolerance 1e-6).
  training_mode on;
  const std::vector<double> in{0.5, -1.2, 0.3};
  const prob<int> y = given.eval(in);
  REQUIRE(y.is_exact());
  REQUIRE(y.scores());
  const double pt = ces::mass(y, 1);
  std::vector<double> g(y.size());
  for (std::size_t i = 0; i < y.size(); ++i)
    g[i] = -y.weight(i) * ((y.values()[i] == 1 ? 1.0 / pt : 0.0) - 1.0);
  ces::detail::accumulate_gradient(y.scores(), g);
  const std::vector<double> grad = given.detail_state().pending;
  std::fill(given.detail_state().pending.begin(), given.detail_state().pending.end(), 0.0);
  ces::set_training(false);
  auto params = given.model().parameters();
  REQUIRE(grad.size() == params.size());
  for (std::size_t j = 0; j < params.size(); ++j) {
    const double keep = params[j], h = 1e-6;
    params[j] = keep + h;
    const double up = -std::log(ces::mass(given.eval(in), 1));
    params[j] = keep - h;
    const double down = -std::log(ces::mass(given.eval(in), 1));
    params[j] = keep;
    INFO("parameter " << j);
    CHECK(grad[j] == Approx((up - down) / (2 * h)).margin(1e-8).epsilon(1e-6));
  }
}

TEST_CASE("a user kind, ready made: its sizes are its own, and bad user kinds are refused by name",
          "[user kind][errors]") {
  fa<std::vector<double>, prob<int>> ready(ces::fa_name{"ready"},
                                           std::make_unique<quadratic>(2, 3));
  const prob<int> y = ready.eval(std::vector<double>{1.0, 2.0});
  CHECK(y.size() == 3);
  CHECK_THROWS_WITH(ready.eval(std::vector<double>{1.0}),
                    Contains("ready") && Contains("1") && Contains("2"));
  CHECK_THROWS_WITH((fa<std::vector<double>, prob<double>>(ces::fa_name{"narrow"},
                                                           std::make_unique<quadratic>(2, 3))),
                    Contains("narrow") &&
                        Contains(std::to_string(ces::fa_histogram_bins) + " raw outputs"));
  CHECK_THROWS_WITH(
      (fa<std::vector<double>, prob<int>>(ces::fa_name{"one"}, std::make_unique<quadratic>(2, 1))),
      Contains("one") && Contains("at least 2 classes"));
  CHECK_THROWS_WITH((fa<std::vector<double>, prob<int>>(ces::fa_name{"none"},
                                                        std::unique_ptr<ces::approximator>())),
                    Contains("none") && Contains("null"));
  // A factory that ignores the sizes it is given.
  auto wrong = [](std::size_t, std::size_t) { return make_quadratic(5, 2); };
  CHECK_THROWS_WITH((fa<std::vector<double>, prob<int>>(ces::fa_name{"wrong"}, wrong, 3, 2)),
                    Contains("wrong") && Contains("quadratic") && Contains("5 inputs") &&
                        Contains("3 and 2 are needed"));
  auto null_factory = [](std::size_t, std::size_t) { return std::unique_ptr<ces::approximator>(); };
  fa<std::vector<double>, prob<int>> lazy(ces::fa_name{"lazy"}, null_factory);
  CHECK_THROWS_WITH(lazy.eval(std::vector<double>{1.0}),
                    Contains("lazy") && Contains("returned null"));
  CHECK_THROWS_WITH(
      (fa<std::vector<double>, prob<int>>(ces::fa_name{"half"}, make_quadratic, 3, 0)),
      Contains("half") && Contains("both"));
}

TEST_CASE("a user kind learns what a linear model cannot, and round-trips through a weight file",
          "[user kind][weights][statistics]") {
  // Class 1 iff |x| < 0.5 for x uniform in [-1, 1] (chance 50%): a linear model of x (a
  // threshold) gets at most 75% right, a quadratic one can separate it. Trained only through the
  // categorical's negative log-likelihood, default learning rate.
  ces::seed(4);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto accuracy = [&](auto& net, int tests) {
    std::mt19937_64 t(99);
    int correct = 0;
    for (int k = 0; k < tests; ++k) {
      const double x = u(t);
      correct += (ces::mass(net.eval(x), 1) > 0.5) == (std::abs(x) < 0.5);
    }
    return double(correct) / tests;
  };
  const std::string path = temp_file("ces_user_kind_weights");
  std::remove(path.c_str());
  std::vector<double> trained;
  double lin = 0.0, quad = 0.0;
  {
    training_mode on;
    ces::use_weights_file(path); // no file yet: a training run starts one
    fa<double, prob<int>> net(ces::fa_name{"quad"}, make_quadratic);
    fa<double, prob<int>> straight(ces::fa_name{"straight"}, ces::linear, 1, 2);
    for (int step = 0; step < 3000; ++step) {
      const double x = u(rng);
      const int label = std::abs(x) < 0.5 ? 1 : 0;
      net.eval(x).train(label);
      straight.eval(x).train(label);
    }
    ces::set_training(false);
    quad = accuracy(net, 1000);
    lin = accuracy(straight, 1000);
    ces::set_training(true);
    trained.assign(net.model().parameters().begin(), net.model().parameters().end());
    ces::finish_weights(); // saves both
  }
  INFO("accuracy: quadratic " << quad << ", linear " << lin);
  std::printf("user kind: accuracy after 3000 steps: quadratic %.3f, linear %.3f\n", quad, lin);
  // 1000 test points: one standard error of an accuracy is at most 1.6%, so the linear model's
  // ceiling of 75% is below 0.85 by more than 5 of them.
  CHECK(quad >= 0.95);
  CHECK(lin < 0.85);

  // What the file records for a user kind: its kind() and shape(), and the flat parameters.
  const std::string saved = bytes_of(path);
  CHECK_THAT(saved, Contains("\"kind\": \"quadratic\"") && Contains("\"shape\": [1, 2]"));
  {
    // The next run: the Table 1 form takes its input size from the entry; bit-exact parameters.
    ces::use_weights_file(path);
    fa<double, prob<int>> net(ces::fa_name{"quad"}, make_quadratic);
    fa<double, prob<int>> straight(ces::fa_name{"straight"}, ces::linear, 1, 2);
    const std::vector<double> loaded(net.model().parameters().begin(),
                                     net.model().parameters().end());
    CHECK(loaded == trained);
    CHECK(accuracy(net, 1000) == quad);
    ces::finish_weights(); // not training: nothing saved
  }
  CHECK(bytes_of(path) == saved);
  {
    // Another kind under the same name, another shape, another kind for a shipped entry: each
    // refused, naming the approximator; the file stays as it was.
    ces::use_weights_file(path);
    CHECK_THROWS_WITH((fa<double, prob<int>>(ces::fa_name{"quad"}, ces::linear, 1, 2)),
                      Contains("quad") && Contains("a quadratic in the file but a linear"));
    CHECK_THROWS_WITH((fa<double, prob<int>>(ces::fa_name{"quad"}, make_quadratic, 1, 3)),
                      Contains("quad") && Contains("shape"));
    CHECK_THROWS_WITH(
        (fa<double, prob<int>>(ces::fa_name{"straight"}, std::make_unique<quadratic>(1, 2))),
        Contains("straight") && Contains("a linear in the file but a quadratic"));
    CHECK_THROWS_WITH(ces::finish_weights(), Contains("did not create"));
  }
  CHECK(bytes_of(path) == saved);
  std::remove(path.c_str());
}

TEST_CASE("outside training, input draws with the same bits share one forward pass and get the "
          "same output draws as when each is evaluated",
          "[user kind]") {
  // A kind that counts its forward passes (no input statistics: user kinds have none, so in
  // training mode nothing but the scores differs).
  struct counting final : public ces::approximator {
    quadratic q;
    std::size_t* calls;
    counting(std::size_t in, std::size_t out, std::size_t* c) : q(in, out), calls(c) {}
    std::string kind() const override { return "counting"; }
    std::size_t input_size() const override { return q.input_size(); }
    std::size_t output_size() const override { return q.output_size(); }
    std::vector<std::size_t> shape() const override { return q.shape(); }
    std::span<double> parameters() override { return q.parameters(); }
    std::span<const double> parameters() const override { return q.parameters(); }
    void forward(const double* x, double* y) const override {
      ++*calls;
      q.forward(x, y);
    }
    void backward(const double* x, const double* v, double* g) const override {
      q.backward(x, v, g);
    }
  };
  std::size_t calls = 0;
  auto factory = [&](std::size_t in, std::size_t out) -> std::unique_ptr<ces::approximator> {
    return std::make_unique<counting>(in, out, &calls);
  };
  fa<prob<std::vector<double>>, prob<double>> hist(ces::fa_name{"hist"}, factory, 2, 1);
  fa<prob<std::vector<double>>, prob<int>> cat(ces::fa_name{"cat"}, factory, 2, 3);
  fa<prob<std::vector<double>>, prob<std::vector<double>>> hists(ces::fa_name{"hists"}, factory, 2,
                                                                 2);
  // 1000 draws of three distinct rows, and -0.0 beside 0.0 (other bits: its own row).
  const std::vector<std::vector<double>> rows{{0.5, -1.0}, {2.0, 0.25}, {0.0, 1.0}, {-0.0, 1.0}};
  std::vector<std::vector<double>> draws;
  for (std::size_t i = 0; i < 1000; ++i) draws.push_back(rows[(i * 7 + i / 3) % rows.size()]);
  const auto in = prob<std::vector<double>>::from_samples(draws);

  auto run = [&](auto& net, bool train) {
    ces::set_training(train);
    ces::seed(42);
    calls = 0;
    auto out = net.eval(in);
    ces::set_training(false);
    return std::pair{out.values(), calls};
  };
  const auto [h_shared, h_calls] = run(hist, false);
  const auto [h_each, h_calls_each] = run(hist, true);
  CHECK(h_calls == rows.size());
  CHECK(h_calls_each == draws.size());
  CHECK(h_shared == h_each); // bit for bit
  const auto [c_shared, c_calls] = run(cat, false);
  const auto [c_each, c_calls_each] = run(cat, true);
  CHECK(c_calls == rows.size());
  CHECK(c_calls_each == draws.size());
  CHECK(c_shared == c_each);
  const auto [v_shared, v_calls] = run(hists, false);
  const auto [v_each, v_calls_each] = run(hists, true);
  CHECK(v_calls == rows.size());
  CHECK(v_calls_each == draws.size());
  CHECK(v_shared == v_each);
}
