// Elementwise <cmath> functions over arrays of doubles, vectorised: the lifted sin, cos, exp, ...
// of ops.hpp call these on the samples of a prob<double>.
//
// Design: on x86-64 CPUs with AVX2 and FMA the functions are SLEEF's fixed AVX2 variants
// (Sleef_cosd4_u10avx2 and so on, four doubles at a time; sqrt is the CPU's correctly rounded
// vsqrtpd), elsewhere the scalar <cmath> functions. Each element's result depends on that element
// alone, never on its position in the array (a partial group of four is padded and computed by the
// same vector code), so splitting an array among threads gives bit-identical results. Accuracy:
// at most 1.0 ULP from the correctly rounded result for the SLEEF u10 functions, sqrt exact
// (docs/runtime.md, "Elementwise math"). SLEEF stays in the runtime's .cpp files.
#pragma once

#include <cstddef>
#include <span>

namespace ces::detail {

enum class elementwise { sin, cos, tan, asin, acos, atan, exp, log, log10, sqrt };
enum class elementwise2 { atan2 };

// out[k] = f(in[k]); returns whether some out[k] is NaN. in and out have the same size (else
// ces::error); they may be the same array.
bool apply_elementwise(elementwise f, std::span<const double> in, std::span<double> out);
// out[k] = f(a[k], b[k]), an operand of size 1 standing for its value at every k; returns whether
// some out[k] is NaN.
bool apply_elementwise(elementwise2 f, std::span<const double> a, std::span<const double> b,
                       std::span<double> out);
// Whether the vector code runs on this CPU (AVX2 and FMA); false means the scalar <cmath> path.
bool vector_math_available();

} // namespace ces::detail
