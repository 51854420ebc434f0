// Runtime configuration and the one random engine.
//
// Design: all randomness in a CES program comes from a single engine, seeded by ces::seed(n),
// the CES_SEED environment variable, or (in compiled CES programs) --seed. Every operation draws
// from it in program order, so the same seed and the same program give bit-identical results.
// Without a seed the engine starts from a fixed default (1): runs are reproducible by default,
// which is what debugging a probabilistic robot program needs. The engine is counter-based
// (runtime/src/kernels/random.hpp): the bulk draws of a distribution's N samples are computed on
// several threads with the same bits as on one.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ces {

struct runtime_config {
  // Samples N of a sampled distribution, and the number of evaluations of a sampled problock.
  // Default 1000; CES_SAMPLES in the environment overrides the default at start-up.
  std::size_t samples = 1000;
  // An exact result is kept exact while its support has at most this many atoms.
  // 0 means "the same as samples" (the spec's default).
  std::size_t exact_limit = 0;
  // A sampled value is resampled after a Bayes update when its effective sample size falls
  // below this share of its sample count.
  double resample_ess = 0.5;
  // multiply(): below this share of effective samples the plain reweighting counts as
  // collapsed and the robust fallback (see multiply.hpp) takes over.
  double multiply_min_ess = 0.1;
  // Approximators of the shipped kinds created while this is on see their inputs standardised
  // by statistics learnt in training mode (docs/learning.md, "Input standardisation"). Gradient
  // checks against finite differences turn it off: they test the gradient at fixed inputs.
  bool standardize_inputs = true;
  // The step size an approximator starts with (Adam's rate; `name.learning_rate(r)` changes one
  // net). Adam's usual 1e-3: at 1e-2 the mail robot's 300-pixel gesture nets overshoot and forget
  // (docs/learning.md, "Optimiser"). CES_LEARNING_RATE in the environment sets it at start-up.
  double learning_rate = 1e-3;

  std::size_t effective_exact_limit() const { return exact_limit ? exact_limit : samples; }
};

// The process-wide configuration. The first call reads CES_SAMPLES and CES_SEED; a malformed
// value throws ces::error naming the variable and its value.
runtime_config& config();

// Restart the random engine from seed s (at the start of its stream).
void seed(std::uint64_t s);
// The seed the engine was last started from.
std::uint64_t current_seed();

// Training mode (spec §5): .train() updates the approximators and a robot may be guided. Set by
// the program wrapper's --train (ces/program.hpp) or by set_training(); off by default.
bool training();
void set_training(bool on);

namespace detail {
// Validated sample count (throws ces::error when config().samples is 0 or too large).
std::size_t sample_count();
// A uniform double in [0, 1).
double uniform01();
// A uniform integer in [0, n).
std::uint64_t uniform_index(std::uint64_t n);
// A standard normal draw.
double standard_normal();
} // namespace detail

} // namespace ces
