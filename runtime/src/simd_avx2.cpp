// The AVX2 + FMA kernels of the draws and the elementwise math (see simd_avx2.hpp). This file is
// compiled with -mavx2 -mfma and holds nothing but these loops: no inline function of a shared
// header is instantiated here, so no AVX2 code can stand in for another file's copy of it.
#include "simd_avx2.hpp"

#include <ces/vector_math.hpp>

#include <immintrin.h>
#include <sleef.h>

namespace ces::detail::avx2 {

void box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                double sd) {
  const __m256d minus_two = _mm256_set1_pd(-2.0), two = _mm256_set1_pd(2.0);
  const __m256d m = _mm256_set1_pd(mean), s = _mm256_set1_pd(sd);
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d log_u1 = Sleef_logd4_u10avx2(_mm256_loadu_pd(u1 + i));
    const __m256d r = _mm256_mul_pd(s, _mm256_sqrt_pd(_mm256_mul_pd(minus_two, log_u1)));
    // sincospi(2 u2) is sincos(2 pi u2) without rounding 2 pi u2 first.
    const Sleef___m256d_2 sc =
        Sleef_sincospid4_u05avx2(_mm256_mul_pd(two, _mm256_loadu_pd(u2 + i)));
    const __m256d zc = _mm256_fmadd_pd(r, sc.y, m), zs = _mm256_fmadd_pd(r, sc.x, m);
    // (c0 s0 c2 s2), (c1 s1 c3 s3) -> (c0 s0 c1 s1), (c2 s2 c3 s3)
    const __m256d even = _mm256_unpacklo_pd(zc, zs), odd = _mm256_unpackhi_pd(zc, zs);
    _mm256_storeu_pd(out + 2 * i, _mm256_permute2f128_pd(even, odd, 0x20));
    _mm256_storeu_pd(out + 2 * i + 4, _mm256_permute2f128_pd(even, odd, 0x31));
  }
}

void exponential(const double* u, double* out, std::size_t n, double rate) {
  const __m256d minus_rate = _mm256_set1_pd(-rate);
  for (std::size_t i = 0; i < n; i += 4)
    _mm256_storeu_pd(out + i,
                     _mm256_div_pd(Sleef_logd4_u10avx2(_mm256_loadu_pd(u + i)), minus_rate));
}

namespace {
// Stores f(in) for n values and returns whether one is NaN (the NaN test rides on the loop that
// has the values in registers).
template <auto F>
bool apply(const double* in, double* out, std::size_t n) {
  __m256d nan = _mm256_setzero_pd();
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d v = F(_mm256_loadu_pd(in + i));
    nan = _mm256_or_pd(nan, _mm256_cmp_pd(v, v, _CMP_UNORD_Q));
    _mm256_storeu_pd(out + i, v);
  }
  return _mm256_movemask_pd(nan) != 0;
}
__m256d hardware_sqrt(__m256d v) {
  return _mm256_sqrt_pd(v);
}
} // namespace

bool unary(int f, const double* in, double* out, std::size_t n) {
  switch (static_cast<elementwise>(f)) {
  case elementwise::sin:
    return apply<Sleef_sind4_u10avx2>(in, out, n);
  case elementwise::cos:
    return apply<Sleef_cosd4_u10avx2>(in, out, n);
  case elementwise::tan:
    return apply<Sleef_tand4_u10avx2>(in, out, n);
  case elementwise::asin:
    return apply<Sleef_asind4_u10avx2>(in, out, n);
  case elementwise::acos:
    return apply<Sleef_acosd4_u10avx2>(in, out, n);
  case elementwise::atan:
    return apply<Sleef_atand4_u10avx2>(in, out, n);
  case elementwise::exp:
    return apply<Sleef_expd4_u10avx2>(in, out, n);
  case elementwise::log:
    return apply<Sleef_logd4_u10avx2>(in, out, n);
  case elementwise::log10:
    return apply<Sleef_log10d4_u10avx2>(in, out, n);
  case elementwise::sqrt:
    return apply<hardware_sqrt>(in, out, n);
  }
  return false;
}

bool atan2(const double* y, const double* x, double* out, std::size_t n) {
  __m256d nan = _mm256_setzero_pd();
  for (std::size_t i = 0; i < n; i += 4) {
    const __m256d v = Sleef_atan2d4_u10avx2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i));
    nan = _mm256_or_pd(nan, _mm256_cmp_pd(v, v, _CMP_UNORD_Q));
    _mm256_storeu_pd(out + i, v);
  }
  return _mm256_movemask_pd(nan) != 0;
}

} // namespace ces::detail::avx2
