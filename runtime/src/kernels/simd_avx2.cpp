// The AVX2 + FMA kernels of the draws and the elementwise math (the invariant is kernels.hpp's).
// This file is compiled with -mavx2 -mfma -ffp-contract=off and holds nothing but these loops: no
// inline function of a shared header is instantiated here, so no AVX2 code can stand in for
// another file's copy of it.
#include "kernels.hpp"

#include <immintrin.h>
#include <sleef.h>

namespace ces::detail {
namespace {

constexpr std::size_t width = 4;

// The padding of a partial vector: a value every function maps to a finite number.
constexpr double pad = 1.0;

void box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                double sd) {
  const __m256d minus_two = _mm256_set1_pd(-2.0), two = _mm256_set1_pd(2.0);
  const __m256d m = _mm256_set1_pd(mean), s = _mm256_set1_pd(sd);
  const auto group = [&](const double* a, const double* b, double* o) {
    const __m256d log_u1 = Sleef_finz_logd4_u10avx2(_mm256_loadu_pd(a));
    const __m256d r = _mm256_mul_pd(s, _mm256_sqrt_pd(_mm256_mul_pd(minus_two, log_u1)));
    // sincospi(2 u2) is sincos(2 pi u2) without rounding 2 pi u2 first.
    const Sleef___m256d_2 sc =
        Sleef_finz_sincospid4_u05avx2(_mm256_mul_pd(two, _mm256_loadu_pd(b)));
    const __m256d zc = _mm256_fmadd_pd(r, sc.y, m), zs = _mm256_fmadd_pd(r, sc.x, m);
    // (c0 s0 c2 s2), (c1 s1 c3 s3) -> (c0 s0 c1 s1), (c2 s2 c3 s3)
    const __m256d even = _mm256_unpacklo_pd(zc, zs), odd = _mm256_unpackhi_pd(zc, zs);
    _mm256_storeu_pd(o, _mm256_permute2f128_pd(even, odd, 0x20));
    _mm256_storeu_pd(o + 4, _mm256_permute2f128_pd(even, odd, 0x31));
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
  const __m256d minus_rate = _mm256_set1_pd(-rate);
  const auto group = [&](const double* a, double* o) {
    _mm256_storeu_pd(o, _mm256_div_pd(Sleef_finz_logd4_u10avx2(_mm256_loadu_pd(a)), minus_rate));
  };
  std::size_t i = 0;
  for (; i + width <= n; i += width) group(u + i, out + i);
  if (i == n) return;
  double a[width], o[width];
  for (std::size_t j = 0; j < width; ++j) a[j] = i + j < n ? u[i + j] : 0.5;
  group(a, o);
  for (std::size_t j = 0; i + j < n; ++j) out[i + j] = o[j];
}

// Stores f(in) (f(a, b) when F is binary) for n values and returns whether one is NaN (the NaN
// test rides on the loop that has the values in registers).
template <auto F, bool Binary = false>
bool apply(const double* in, const double* in2, double* out, std::size_t n) {
  const auto value = [](const double* a, [[maybe_unused]] const double* b) {
    if constexpr (Binary)
      return F(_mm256_loadu_pd(a), _mm256_loadu_pd(b));
    else
      return F(_mm256_loadu_pd(a));
  };
  __m256d nan = _mm256_setzero_pd();
  std::size_t i = 0;
  for (; i + width <= n; i += width) {
    const __m256d v = value(in + i, Binary ? in2 + i : nullptr);
    nan = _mm256_or_pd(nan, _mm256_cmp_pd(v, v, _CMP_UNORD_Q));
    _mm256_storeu_pd(out + i, v);
  }
  bool any = _mm256_movemask_pd(nan) != 0;
  if (i == n) return any;
  double a[width], b[width], o[width];
  for (std::size_t j = 0; j < width; ++j) {
    a[j] = i + j < n ? in[i + j] : pad;
    b[j] = Binary && i + j < n ? in2[i + j] : pad;
  }
  _mm256_storeu_pd(o, value(a, b));
  for (std::size_t j = 0; i + j < n; ++j) any |= (out[i + j] = o[j]) != o[j];
  return any;
}

__m256d hardware_sqrt(__m256d v) {
  return _mm256_sqrt_pd(v);
}

bool unary(elementwise f, const double* in, double* out, std::size_t n) {
  switch (f) {
  case elementwise::sin:
    return apply<Sleef_finz_sind4_u10avx2>(in, nullptr, out, n);
  case elementwise::cos:
    return apply<Sleef_finz_cosd4_u10avx2>(in, nullptr, out, n);
  case elementwise::tan:
    return apply<Sleef_finz_tand4_u10avx2>(in, nullptr, out, n);
  case elementwise::asin:
    return apply<Sleef_finz_asind4_u10avx2>(in, nullptr, out, n);
  case elementwise::acos:
    return apply<Sleef_finz_acosd4_u10avx2>(in, nullptr, out, n);
  case elementwise::atan:
    return apply<Sleef_finz_atand4_u10avx2>(in, nullptr, out, n);
  case elementwise::exp:
    return apply<Sleef_finz_expd4_u10avx2>(in, nullptr, out, n);
  case elementwise::log:
    return apply<Sleef_finz_logd4_u10avx2>(in, nullptr, out, n);
  case elementwise::log10:
    return apply<Sleef_finz_log10d4_u10avx2>(in, nullptr, out, n);
  case elementwise::sqrt:
    return apply<hardware_sqrt>(in, nullptr, out, n);
  }
  return false;
}

bool atan2(const double* y, const double* x, double* out, std::size_t n) {
  return apply<Sleef_finz_atan2d4_u10avx2, true>(y, x, out, n);
}

bool any_nan(const double* v, std::size_t n) {
  // Two accumulators: the loop is bound by the loads, not by the OR's latency.
  __m256d a = _mm256_setzero_pd(), b = _mm256_setzero_pd();
  std::size_t i = 0;
  for (; i + 2 * width <= n; i += 2 * width) {
    const __m256d x = _mm256_loadu_pd(v + i), y = _mm256_loadu_pd(v + i + width);
    a = _mm256_or_pd(a, _mm256_cmp_pd(x, x, _CMP_UNORD_Q));
    b = _mm256_or_pd(b, _mm256_cmp_pd(y, y, _CMP_UNORD_Q));
  }
  bool any = _mm256_movemask_pd(_mm256_or_pd(a, b)) != 0;
  for (; i < n; ++i) any |= v[i] != v[i];
  return any;
}

} // namespace

const kernel_set& avx2_kernels() {
  static constexpr kernel_set set{isa::avx2, box_muller, exponential, unary, atan2, any_nan};
  return set;
}

} // namespace ces::detail
