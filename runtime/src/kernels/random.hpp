// Private: the random engine behind every draw of the runtime (design in config.hpp and
// docs/runtime.md, "Random draws").
//
// The engine is a counter-based generator of Random123: block c of the stream is four 64-bit
// words computed from (key = seed, c) alone, by ARS-7 (AES rounds, one AES-NI instruction each) on
// x86-64 CPUs with AES-NI and by Philox4x64-10 elsewhere. The two give different streams: the same
// seed gives the same results on every machine of one kind, not across the kinds
// (docs/runtime.md, "Random draws"). The runtime keeps one position in that stream. Scalar draws
// (uniform01, uniform_index, standard_normal and the std:: distributions run on scalar_engine) read
// words one by one; a bulk draw of n values reserves the next blocks as a whole, and value k of it
// is a function of (seed, first block, k) only. So a bulk draw may be computed in chunks on any
// number of threads with bit-identical results, and everything stays deterministic in program
// order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include <Random123/philox.h>

#include "ars_aesni.hpp"

namespace ces::detail {

// Block `counter` of the stream under key `key`: four 64-bit words.
struct stream_block {
  std::uint64_t word[4];
};

// Whether the stream is ARS-7 on AES-NI (x86-64 CPUs with AES-NI) rather than Philox4x64-10.
inline bool engine_uses_aesni() {
#if defined(__x86_64__)
  // The CPU does not change while the process runs: asked once.
  static const bool yes = __builtin_cpu_supports("aes");
  return yes;
#else
  return false;
#endif
}

inline stream_block philox_block(std::uint64_t key, std::uint64_t counter) {
  const r123::Philox4x64::ctr_type c = {{counter, 0, 0, 0}};
  const r123::Philox4x64::key_type k = {{key, 0}};
  const r123::Philox4x64::ctr_type r = r123::Philox4x64()(c, k);
  return {{r[0], r[1], r[2], r[3]}};
}

// out[4i, 4i + 4) = block first + i, for i < count.
inline void fill_blocks(std::uint64_t key, std::uint64_t first, std::size_t count,
                        std::uint64_t* out) {
  if (engine_uses_aesni()) {
    aesni::blocks(key, first, count, out);
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    const stream_block b = philox_block(key, first + i);
    for (int j = 0; j < 4; ++j) out[4 * i + j] = b.word[j];
  }
}

inline stream_block block(std::uint64_t key, std::uint64_t counter) {
  stream_block b;
  fill_blocks(key, counter, 1, b.word);
  return b;
}

// The next 64-bit word of the stream, in program order (a UniformRandomBitGenerator, so that the
// std:: distributions of the library draw from the same stream).
struct scalar_engine {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type operator()();
};
scalar_engine& engine();

// Where a bulk draw's words come from: the key and its first block.
struct bulk_stream {
  std::uint64_t key = 0;
  std::uint64_t first_block = 0;
};
// Reserves `blocks` consecutive blocks of the stream for one bulk draw.
bulk_stream reserve_blocks(std::uint64_t blocks);

// A uniform double in [0, 1) from a word: its top 53 bits.
inline double to_unit_interval(std::uint64_t w) {
  return static_cast<double>(w >> 11) * 0x1.0p-53;
}
// A uniform double in (0, 1] from a word (a logarithm's argument).
inline double to_open_unit_interval(std::uint64_t w) {
  return static_cast<double>((w >> 11) + 1) * 0x1.0p-53;
}

// Bulk draws on the reserved blocks of one call, written to out[0, n). Large n is computed in
// chunks on several threads (parallel.hpp); the values do not depend on the thread count.
// a + (b - a) * u, u uniform in [0, 1), one word per value.
void draw_uniform(double* out, std::size_t n, double a, double b);
// mean + sd * z, z standard normal by the Box-Muller transform: value pair (2p, 2p + 1) comes from
// words 2(p mod 2) and 2(p mod 2) + 1 of block p / 2.
void draw_normal(double* out, std::size_t n, double mean, double sd);
// -log(u) / rate, u uniform in (0, 1], one word per value.
void draw_exponential(double* out, std::size_t n, double rate);

} // namespace ces::detail
