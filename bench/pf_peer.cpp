// The particle-filter peer: one localisation update (motion with noise, the likelihood, resampling
// when the effective sample size drops below N/2) in CES beside the same update with Orocos BFL's
// BootstrapFilter, at N = 10^3, 10^4, 10^5. Pairs <case>_ces / <case>_peer (scripts/
// bench-ratios.py prints ces/peer); the models are in pf_filters.hpp, and
// tests/peer/pf_agreement.cpp checks that both reach the same posterior.
//
// Each timed iteration is one update on the next step of a fixed scenario; every `steps`
// iterations the filter restarts from its prior (untimed), so every N runs the same stretch of
// the same trajectory and the state never drifts out of the measurements' reach.
#include "pf_filters.hpp"

#include <benchmark/benchmark.h>

#include <cstddef>
#include <memory>

namespace {

constexpr std::size_t steps = 200;
constexpr std::uint64_t scenario_seed = 7;

template <class Filter, class Scenario>
void run_updates(benchmark::State& state, const Scenario& scenario) {
  const std::size_t n = std::size_t(state.range(0));
  std::unique_ptr<Filter> filter;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k % steps == 0) {
      state.PauseTiming();
      filter = std::make_unique<Filter>(scenario, n);
      state.ResumeTiming();
    }
    filter->update(scenario.z[k % steps]);
    ++k;
  }
  state.SetComplexityN(state.range(0));
}

void pf1d_ces(benchmark::State& state) {
  ces::seed(1);
  const auto scenario = ces::pf::make_scenario1d(steps, scenario_seed);
  run_updates<ces::pf::ces_filter1d>(state, scenario);
}
void pf1d_peer(benchmark::State& state) {
  const auto scenario = ces::pf::make_scenario1d(steps, scenario_seed);
  run_updates<ces::pf::bfl_filter1d>(state, scenario);
}
void pf2d_ces(benchmark::State& state) {
  ces::seed(1);
  const auto scenario = ces::pf::make_scenario2d(steps, scenario_seed);
  run_updates<ces::pf::ces_filter2d>(state, scenario);
}
void pf2d_peer(benchmark::State& state) {
  const auto scenario = ces::pf::make_scenario2d(steps, scenario_seed);
  run_updates<ces::pf::bfl_filter2d>(state, scenario);
}

} // namespace

BENCHMARK(pf1d_ces)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(pf1d_peer)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(pf2d_ces)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(pf2d_peer)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
