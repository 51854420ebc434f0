// The AVX-512F kernels of the draws and the elementwise math (the invariant is kernels.hpp's):
// the AVX2 kernels (simd_avx2.cpp) eight doubles at a time, on SLEEF's deterministic AVX-512F
// functions, so that they give the AVX2 kernels' bits. This file is compiled with -mavx512f
// -ffp-contract=off and holds nothing but these loops (no shared inline function is instantiated
// here); it runs only after the CPU check.
#include "kernels.hpp"

#include <immintrin.h>
#include <sleef.h>

namespace ces::detail {
namespace {

constexpr std::size_t width = 8;

// The padding of a partial vector: a value every function maps to a finite number.
constexpr double pad = 1.0;

// sqrt of all eight lanes. The masked form (every lane selected) is _mm512_sqrt_pd's instruction
// without its _mm512_undefined_pd() pass-through, on which GCC 12 warns falsely
// (-Wmaybe-uninitialized, GCC bug 105593).
__m512d sqrt8(__m512d v) {
  return _mm512_maskz_sqrt_pd(0xff, v);
}

void box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                double sd) {
  const __m512d minus_two = _mm512_set1_pd(-2.0), two = _mm512_set1_pd(2.0);
  const __m512d m = _mm512_set1_pd(mean), s = _mm512_set1_pd(sd);
  // (c0 .. c7), (s0 .. s7) -> (c0 s0 c1 s1 c2 s2 c3 s3), (c4 s4 .. c7 s7): index j < 8 picks
  // c_j, 8 + j picks s_j.
  const __m512i low = _mm512_set_epi64(11, 3, 10, 2, 9, 1, 8, 0);
  const __m512i high = _mm512_set_epi64(15, 7, 14, 6, 13, 5, 12, 4);
  const auto group = [&](const double* a, const double* b, double* o) {
    const __m512d log_u1 = Sleef_finz_logd8_u10avx512f(_mm512_loadu_pd(a));
    const __m512d r = _mm512_mul_pd(s, sqrt8(_mm512_mul_pd(minus_two, log_u1)));
    // sincospi(2 u2) is sincos(2 pi u2) without rounding 2 pi u2 first.
    const Sleef___m512d_2 sc =
        Sleef_finz_sincospid8_u05avx512f(_mm512_mul_pd(two, _mm512_loadu_pd(b)));
    const __m512d zc = _mm512_fmadd_pd(r, sc.y, m), zs = _mm512_fmadd_pd(r, sc.x, m);
    _mm512_storeu_pd(o, _mm512_permutex2var_pd(zc, low, zs));
    _mm512_storeu_pd(o + 8, _mm512_permutex2var_pd(zc, high, zs));
  };
  std::size_t i = 0;
  for (; i + width <= n; i += width) group(u1 + i, u2 + i, out + 2 * i);
  if (i == n) return;
  double a[width], b[width], o[2 * width];
  for (std::size_t j = 0; j < width; ++j) {
    a[j] = i + j < n ? u1[i + j] : 0.5;
    b[j] = i + j < n ? u2[i + j] : 0.5;
  }
  group(a, b, o);
  for (std::size_t j = 0; j < 2 * (n - i); ++j) out[2 * i + j] = o[j];
}

void exponential(const double* u, double* out, std::size_t n, double rate) {
  const __m512d minus_rate = _mm512_set1_pd(-rate);
  const auto group = [&](const double* a, double* o) {
    _mm512_storeu_pd(o, _mm512_div_pd(Sleef_finz_logd8_u10avx512f(_mm512_loadu_pd(a)), minus_rate));
  };
  std::size_t i = 0;
  for (; i + width <= n; i += width) group(u + i, out + i);
  if (i == n) return;
  double a[width], o[width];
  for (std::size_t j = 0; j < width; ++j) a[j] = i + j < n ? u[i + j] : 0.5;
  group(a, o);
  for (std::size_t j = 0; i + j < n; ++j) out[i + j] = o[j];
}

// Stores f(in) (f(a, b) when F is binary) for n values and returns whether one is NaN.
template <auto F, bool Binary = false>
bool apply(const double* in, const double* in2, double* out, std::size_t n) {
  const auto value = [](const double* a, [[maybe_unused]] const double* b) {
    if constexpr (Binary)
      return F(_mm512_loadu_pd(a), _mm512_loadu_pd(b));
    else
      return F(_mm512_loadu_pd(a));
  };
  __mmask8 nan = 0;
  std::size_t i = 0;
  for (; i + width <= n; i += width) {
    const __m512d v = value(in + i, Binary ? in2 + i : nullptr);
    nan |= _mm512_cmp_pd_mask(v, v, _CMP_UNORD_Q);
    _mm512_storeu_pd(out + i, v);
  }
  bool any = nan != 0;
  if (i == n) return any;
  double a[width], b[width], o[width];
  for (std::size_t j = 0; j < width; ++j) {
    a[j] = i + j < n ? in[i + j] : pad;
    b[j] = Binary && i + j < n ? in2[i + j] : pad;
  }
  _mm512_storeu_pd(o, value(a, b));
  for (std::size_t j = 0; i + j < n; ++j) any |= (out[i + j] = o[j]) != o[j];
  return any;
}

__m512d hardware_sqrt(__m512d v) {
  return sqrt8(v);
}

bool unary(elementwise f, const double* in, double* out, std::size_t n) {
  switch (f) {
  case elementwise::sin:
    return apply<Sleef_finz_sind8_u10avx512f>(in, nullptr, out, n);
  case elementwise::cos:
    return apply<Sleef_finz_cosd8_u10avx512f>(in, nullptr, out, n);
  case elementwise::tan:
    return apply<Sleef_finz_tand8_u10avx512f>(in, nullptr, out, n);
  case elementwise::asin:
    return apply<Sleef_finz_asind8_u10avx512f>(in, nullptr, out, n);
  case elementwise::acos:
    return apply<Sleef_finz_acosd8_u10avx512f>(in, nullptr, out, n);
  case elementwise::atan:
    return apply<Sleef_finz_atand8_u10avx512f>(in, nullptr, out, n);
  case elementwise::exp:
    return apply<Sleef_finz_expd8_u10avx512f>(in, nullptr, out, n);
  case elementwise::log:
    return apply<Sleef_finz_logd8_u10avx512f>(in, nullptr, out, n);
  case elementwise::log10:
    return apply<Sleef_finz_log10d8_u10avx512f>(in, nullptr, out, n);
  case elementwise::sqrt:
    return apply<hardware_sqrt>(in, nullptr, out, n);
  }
  return false;
}

bool atan2(const double* y, const double* x, double* out, std::size_t n) {
  return apply<Sleef_finz_atan2d8_u10avx512f, true>(y, x, out, n);
}

bool any_nan(const double* v, std::size_t n) {
  __mmask8 a = 0, b = 0;
  std::size_t i = 0;
  for (; i + 2 * width <= n; i += 2 * width) {
    const __m512d x = _mm512_loadu_pd(v + i), y = _mm512_loadu_pd(v + i + width);
    a |= _mm512_cmp_pd_mask(x, x, _CMP_UNORD_Q);
    b |= _mm512_cmp_pd_mask(y, y, _CMP_UNORD_Q);
  }
  bool any = (a | b) != 0;
  for (; i < n; ++i) any |= v[i] != v[i];
  return any;
}

} // namespace

const kernel_set& avx512_kernels() {
  static constexpr kernel_set set{isa::avx512, box_muller, exponential, unary, atan2, any_nan};
  return set;
}

} // namespace ces::detail
