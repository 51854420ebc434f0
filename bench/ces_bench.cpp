// Benchmarks: each CES case beside the hand-written C++ a robotics programmer would write for
// the same work (std::vector and <random>), in the same binary and run. Name pairs
// <case>_ces / <case>_baseline; scripts/bench-ratios.py prints the ratios.
#include <ces/ces.hpp>

#include <benchmark/benchmark.h>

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

BENCHMARK(orientation_step_eval_only)->Unit(benchmark::kMicrosecond);
BENCHMARK(orientation_step_train)->Unit(benchmark::kMicrosecond);
BENCHMARK(sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_baseline)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
