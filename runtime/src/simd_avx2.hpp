// Private: the AVX2 + FMA kernels (simd_avx2.cpp, the only file compiled with -mavx2 -mfma). They
// run only after vector_math_available() said the CPU has both. Every count is a multiple of 4.
#pragma once

#include <cstddef>

namespace ces::detail::avx2 {

#if defined(__x86_64__)

// The Box-Muller pairs, scaled: out[2i] = mean + sd r cos(2 pi u2[i]), out[2i + 1] = mean +
// sd r sin(2 pi u2[i]), r = sqrt(-2 log(u1[i])).
void box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                double sd);
// out[i] = -log(u[i]) / rate.
void exponential(const double* u, double* out, std::size_t n, double rate);
// out[i] = f(in[i]), f an ces::detail::elementwise value; returns whether a result is NaN.
bool unary(int f, const double* in, double* out, std::size_t n);
// out[i] = atan2(y[i], x[i]); returns whether a result is NaN.
bool atan2(const double* y, const double* x, double* out, std::size_t n);
#else
// Other CPUs take the scalar path (vector_math_available() is false): these are never called.
inline void box_muller(const double*, const double*, double*, std::size_t, double, double) {}
inline void exponential(const double*, double*, std::size_t, double) {}
inline bool unary(int, const double*, double*, std::size_t) {
  return false;
}
inline bool atan2(const double*, const double*, double*, std::size_t) {
  return false;
}
#endif

} // namespace ces::detail::avx2
