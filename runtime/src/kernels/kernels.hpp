// Private: the kernels of the bulk draws' transforms and of the elementwise math, one set per
// instruction-set path (ces::detail::isa, vector_math.hpp), chosen once by kernels.cpp.
//
// Invariant of every set: element i of an output is a function of element i of the inputs alone
// (and of the scalar parameters), computed by the same sequence of correctly rounded IEEE
// operations and deterministic SLEEF functions (Sleef_finz_*) whatever the set, the vector
// width, the count n or the element's position; so the scalar, AVX2 and AVX-512 sets give the
// same bits and chunking an array among threads changes nothing. The libm set is the exception:
// the fallback of CPUs without FMA, on glibc's functions. No kernel reduces values (sums) across
// elements; any_nan only tests them. Each kernel takes any n (a partial vector is padded inside the
// kernel).
//
// The vector sets live in files of their own compiled for their instruction set (simd_avx2.cpp:
// -mavx2 -mfma; simd_avx512.cpp: -mavx512f), with -ffp-contract=off so that the compiler never
// fuses a multiply and an add that the other sets round separately; nothing else is compiled
// for those instruction sets, and they are called only after the CPU check.
#pragma once

#include <ces/vector_math.hpp>

#include <cstddef>

namespace ces::detail {

struct kernel_set {
  isa path;
  // The Box-Muller pairs, scaled: out[2i] = fma(r, cospi(2 u2[i]), mean), out[2i + 1] =
  // fma(r, sinpi(2 u2[i]), mean), r = sd * sqrt(-2 log(u1[i])); out holds 2n values.
  void (*box_muller)(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                     double sd);
  // out[i] = log(u[i]) / -rate.
  void (*exponential)(const double* u, double* out, std::size_t n, double rate);
  // out[i] = f(in[i]); returns whether a result is NaN.
  bool (*unary)(elementwise f, const double* in, double* out, std::size_t n);
  // out[i] = atan2(y[i], x[i]); returns whether a result is NaN.
  bool (*atan2)(const double* y, const double* x, double* out, std::size_t n);
  // Whether some v[i] is NaN (a test, not a reduction of values: the same answer on every set).
  bool (*any_nan)(const double* v, std::size_t n);
};

// The set in use (active_isa()).
const kernel_set& kernels();

// Each path's set; the vector and SLEEF-scalar ones exist on x86-64 only.
const kernel_set& libm_kernels();
#if defined(__x86_64__)
const kernel_set& scalar_kernels();
const kernel_set& avx2_kernels();
const kernel_set& avx512_kernels();
#endif

} // namespace ces::detail
