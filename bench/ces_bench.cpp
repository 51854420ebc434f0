// Benchmarks: each CES case beside the hand-written C++ a robotics programmer would write for
// the same work (std::vector and <random>), in the same binary and run. Name pairs
// <case>_ces / <case>_baseline; scripts/bench-ratios.py prints the ratios.
#include <ces/ces.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

constexpr std::size_t million = 1000000;

struct sample_count {
  explicit sample_count(std::size_t n) : old(ces::config().samples) { ces::config().samples = n; }
  ~sample_count() { ces::config().samples = old; }
  std::size_t old;
};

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
// No hand-written twin: this measures how multiply grows with N (it must not be quadratic).
void multiply_kde_growth(benchmark::State& state) {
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
void orientation_step_eval_only(benchmark::State& s) { orientation_step<false>(s); }
void orientation_step_train(benchmark::State& s) { orientation_step<true>(s); }

} // namespace

BENCHMARK(cos_product_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(cos_product_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(multiply_density_ces)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_density_baseline)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_kde_growth)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond)->Complexity();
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

BENCHMARK_MAIN();
