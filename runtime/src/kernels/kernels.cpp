// The choice of the kernel set (kernels.hpp) and the libm set, the fallback of CPUs without FMA
// and of other architectures. The choice is made once, at the first draw or elementwise call:
// CES_ISA when set (docs/runtime.md, "What is reproducible where"), else the widest set the CPU
// runs. The scalar, AVX2 and AVX-512 sets give the same bits, so the choice changes speed only.
#include <ces/error.hpp>

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "kernels.hpp"

namespace ces::detail {
namespace {

// ---- the libm set: glibc's functions, the transforms as they were before the SLEEF paths ----
void libm_box_muller(const double* u1, const double* u2, double* out, std::size_t n, double mean,
                     double sd) {
  for (std::size_t i = 0; i < n; ++i) {
    const double r = std::sqrt(-2.0 * std::log(u1[i])), angle = 2.0 * M_PI * u2[i];
    out[2 * i] = mean + sd * r * std::cos(angle);
    out[2 * i + 1] = mean + sd * r * std::sin(angle);
  }
}

void libm_exponential(const double* u, double* out, std::size_t n, double rate) {
  for (std::size_t i = 0; i < n; ++i) out[i] = -std::log(u[i]) / rate;
}

double libm_function(elementwise f, double v) {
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

bool libm_unary(elementwise f, const double* in, double* out, std::size_t n) {
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) nan |= std::isnan(out[i] = libm_function(f, in[i]));
  return nan;
}

bool libm_atan2(const double* y, const double* x, double* out, std::size_t n) {
  bool nan = false;
  for (std::size_t i = 0; i < n; ++i) nan |= std::isnan(out[i] = std::atan2(y[i], x[i]));
  return nan;
}

bool libm_any_nan(const double* v, std::size_t n) {
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) any |= std::isnan(v[i]);
  return any;
}

// What each path needs of the CPU, for the error message of a forced path it lacks.
const char* requirement(isa path) {
  switch (path) {
  case isa::libm:
    return "nothing";
  case isa::scalar:
    return "x86-64 with AVX and FMA (SLEEF's scalar FMA functions)";
  case isa::avx2:
    return "x86-64 with AVX2 and FMA";
  case isa::avx512:
    return "x86-64 with AVX-512F";
  }
  return "";
}

const kernel_set& set_of(isa path) {
  switch (path) {
#if defined(__x86_64__)
  case isa::scalar:
    return scalar_kernels();
  case isa::avx2:
    return avx2_kernels();
  case isa::avx512:
    return avx512_kernels();
#endif
  default:
    return libm_kernels();
  }
}

isa widest_supported() {
  for (isa path : {isa::avx512, isa::avx2, isa::scalar})
    if (isa_supported(path)) return path;
  return isa::libm;
}

// CES_ISA, or the widest path; a value naming no path, or one this CPU lacks, is an error.
isa initial_isa() {
  const char* text = std::getenv("CES_ISA");
  if (!text) return widest_supported();
  const std::string_view v(text);
  for (isa path : {isa::scalar, isa::avx2, isa::avx512}) {
    if (v != isa_name(path)) continue;
    if (!isa_supported(path))
      throw error(fmt::format("CES_ISA={}: this CPU cannot run it (it needs {}); the CPU runs {}",
                              text, requirement(path), isa_name(widest_supported())));
    return path;
  }
  throw error(fmt::format("CES_ISA='{}' is not one of avx512, avx2, scalar", text));
}

std::atomic<const kernel_set*>& chosen() {
  static std::atomic<const kernel_set*> set{&set_of(initial_isa())};
  return set;
}

} // namespace

const kernel_set& libm_kernels() {
  static constexpr kernel_set set{isa::libm,  libm_box_muller, libm_exponential,
                                  libm_unary, libm_atan2,      libm_any_nan};
  return set;
}

const kernel_set& kernels() {
  return *chosen().load(std::memory_order_acquire);
}

isa active_isa() {
  return kernels().path;
}

bool isa_supported(isa path) {
  switch (path) {
  case isa::libm:
    return true;
#if defined(__x86_64__)
  case isa::scalar:
    return __builtin_cpu_supports("avx") && __builtin_cpu_supports("fma");
  case isa::avx2:
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  case isa::avx512:
    return __builtin_cpu_supports("avx512f");
#endif
  default:
    return false;
  }
}

const char* isa_name(isa path) {
  switch (path) {
  case isa::libm:
    return "libm";
  case isa::scalar:
    return "scalar";
  case isa::avx2:
    return "avx2";
  case isa::avx512:
    return "avx512";
  }
  return "?";
}

void set_isa(isa path) {
  if (!isa_supported(path))
    throw error(fmt::format("set_isa({}): this CPU cannot run it (it needs {})", isa_name(path),
                            requirement(path)));
  chosen().store(&set_of(path), std::memory_order_release);
}

bool vector_math_available() {
  const isa path = active_isa();
  return path == isa::avx2 || path == isa::avx512;
}

} // namespace ces::detail
