// The scalar kernels of the draws and the elementwise math (the invariant is kernels.hpp's): the
// vector kernels one element at a time, on SLEEF's deterministic scalar FMA functions
// (Sleef_finz_cosd1_u10purecfma, ...), which give the bits of the AVX2 and AVX-512 ones. The
// path of CES_ISA=scalar, and of x86-64 CPUs with FMA but without AVX2. SLEEF's purecfma build
// itself uses VEX-encoded FMA instructions, so this file too is compiled with -mfma (and
// -ffp-contract=off: every multiply and add rounds as in the vector kernels) and runs only after
// the CPU check; it instantiates no shared inline function.
#include "kernels.hpp"

#include <cmath>
// sleef.h declares the purecfma functions only under FP_FAST_FMA, which glibc's <math.h> defines
// from GCC's __FP_FAST_FMA; Clang 14 does not define that macro although -mfma gives it FMA.
#if defined(__FMA__) && !defined(FP_FAST_FMA)
#define FP_FAST_FMA 1
#endif
#include <sleef.h>

namespace ces::detail {
namespace {

void box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                double sd) {
  for (std::size_t i = 0; i < n; ++i) {
    const double r = sd * std::sqrt(-2.0 * Sleef_finz_logd1_u10purecfma(u1[i]));
    const Sleef_double_2 sc = Sleef_finz_sincospid1_u05purecfma(2.0 * u2[i]);
    out[2 * i] = std::fma(r, sc.y, mean);
    out[2 * i + 1] = std::fma(r, sc.x, mean);
  }
}

void exponential(const double* u, double* out, std::size_t n, double rate) {
  const double minus_rate = -rate;
  for (std::size_t i = 0; i < n; ++i) out[i] = Sleef_finz_logd1_u10purecfma(u[i]) / minus_rate;
}

template <auto F>
bool apply(const double* in, double* out, std::size_t n) {
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = F(in[i]);
    nan |= v != v;
    out[i] = v;
  }
  return nan;
}

double hardware_sqrt(double v) {
  return std::sqrt(v);
}

bool unary(elementwise f, const double* in, double* out, std::size_t n) {
  switch (f) {
  case elementwise::sin:
    return apply<Sleef_finz_sind1_u10purecfma>(in, out, n);
  case elementwise::cos:
    return apply<Sleef_finz_cosd1_u10purecfma>(in, out, n);
  case elementwise::tan:
    return apply<Sleef_finz_tand1_u10purecfma>(in, out, n);
  case elementwise::asin:
    return apply<Sleef_finz_asind1_u10purecfma>(in, out, n);
  case elementwise::acos:
    return apply<Sleef_finz_acosd1_u10purecfma>(in, out, n);
  case elementwise::atan:
    return apply<Sleef_finz_atand1_u10purecfma>(in, out, n);
  case elementwise::exp:
    return apply<Sleef_finz_expd1_u10purecfma>(in, out, n);
  case elementwise::log:
    return apply<Sleef_finz_logd1_u10purecfma>(in, out, n);
  case elementwise::log10:
    return apply<Sleef_finz_log10d1_u10purecfma>(in, out, n);
  case elementwise::sqrt:
    return apply<hardware_sqrt>(in, out, n);
  }
  return false;
}

bool atan2(const double* y, const double* x, double* out, std::size_t n) {
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = Sleef_finz_atan2d1_u10purecfma(y[i], x[i]);
    nan |= v != v;
    out[i] = v;
  }
  return nan;
}

bool any_nan(const double* v, std::size_t n) {
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) any |= v[i] != v[i];
  return any;
}

} // namespace

const kernel_set& scalar_kernels() {
  static constexpr kernel_set set{isa::scalar, box_muller, exponential, unary, atan2, any_nan};
  return set;
}

} // namespace ces::detail
