// Bulk draws of the library distributions (declared in random.hpp): the words of the reserved
// blocks turned into uniform, normal and exponential values, in tiles that the kernel set in use
// (kernels.hpp: AVX-512, AVX2 or scalar, the same bits) transforms, on several threads for large n.
//
// Reproducibility: value k of a draw is computed from the words its index selects and by the same
// operations whatever the chunk it falls in and whatever the kernel set (kernels.hpp's
// invariant), so the result depends on neither the thread count nor the CPU's vector width.
// Box-Muller rather than a ziggurat: it has no rejection, so a value's words follow from its index,
// and it maps onto vector log and sincos.
#include <ces/parallel.hpp>

#include <algorithm>

#include "kernels/kernels.hpp"
#include "kernels/random.hpp"

namespace ces::detail {
namespace {

// Values per tile: small enough for the stack and the L1 cache.
constexpr std::size_t tile = 256;

// out[i] = word first_word + i of the stream s, for i < count.
void fill_words(const bulk_stream& s, std::uint64_t first_word, std::size_t count,
                std::uint64_t* out) {
  const std::uint64_t first_block = first_word / 4;
  const auto skip = static_cast<std::size_t>(first_word % 4);
  const std::size_t blocks = (skip + count + 3) / 4;
  if (skip == 0 && count % 4 == 0) {
    fill_blocks(s.key, s.first_block + first_block, blocks, out);
    return;
  }
  std::uint64_t words[4 * (2 * tile / 4 + 2)];
  fill_blocks(s.key, s.first_block + first_block, blocks, words);
  std::copy(words + skip, words + skip + count, out);
}

std::uint64_t blocks_for_words(std::uint64_t words) {
  return (words + 3) / 4;
}

} // namespace

void draw_uniform(double* out, std::size_t n, double a, double b) {
  const bulk_stream s = reserve_blocks(blocks_for_words(n));
  const double width = b - a;
  parallel_for(n, [&](std::size_t lo, std::size_t hi) {
    std::uint64_t w[tile];
    for (std::size_t k = lo; k < hi; k += tile) {
      const std::size_t m = std::min(tile, hi - k);
      fill_words(s, k, m, w);
      for (std::size_t i = 0; i < m; ++i) out[k + i] = a + width * to_unit_interval(w[i]);
    }
  });
}

void draw_normal(double* out, std::size_t n, double mean, double sd) {
  const std::size_t pairs = (n + 1) / 2;
  const kernel_set& k = kernels(); // first: a CES_ISA error leaves the stream where it was
  const bulk_stream s = reserve_blocks(blocks_for_words(2 * std::uint64_t{pairs}));
  parallel_for(n, [&](std::size_t lo, std::size_t hi) {
    std::uint64_t w[2 * tile];
    double u1[tile], u2[tile], z[2 * tile];
    const std::size_t last_pair = (hi + 1) / 2;
    for (std::size_t p = lo / 2; p < last_pair; p += tile) {
      const std::size_t m = std::min(tile, last_pair - p);
      fill_words(s, 2 * std::uint64_t{p}, 2 * m, w);
      for (std::size_t i = 0; i < m; ++i) {
        u1[i] = to_open_unit_interval(w[2 * i]);
        u2[i] = to_unit_interval(w[2 * i + 1]);
      }
      // Values 2p .. 2(p + m) - 1, of which those in [lo, hi) are this chunk's.
      const std::size_t first = 2 * p, end = first + 2 * m;
      const bool inside = first >= lo && end <= hi;
      k.box_muller(u1, u2, inside ? out + first : z, m, mean, sd);
      if (!inside)
        for (std::size_t j = std::max(first, lo); j < std::min(end, hi); ++j) out[j] = z[j - first];
    }
  });
}

void draw_exponential(double* out, std::size_t n, double rate) {
  const kernel_set& kern = kernels(); // first: a CES_ISA error leaves the stream where it was
  const bulk_stream s = reserve_blocks(blocks_for_words(n));
  parallel_for(n, [&](std::size_t lo, std::size_t hi) {
    std::uint64_t w[tile];
    double u[tile];
    for (std::size_t k = lo; k < hi; k += tile) {
      const std::size_t m = std::min(tile, hi - k);
      fill_words(s, k, m, w);
      for (std::size_t i = 0; i < m; ++i) u[i] = to_open_unit_interval(w[i]);
      kern.exponential(u, out + k, m, rate);
    }
  });
}

} // namespace ces::detail
