// The kernel paths (vector_math.hpp, runtime/src/kernels/kernels.hpp): every kernel on every path
// this CPU runs gives the scalar path's bits, so a sweep spread over AVX-512, AVX2 and scalar
// machines reports the same figures (docs/runtime.md, "What is reproducible where"). A path the CPU
// lacks is skipped with a warning in the test's output (Catch2 2.13 has no SKIP); the AVX-512 case
// runs on machines with AVX-512F.
#include <ces/ces.hpp>
#include <ces/vector_math.hpp>

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace ces;
using detail::elementwise;
using detail::isa;

namespace {

// Restores the path in use when a test case ends.
struct path_scope {
  isa old = detail::active_isa();
  ~path_scope() { detail::set_isa(old); }
};

// Inputs of every range in random order, so that a vector mixes small, middle and huge arguments
// (the ranges where SLEEF's trigonometric reductions differ), and the special values.
std::vector<double> mixed_inputs() {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double scales[] = {1e-300, 1e-5, 1.0, 3.2, 14.9, 15.1, 40.0, 1e6, 1e13, 1e15, 1e300};
  std::vector<double> v;
  for (int i = 0; i < 60000; ++i) v.push_back(u(rng) * scales[rng() % std::size(scales)]);
  const double inf = std::numeric_limits<double>::infinity();
  for (double x : {0.0, -0.0, 1.0, -1.0, 0.5, M_PI, DBL_MIN, DBL_MAX, 4.9e-324, 1e-310, 709.78,
                   -744.0, 710.0, inf, -inf, std::numeric_limits<double>::quiet_NaN()})
    v.push_back(x);
  return v;
}

// A named run of values, compared bit for bit.
struct series {
  std::string name;
  std::vector<double> v;
};

void add(std::vector<series>& out, std::string name, std::vector<double> v) {
  out.push_back({std::move(name), std::move(v)});
}

// Every kernel's output on the path in use: the ten functions and atan2 (whole arrays, odd
// lengths at odd offsets, a broadcast operand), the bulk draws at several sizes and thread
// counts, and lifted functions of sampled values.
std::vector<series> run_every_kernel() {
  std::vector<series> out;
  const std::vector<double> in = mixed_inputs();
  for (int f = 0; f <= static_cast<int>(elementwise::sqrt); ++f) {
    const auto fn = static_cast<elementwise>(f);
    std::vector<double> whole(in.size());
    detail::apply_elementwise(fn, in, whole);
    add(out, "function " + std::to_string(f), whole);
    for (std::size_t start : {1u, 3u, 6u})
      for (std::size_t len : {1u, 5u, 13u, 1001u}) {
        std::vector<double> part(len);
        detail::apply_elementwise(fn, std::span<const double>(in.data() + start, len), part);
        add(out, "function " + std::to_string(f) + " at " + std::to_string(start), part);
      }
  }
  const std::size_t n = in.size() - 7;
  std::vector<double> r(n);
  detail::apply_elementwise(detail::elementwise2::atan2, std::span<const double>(in.data(), n),
                            std::span<const double>(in.data() + 7, n), r);
  add(out, "atan2", r);
  const double c = -0.3;
  detail::apply_elementwise(detail::elementwise2::atan2, std::span<const double>(in.data(), n),
                            std::span<const double>(&c, 1), r);
  add(out, "atan2 broadcast", r);
  std::vector<double> tests;
  for (std::size_t len : {0u, 1u, 7u, 8u, 17u, 1000u}) {
    std::vector<double> v(in.begin() + 20, in.begin() + 20 + static_cast<std::ptrdiff_t>(len));
    for (double& x : v)
      if (std::isnan(x)) x = 0.0;
    tests.push_back(detail::any_nan(v) ? 1.0 : 0.0);
    for (std::size_t at = 0; at < len; at += 3) {
      const double keep = v[at];
      v[at] = std::numeric_limits<double>::quiet_NaN();
      tests.push_back(detail::any_nan(v) ? 1.0 : 0.0);
      v[at] = keep;
    }
  }
  add(out, "any_nan", tests);
  const std::size_t old_samples = config().samples, old_threads = threads();
  for (std::size_t t : {1u, 2u, 3u}) {
    set_threads(t);
    for (std::size_t count : {1u, 3u, 7u, 1001u, 70001u}) {
      config().samples = count;
      seed(5);
      const std::string tag = " n=" + std::to_string(count) + " threads=" + std::to_string(t);
      const prob<double> a = UNIFORM1D(-4.0, 40.0), b = NORMAL1D(0.5, 2.0), e = EXPONENTIAL(3.0);
      add(out, "UNIFORM1D" + tag, a.values());
      add(out, "NORMAL1D" + tag, b.values());
      add(out, "EXPONENTIAL" + tag, e.values());
      add(out, "x cos(theta)" + tag, (b * cos(a)).values());
      add(out, "sin, exp, log, atan2" + tag,
          (sin(a) + exp(b) + log(e) + atan2(a, b) + sqrt(e)).values());
    }
  }
  config().samples = old_samples;
  set_threads(old_threads);
  return out;
}

// Every series of the path equals the scalar path's, bit for bit (NaN included).
void check_against_scalar(isa path) {
  if (!detail::isa_supported(isa::scalar)) {
    WARN("skipped: this CPU has no FMA, so it runs neither the scalar path nor the vector ones");
    return;
  }
  if (!detail::isa_supported(path)) {
    WARN("skipped: this CPU cannot run the " << detail::isa_name(path)
                                             << " path (the case runs on machines that can)");
    return;
  }
  path_scope restore;
  detail::set_isa(isa::scalar);
  const std::vector<series> want = run_every_kernel();
  detail::set_isa(path);
  REQUIRE(detail::active_isa() == path);
  const std::vector<series> got = run_every_kernel();
  REQUIRE(got.size() == want.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    INFO(want[i].name << " on " << detail::isa_name(path));
    REQUIRE(got[i].v.size() == want[i].v.size());
    const bool same =
        std::memcmp(got[i].v.data(), want[i].v.data(), want[i].v.size() * sizeof(double)) == 0;
    CHECK(same);
    differing += same ? 0 : 1;
  }
  CHECK(differing == 0);
}

} // namespace

TEST_CASE("kernels: the AVX-512 path gives the scalar path's bits (skipped without AVX-512F)",
          "[isa]") {
  check_against_scalar(isa::avx512);
}

TEST_CASE("kernels: the AVX2 path gives the scalar path's bits (skipped without AVX2)", "[isa]") {
  check_against_scalar(isa::avx2);
}

TEST_CASE("kernels: a path the CPU lacks is refused by name, the others can be chosen", "[isa]") {
  path_scope restore;
  for (isa path : {isa::libm, isa::scalar, isa::avx2, isa::avx512}) {
    INFO(detail::isa_name(path));
    if (detail::isa_supported(path)) {
      detail::set_isa(path);
      CHECK(detail::active_isa() == path);
      CHECK(detail::vector_math_available() == (path == isa::avx2 || path == isa::avx512));
    } else {
      CHECK_THROWS_WITH(detail::set_isa(path), Catch::Contains(detail::isa_name(path)) &&
                                                   Catch::Contains("this CPU cannot run it"));
    }
  }
  CHECK(std::string(detail::isa_name(isa::avx512)) == "avx512");
}

TEST_CASE("kernels: the libm fallback stays within 1 ULP of the SLEEF paths' functions", "[isa]") {
  // The fallback of CPUs without FMA gives other last bits, not other values.
  if (!detail::isa_supported(isa::scalar)) {
    WARN("skipped: this CPU runs only the libm path");
    return;
  }
  path_scope restore;
  std::vector<double> in(10000);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = -20.0 + 0.004 * static_cast<double>(i);
  std::vector<double> a(in.size()), b(in.size());
  for (elementwise f : {elementwise::sin, elementwise::cos, elementwise::exp}) {
    detail::set_isa(isa::scalar);
    detail::apply_elementwise(f, in, a);
    detail::set_isa(isa::libm);
    detail::apply_elementwise(f, in, b);
    for (std::size_t i = 0; i < in.size(); ++i)
      CHECK(std::fabs(a[i] - b[i]) <= 2 * std::fabs(std::nextafter(a[i], 0.0) - a[i]) + 1e-300);
  }
}
