// Elementwise math over spans (design in vector_math.hpp): the CPU check, the scalar path, and
// the padding of a partial group of four so that every element goes through the same code.
#include <ces/error.hpp>
#include <ces/vector_math.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "simd_avx2.hpp"

namespace ces::detail {
namespace {

double scalar(elementwise f, double v) {
  switch (f) {
  case elementwise::sin:
    return std::sin(v);
  case elementwise::cos:
    return std::cos(v);
  case elementwise::tan:
    return std::tan(v);
  case elementwise::asin:
    return std::asin(v);
  case elementwise::acos:
    return std::acos(v);
  case elementwise::atan:
    return std::atan(v);
  case elementwise::exp:
    return std::exp(v);
  case elementwise::log:
    return std::log(v);
  case elementwise::log10:
    return std::log10(v);
  case elementwise::sqrt:
    return std::sqrt(v);
  }
  return v;
}

void check_sizes(std::size_t in, std::size_t out) {
  if (in != out)
    throw error(
        fmt::format("apply_elementwise: an input of {} values for an output of {}", in, out));
}

} // namespace

bool vector_math_available() {
#if defined(__x86_64__)
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
#else
  return false;
#endif
}

bool apply_elementwise(elementwise f, std::span<const double> in, std::span<double> out) {
  check_sizes(in.size(), out.size());
  const std::size_t n = in.size();
  if (!vector_math_available()) {
    bool nan = false;
    for (std::size_t k = 0; k < n; ++k) nan |= std::isnan(out[k] = scalar(f, in[k]));
    return nan;
  }
  const std::size_t whole = n / 4 * 4;
  bool nan = avx2::unary(static_cast<int>(f), in.data(), out.data(), whole);
  if (whole == n) return nan;
  double tail_in[4] = {1.0, 1.0, 1.0, 1.0}, tail_out[4];
  std::copy(in.begin() + static_cast<std::ptrdiff_t>(whole), in.end(), tail_in);
  avx2::unary(static_cast<int>(f), tail_in, tail_out, 4);
  for (std::size_t i = 0; whole + i < n; ++i) nan |= std::isnan(out[whole + i] = tail_out[i]);
  return nan;
}

bool apply_elementwise(elementwise2 f, std::span<const double> a, std::span<const double> b,
                       std::span<double> out) {
  const std::size_t n = out.size();
  if ((a.size() != n && a.size() != 1) || (b.size() != n && b.size() != 1))
    throw error(fmt::format("apply_elementwise: inputs of {} and {} values for an output of {}",
                            a.size(), b.size(), n));
  (void)f; // atan2 is the only binary function so far
  const bool a_one = a.size() == 1 && n != 1, b_one = b.size() == 1 && n != 1;
  bool nan = false;
  if (!vector_math_available()) {
    for (std::size_t k = 0; k < n; ++k)
      nan |= std::isnan(out[k] = std::atan2(a[a_one ? 0 : k], b[b_one ? 0 : k]));
    return nan;
  }
  // Groups of up to `tile` values; a broadcast operand is copied into a tile, and a partial group
  // of four is padded.
  constexpr std::size_t tile = 256;
  double ta[tile], tb[tile], to[tile];
  for (std::size_t k = 0; k < n; k += tile) {
    const std::size_t m = std::min(tile, n - k), padded = (m + 3) / 4 * 4;
    const double* pa = a.data() + k;
    const double* pb = b.data() + k;
    if (a_one || padded != m) {
      for (std::size_t i = 0; i < padded; ++i) ta[i] = i < m ? a[a_one ? 0 : k + i] : 1.0;
      pa = ta;
    }
    if (b_one || padded != m) {
      for (std::size_t i = 0; i < padded; ++i) tb[i] = i < m ? b[b_one ? 0 : k + i] : 1.0;
      pb = tb;
    }
    if (padded == m) {
      nan |= avx2::atan2(pa, pb, out.data() + k, m);
    } else {
      nan |= avx2::atan2(pa, pb, to, padded);
      std::copy(to, to + m, out.begin() + static_cast<std::ptrdiff_t>(k));
    }
  }
  return nan;
}

} // namespace ces::detail
