// The Gaussian form against samples and against a hand-written filter (docs/performance.md,
// "Parametric form"): one 1-D Kalman filter step (predict x' = a x + w, update by a reading z) on
//   * kalman1d_parametric: prob<double> in the Gaussian form (NORMAL1D, affine, multiply);
//   * kalman1d_sampled:    the same program with config().parametric = false, N = 1000;
//   * kalman1d_handwritten: the closed-form filter on two doubles.
// Run: build/bench/ces_bench_gaussian (one repetition each, the state carried across iterations).
#include <ces/ces.hpp>

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

constexpr double a = 0.95, q = 0.04, r = 0.25;

double reading(std::size_t k) {
  return std::sin(0.1 * double(k)) + 0.3 * std::cos(1.7 * double(k));
}

void kalman_program(benchmark::State& state, bool parametric) {
  ces::config().samples = 1000;
  ces::config().parametric = parametric;
  ces::seed(1);
  ces::prob<double> x = ces::NORMAL1D(0.0, 1.0);
  std::size_t k = 0;
  for (auto _ : state) {
    x = a * x + ces::NORMAL1D(0.0, q);
    x = ces::multiply(x, ces::NORMAL1D(reading(k++), r));
    benchmark::DoNotOptimize(ces::mean(x));
  }
  ces::config().parametric = true;
  state.counters["form_gaussian"] = ces::is_gaussian(x) ? 1 : 0;
}

void kalman1d_parametric(benchmark::State& state) {
  kalman_program(state, true);
}
void kalman1d_sampled(benchmark::State& state) {
  kalman_program(state, false);
}

void kalman1d_handwritten(benchmark::State& state) {
  double m = 0.0, P = 1.0;
  std::size_t k = 0;
  for (auto _ : state) {
    const double z = reading(k++);
    const double mp = a * m, Pp = a * a * P + q;
    const double K = Pp / (Pp + r);
    m = mp + K * (z - mp);
    P = (1.0 - K) * Pp;
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(P);
  }
}

} // namespace

BENCHMARK(kalman1d_parametric);
BENCHMARK(kalman1d_sampled);
BENCHMARK(kalman1d_handwritten);
BENCHMARK_MAIN();
