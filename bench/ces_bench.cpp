// Benchmarks: each CES case beside the hand-written C++ a robotics programmer would write for
// the same work (std::vector and <random>), in the same binary and run. Name pairs
// <case>_ces / <case>_baseline; scripts/bench-ratios.py prints the ratios. The mail robot's
// control loop is in mail_loop.cpp; the baselines' shared helpers in handwritten.hpp.
//
// Over ~400 lines: a list of independent cases, each a pair of short functions; they share one
// binary so that each ratio comes from one run.
#include <ces/ces.hpp>
#include <ces/parallel.hpp>
#include <ces/vector_math.hpp>

#include <benchmark/benchmark.h>

#include "handwritten.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace ces::handwritten;

constexpr std::size_t million = 1000000;

// ---- z = x + y on N = 10^6 samples (the operation alone; operands drawn beforehand) ----
void sum_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
  const ces::prob<double> y = ces::NORMAL1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> z = x + y;
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void sum_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(million), y(million);
  for (auto& v : x) v = u(rng);
  for (auto& v : y) v = g(rng);
  for (auto _ : state) {
    std::vector<double> z(million);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] + y[i];
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- the same with the draws: x = UNIFORM1D, y = NORMAL1D, z = x + y ----
// CES draws in bulk from its counter-based engine (Box-Muller on SLEEF's vector log and sincospi,
// chunked over threads: docs/runtime.md, "Random draws"); the baseline is plain <random>.
void draw_and_sum_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  for (auto _ : state) {
    ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
    ces::prob<double> y = ces::NORMAL1D(0.0, 1.0);
    ces::prob<double> z = x + y;
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void draw_and_sum_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<double> x(million), y(million), z(million);
    for (auto& v : x) v = u(rng);
    for (auto& v : y) v = g(rng);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] + y[i];
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- a problock with a branch on N = 10^6 samples ----
//   problock (x; y) { if (x > 0.5) y = 2 * x; else y = -x; }
void problock_branch_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> y;
    ces::problock(ces::inputs(x), ces::outputs(y), [&](double& x, double& y) {
      if (x > 0.5)
        y = 2.0 * x;
      else
        y = -x;
    });
    benchmark::DoNotOptimize(y.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void problock_branch_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(million);
  for (auto& v : x) v = u(rng);
  for (auto _ : state) {
    std::vector<double> y(million);
    for (std::size_t i = 0; i < million; ++i) {
      if (x[i] > 0.5)
        y[i] = 2.0 * x[i];
      else
        y[i] = -x[i];
    }
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- x * cos(theta) on N = 10^6 ----
// CES's cos of a prob<double> is SLEEF's vector cos over the samples (vector_math.hpp); the
// baseline is the scalar libm loop.
void cos_product_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::NORMAL1D(1.0, 0.1);
  const ces::prob<double> theta = ces::UNIFORM1D(0.0, M_PI);
  for (auto _ : state) {
    ces::prob<double> z = x * cos(theta);
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void cos_product_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(1.0, std::sqrt(0.1));
  std::uniform_real_distribution<double> u(0.0, M_PI);
  std::vector<double> x(million), theta(million);
  for (auto& v : x) v = g(rng);
  for (auto& v : theta) v = u(rng);
  for (auto _ : state) {
    std::vector<double> z(million);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] * std::cos(theta[i]);
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- multiply: a particle filter's measurement update (likelihood with a density) ----
// CES: posterior = multiply(prior, NORMAL1D(z, r)); by hand: weights = pdf, normalise,
// systematic resampling when the effective sample size drops below N/2.
void multiply_density_ces(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  sample_count n(count);
  ces::seed(1);
  const ces::prob<double> prior = ces::NORMAL1D(0.0, 1.0);
  const ces::prob<double> likelihood = ces::NORMAL1D(0.7, 0.3);
  for (auto _ : state) {
    ces::prob<double> post = ces::multiply(prior, likelihood);
    benchmark::DoNotOptimize(post.values().data());
  }
  state.SetComplexityN(state.range(0));
}
void multiply_density_baseline(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> prior(count);
  for (auto& v : prior) v = g(rng);
  const double mean = 0.7, var = 0.3;
  for (auto _ : state) {
    std::vector<double> w(count);
    double sum = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      const double d = prior[i] - mean;
      sum += (w[i] = std::exp(-0.5 * d * d / var) / std::sqrt(2 * M_PI * var));
    }
    double s2 = 0.0;
    for (auto& v : w) {
      v /= sum;
      s2 += v * v;
    }
    std::vector<double> post(prior);
    if (1.0 / s2 < 0.5 * double(count)) {
      std::uniform_real_distribution<double> u(0.0, 1.0 / double(count));
      double pos = u(rng), cum = w[0];
      std::size_t j = 0;
      for (std::size_t k = 0; k < count; ++k, pos += 1.0 / double(count)) {
        while (pos > cum && j + 1 < count) cum += w[++j];
        post[k] = prior[j];
      }
      std::shuffle(post.begin(), post.end(), rng);
    }
    benchmark::DoNotOptimize(post.data());
  }
  state.SetComplexityN(state.range(0));
}

// ---- multiply of two sampled distributions without densities (kernel density estimate) ----
// Also how multiply grows with N (it must not be quadratic): scripts/bench-ratios.py prints the
// exponent of multiply_kde_ces between 10^3 and 10^5.
void multiply_kde_ces(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  sample_count n(count);
  ces::seed(1);
  const ces::prob<double> prior = ces::NORMAL1D(0.0, 1.0) + 0.0;
  const ces::prob<double> likelihood = ces::NORMAL1D(0.7, 0.3) + 0.0;
  for (auto _ : state) {
    ces::prob<double> post = ces::multiply(prior, likelihood);
    benchmark::DoNotOptimize(post.values().data());
  }
  state.SetComplexityN(state.range(0));
}

// By hand (the same algorithm as bench/numpy_peer.py): a binned Gaussian kernel density of the
// likelihood's samples (handwritten.hpp's binned_kde on 512 grid points), interpolated at the
// prior's samples; those weights normalised, then systematic resampling back to N.
void kde_multiply(const std::vector<double>& x, const std::vector<double>& y,
                  std::vector<double>& out, std::mt19937_64& rng) {
  binned_kde kde;
  kde.build(y, 1e-12, 512);
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) w[i] = kde(x[i]);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  resample_systematic(x, w, u(rng), out);
}
void multiply_kde_baseline(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gx(0.0, 1.0), gy(0.7, std::sqrt(0.3));
  std::vector<double> x(count), y(count), post;
  for (auto& v : x) v = gx(rng);
  for (auto& v : y) v = gy(rng);
  for (auto _ : state) {
    kde_multiply(x, y, post, rng);
    benchmark::DoNotOptimize(post.data());
  }
  state.SetComplexityN(state.range(0));
}

// ---- truncate on N = 10^5 samples with a density ----
void truncate_ces(benchmark::State& state) {
  sample_count n(100000);
  ces::seed(1);
  const ces::prob<double> x = ces::NORMAL1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> t = ces::probtrunc(x, 0.01);
    benchmark::DoNotOptimize(t.values().data());
  }
}
void truncate_baseline(benchmark::State& state) {
  // By hand: drop the 1% of samples with the lowest density, resample back to N.
  const std::size_t count = 100000;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(count);
  for (auto& v : x) v = g(rng);
  for (auto _ : state) {
    std::vector<std::pair<double, std::size_t>> dens(count);
    for (std::size_t i = 0; i < count; ++i) dens[i] = {std::exp(-0.5 * x[i] * x[i]), i};
    std::sort(dens.begin(), dens.end());
    const std::size_t keep_from = count / 100;
    std::vector<double> out(count);
    std::uniform_int_distribution<std::size_t> pick(keep_from, count - 1);
    for (auto& v : out) v = x[dens[pick(rng)].second];
    benchmark::DoNotOptimize(out.data());
  }
}

// ---- learning: one step of Table 1's orientation estimator, eval only vs eval + train ----
// alphaLocal = netSonar.eval(scan) * pi; alpha = multiply(alpha, alphaLocal); alpha.train(t)
template <bool Train>
void orientation_step(benchmark::State& state) {
  sample_count n(1000);
  ces::seed(1);
  ces::set_training(Train);
  ces::fa<std::vector<double>, ces::prob<double>> net(ces::fa_name{"netSonar"},
                                                      ces::twoLayerNeuronet, 5);
  std::vector<double> scan(24);
  for (std::size_t i = 0; i < 24; ++i) scan[i] = 100.0 + 10.0 * double(i % 5);
  ces::prob<double> alpha = ces::UNIFORM1D(0.0, M_PI);
  for (auto _ : state) {
    ces::prob<double> local = net.eval(scan) * M_PI;
    alpha = ces::multiply(alpha, local) + ces::NORMAL1D(0.0, 0.01);
    alpha.truncate(0.01);
    if (Train) alpha.train(1.0);
    benchmark::DoNotOptimize(alpha.values().data());
  }
  ces::set_training(false);
}
void orientation_step_eval_only(benchmark::State& s) {
  orientation_step<false>(s);
}
void orientation_step_train(benchmark::State& s) {
  orientation_step<true>(s);
}

// ---- function approximator: the mail robot's gesture net (300 inputs, 5 hidden, 2 classes) ----
// CES: gesture = netLeft.eval(image); gesture.train(label) in training mode. Inputs are
// standardised on both sides (the shipped default): the baseline keeps the same running
// statistics (Welford, updated in training) and evaluates at (x - mean) / sd.
std::vector<std::vector<double>> gesture_images() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> img(2, std::vector<double>(300));
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < 300; ++i)
      img[c][i] = 0.3 * u(rng) + ((i % 20 < 10) == (c == 0) ? 0.5 : 0.0);
  return img;
}

template <bool Train>
void fa_gesture_ces(benchmark::State& state) {
  sample_count n(1000);
  ces::seed(1);
  ces::set_training(Train);
  ces::fa<std::vector<double>, ces::prob<int>> net(ces::fa_name{"netLeft"}, ces::twoLayerNeuronet,
                                                   5);
  const auto img = gesture_images();
  std::size_t k = 0;
  for (auto _ : state) {
    const int label = int(k++ & 1);
    ces::prob<int> g = net.eval(img[std::size_t(label)]);
    if (Train) g.train(label);
    benchmark::DoNotOptimize(&g);
  }
  ces::set_training(false);
}
// By hand: (training: update the input statistics) standardise, forward, softmax; training:
// cross-entropy gradient (p - e_label) backpropagated through W2, tanh, W1, then one Adam step.
template <bool Train>
void fa_gesture_baseline(benchmark::State& state) {
  mlp net(300, 5, 2, 1);
  const std::size_t P = net.W1.size() + net.b1.size() + net.W2.size() + net.b2.size();
  adam opt(P);
  std::vector<double> theta(P), grad(P), dh(net.H);
  const auto img = gesture_images();
  std::size_t k = 0;
  for (auto _ : state) {
    const int label = int(k++ & 1);
    const double* in = img[std::size_t(label)].data();
    if (Train) net.observe(in);
    net.forward(in);
    net.softmax();
    std::vector<double> p = net.out; // the distribution handed back
    benchmark::DoNotOptimize(p.data());
    if (!Train) continue;
    // Gradient of -log p[label] with respect to the logits: p - e_label.
    std::fill(grad.begin(), grad.end(), 0.0);
    double* gW1 = grad.data();
    double* gb1 = gW1 + net.W1.size();
    double* gW2 = gb1 + net.H;
    double* gb2 = gW2 + net.W2.size();
    std::fill(dh.begin(), dh.end(), 0.0);
    for (std::size_t o = 0; o < net.O; ++o) {
      const double d = p[o] - (int(o) == label ? 1.0 : 0.0);
      gb2[o] = d;
      for (std::size_t j = 0; j < net.H; ++j) {
        gW2[o * net.H + j] = d * net.h[j];
        dh[j] += d * net.W2[o * net.H + j];
      }
    }
    for (std::size_t j = 0; j < net.H; ++j) {
      const double da = dh[j] * (1.0 - net.h[j] * net.h[j]);
      gb1[j] = da;
      for (std::size_t i = 0; i < net.I; ++i) gW1[j * net.I + i] = da * net.xs[i];
    }
    // One Adam step over the flat parameter vector (as the runtime keeps it).
    std::copy(net.W1.begin(), net.W1.end(), theta.begin());
    std::copy(net.b1.begin(), net.b1.end(), theta.begin() + long(net.W1.size()));
    std::copy(net.W2.begin(), net.W2.end(), theta.begin() + long(net.W1.size() + net.H));
    std::copy(net.b2.begin(), net.b2.end(), theta.end() - long(net.O));
    opt.step(theta, grad);
    std::copy(theta.begin(), theta.begin() + long(net.W1.size()), net.W1.begin());
    std::copy(theta.begin() + long(net.W1.size()), theta.begin() + long(net.W1.size() + net.H),
              net.b1.begin());
    std::copy(theta.begin() + long(net.W1.size() + net.H), theta.end() - long(net.O),
              net.W2.begin());
    std::copy(theta.end() - long(net.O), theta.end(), net.b2.begin());
  }
}
void fa_eval_train_ces(benchmark::State& s) {
  fa_gesture_ces<true>(s);
}
void fa_eval_train_baseline(benchmark::State& s) {
  fa_gesture_baseline<true>(s);
}
void fa_eval_ces(benchmark::State& s) {
  fa_gesture_ces<false>(s);
}
void fa_eval_baseline(benchmark::State& s) {
  fa_gesture_baseline<false>(s);
}

// ---- every kernel on every instruction-set path: kernel_<name>/<path> ----
// The same work on the scalar, AVX2 and AVX-512 kernel sets (docs/runtime.md, "What is
// reproducible where"; the three give the same bits), side by side in one run. A path the CPU
// cannot run is reported as skipped (an error row naming it). The elementwise functions over 10^6
// values in one call on one thread; the draws on one thread (CES_THREADS does not apply); x *
// cos(theta), the case, as cos_product_ces runs it (default threads).
void on_path(benchmark::State& state, ces::detail::isa path) {
  if (!ces::detail::isa_supported(path)) {
    state.SkipWithError(
        (std::string("skipped: this CPU cannot run the ") + ces::detail::isa_name(path) + " path")
            .c_str());
    return;
  }
  ces::detail::set_isa(path);
}

// Inputs of the robot's kind for each function: angles in [0, pi), arguments in the domain.
std::vector<double> kernel_inputs(double lo, double hi) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(million);
  for (auto& x : v) x = u(rng);
  return v;
}

void kernel_function(benchmark::State& state, ces::detail::isa path, ces::detail::elementwise f,
                     double lo, double hi) {
  const ces::detail::isa old = ces::detail::active_isa();
  on_path(state, path);
  if (state.error_occurred()) return;
  const std::vector<double> in = kernel_inputs(lo, hi);
  std::vector<double> out(million);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ces::detail::apply_elementwise(f, in, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * million);
  ces::detail::set_isa(old);
}

void kernel_atan2(benchmark::State& state, ces::detail::isa path) {
  const ces::detail::isa old = ces::detail::active_isa();
  on_path(state, path);
  if (state.error_occurred()) return;
  const std::vector<double> y = kernel_inputs(-1.0, 1.0), x = kernel_inputs(-2.0, 2.0);
  std::vector<double> out(million);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        ces::detail::apply_elementwise(ces::detail::elementwise2::atan2, y, x, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * million);
  ces::detail::set_isa(old);
}

template <class Draw>
void kernel_draw(benchmark::State& state, ces::detail::isa path, Draw draw) {
  const ces::detail::isa old = ces::detail::active_isa();
  on_path(state, path);
  if (state.error_occurred()) return;
  sample_count n(million);
  const std::size_t old_threads = ces::threads();
  ces::set_threads(1);
  ces::seed(1);
  for (auto _ : state) {
    ces::prob<double> x = draw();
    benchmark::DoNotOptimize(x.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
  ces::set_threads(old_threads);
  ces::detail::set_isa(old);
}

void kernel_cos_product(benchmark::State& state, ces::detail::isa path) {
  const ces::detail::isa old = ces::detail::active_isa();
  on_path(state, path);
  if (state.error_occurred()) return;
  cos_product_ces(state);
  ces::detail::set_isa(old);
}

// Registered before main runs (BENCHMARK_MAIN), in the order path by path within each kernel.
const int kernels_registered = [] {
  using ces::detail::elementwise;
  using ces::detail::isa;
  struct function {
    const char* name;
    elementwise f;
    double lo, hi;
  };
  const function functions[] = {
      {"sin", elementwise::sin, 0.0, M_PI},       {"cos", elementwise::cos, 0.0, M_PI},
      {"tan", elementwise::tan, -1.5, 1.5},       {"asin", elementwise::asin, -1.0, 1.0},
      {"acos", elementwise::acos, -1.0, 1.0},     {"atan", elementwise::atan, -10.0, 10.0},
      {"exp", elementwise::exp, -10.0, 10.0},     {"log", elementwise::log, 1e-3, 100.0},
      {"log10", elementwise::log10, 1e-3, 100.0}, {"sqrt", elementwise::sqrt, 0.0, 100.0},
  };
  const isa paths[] = {isa::scalar, isa::avx2, isa::avx512};
  const auto name = [](const char* kernel, isa path) {
    return std::string("kernel_") + kernel + "/" + ces::detail::isa_name(path);
  };
  for (const function& fn : functions)
    for (isa path : paths)
      benchmark::RegisterBenchmark(name(fn.name, path).c_str(), kernel_function, path, fn.f, fn.lo,
                                   fn.hi)
          ->Unit(benchmark::kMillisecond);
  for (isa path : paths)
    benchmark::RegisterBenchmark(name("atan2", path).c_str(), kernel_atan2, path)
        ->Unit(benchmark::kMillisecond);
  for (isa path : paths)
    benchmark::RegisterBenchmark(name("normal_draw", path).c_str(), [path](benchmark::State& s) {
      kernel_draw(s, path, [] { return ces::NORMAL1D(0.0, 1.0); });
    })->Unit(benchmark::kMillisecond);
  for (isa path : paths)
    benchmark::RegisterBenchmark(name("exponential_draw", path).c_str(), [path](
                                                                             benchmark::State& s) {
      kernel_draw(s, path, [] { return ces::EXPONENTIAL(2.0); });
    })->Unit(benchmark::kMillisecond);
  for (isa path : paths)
    benchmark::RegisterBenchmark(name("cos_product", path).c_str(), kernel_cos_product, path)
        ->Unit(benchmark::kMillisecond);
  return 0;
}();

} // namespace

BENCHMARK(cos_product_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(cos_product_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(multiply_density_ces)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_density_baseline)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_kde_ces)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_kde_baseline)
    ->RangeMultiplier(10)
    ->Range(1000, 100000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(truncate_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(truncate_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(orientation_step_eval_only)->Unit(benchmark::kMicrosecond);
BENCHMARK(orientation_step_train)->Unit(benchmark::kMicrosecond);
BENCHMARK(sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_baseline)->Unit(benchmark::kMillisecond);

BENCHMARK(fa_eval_train_ces)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_train_baseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_ces)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_baseline)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
