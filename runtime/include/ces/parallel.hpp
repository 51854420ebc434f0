// Both cores for the sample loops of type-I operations, with results that do not depend on the
// thread count.
//
// Design: all randomness comes from the one engine, drawn in program order (config.hpp); nothing
// here draws. parallel_for(n, f) cuts [0, n) into contiguous chunks, one per thread, and runs
// f(begin, end) on each. A loop that computes every element from its own inputs alone (z[k] =
// f(x[k], y[j(k)])) performs the same operations on each element whatever the chunking, so its
// results are bit-identical for 1, 2 or any number of threads; sums and other reductions are not
// split (their rounding would follow the chunking). Loops below min_parallel_items run on the
// calling thread: at the default N = 1000 handing work to another thread costs more than the
// loop. The workers are a small pool started on first use; a call from a worker, or while the
// pool is busy with another call, runs inline.
#pragma once

#include <cstddef>
#include <type_traits>

namespace ces {

// Threads the sample loops may use: CES_THREADS in the environment (a whole number >= 1; 1 means
// no extra threads), else the hardware's cores. A malformed CES_THREADS throws ces::error.
std::size_t threads();
// Change it for the rest of the process; 0 returns to the default above.
void set_threads(std::size_t n);

namespace detail {

// Loops shorter than this are not split.
inline constexpr std::size_t min_parallel_items = std::size_t{1} << 15;

// Runs chunk(ctx, begin, end) over [0, n) in `threads()` contiguous chunks (fewer when n is
// small), the first on the calling thread, and returns when all are done. An exception thrown
// by a chunk is rethrown here (the one of the lowest chunk, as a sequential loop would have
// thrown it first).
void run_chunks(std::size_t n, void (*chunk)(void*, std::size_t, std::size_t), void* ctx);

template <class F>
void parallel_for(std::size_t n, F&& f) {
  if (n < min_parallel_items || threads() <= 1) {
    f(std::size_t{0}, n);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  run_chunks(
      n, [](void* c, std::size_t b, std::size_t e) { (*static_cast<Fn*>(c))(b, e); },
      const_cast<void*>(static_cast<const void*>(&f)));
}

} // namespace detail
} // namespace ces
