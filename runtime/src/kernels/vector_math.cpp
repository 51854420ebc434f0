// Elementwise math over spans (design in vector_math.hpp): the size checks and the broadcast of a
// one-value operand, over the kernel set in use (kernels.hpp).
#include <ces/error.hpp>
#include <ces/vector_math.hpp>

#include <fmt/format.h>

#include <algorithm>

#include "kernels.hpp"

namespace ces::detail {

bool apply_elementwise(elementwise f, std::span<const double> in, std::span<double> out) {
  if (in.size() != out.size())
    throw error(fmt::format("apply_elementwise: an input of {} values for an output of {}",
                            in.size(), out.size()));
  return kernels().unary(f, in.data(), out.data(), in.size());
}

bool any_nan(std::span<const double> v) {
  return kernels().any_nan(v.data(), v.size());
}

bool apply_elementwise(elementwise2 f, std::span<const double> a, std::span<const double> b,
                       std::span<double> out) {
  const std::size_t n = out.size();
  if ((a.size() != n && a.size() != 1) || (b.size() != n && b.size() != 1))
    throw error(fmt::format("apply_elementwise: inputs of {} and {} values for an output of {}",
                            a.size(), b.size(), n));
  (void)f; // atan2 is the only binary function so far
  const kernel_set& k = kernels();
  const bool a_one = a.size() == 1 && n != 1, b_one = b.size() == 1 && n != 1;
  if (!a_one && !b_one) return k.atan2(a.data(), b.data(), out.data(), n);
  // A broadcast operand is copied into tiles of up to `tile` values.
  constexpr std::size_t tile = 256;
  double ta[tile], tb[tile];
  if (a_one) std::fill(ta, ta + tile, a[0]);
  if (b_one) std::fill(tb, tb + tile, b[0]);
  bool nan = false;
  for (std::size_t i = 0; i < n; i += tile) {
    const std::size_t m = std::min(tile, n - i);
    nan |= k.atan2(a_one ? ta : a.data() + i, b_one ? tb : b.data() + i, out.data() + i, m);
  }
  return nan;
}

} // namespace ces::detail
