// Type-I operations (paper §2.2, spec §2): operators, compound assignments, comparisons and the
// lifted <cmath> functions on prob<T>, mixed freely with plain values.
//
// Every operand is an independent draw, also when the same variable appears twice. A plain
// operand is a point mass and costs nothing: `x + 1.0` maps x's values. Two prob<> operands go
// through the joint-draw engine (engine.hpp): exact while the product support fits, otherwise N
// evaluations paired by a random cyclic offset, with a split loop so that the common case
// (both sampled, N samples each) vectorises like a hand-written loop. On plain arithmetic
// operands the sample loops of large N are shared among threads (parallel.hpp): each sample is
// computed by the same operations whatever the thread count, so results stay bit-identical.
// The lifted sin, cos, exp, log, sqrt, atan2, ... of prob<double> run on the vectorised functions
// of vector_math.hpp (SLEEF, at most 1 ULP from the correctly rounded result).
#pragma once

#include <ces/engine.hpp>
#include <ces/gaussian.hpp>
#include <ces/gaussian_mixture.hpp>
#include <ces/learn.hpp>
#include <ces/parallel.hpp>
#include <ces/prob.hpp>
#include <ces/vector_math.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <span>
#include <type_traits>

namespace ces {

namespace detail {

[[noreturn]] void throw_division_by_zero(const char* op);

template <class F, class T>
using map_result_t = std::remove_cvref_t<std::invoke_result_t<F&, const T&>>;
template <class F, class T, class U>
using combine_result_t = std::remove_cvref_t<std::invoke_result_t<F&, const T&, const U&>>;

// Operands on which an operator or a lifted <cmath> function is plain arithmetic, without side
// effects: its sample loop may be split among threads. (A user type's operator might count its
// calls or draw.)
template <class T, class U>
inline constexpr bool pure_operands_v = std::is_arithmetic_v<T>&& std::is_arithmetic_v<U>;
// ... and whose results can be written from several threads: not bool, which std::vector packs
// into shared words.
template <bool Pure, class R>
inline constexpr bool split_v = Pure&& std::is_arithmetic_v<R> && !std::is_same_v<R, bool>;

// Runs body(begin, end) over [0, n), in chunks on several threads when Split; body returns
// whether it produced a NaN, and so does this.
template <bool Split, class Body>
bool sample_loop(std::size_t n, Body&& body) {
  if constexpr (Split) {
    std::atomic<bool> nan_seen{false};
    parallel_for(n, [&](std::size_t b, std::size_t e) {
      if (body(b, e)) nan_seen.store(true, std::memory_order_relaxed);
    });
    return nan_seen.load();
  } else {
    return body(std::size_t{0}, n);
  }
}

// The result of a map of x: out[k] is the image of x's value k (exact stays exact, weights and
// scores are kept).
template <class T, class R>
prob<R> mapped(const prob<T>& x, std::vector<R> out) {
  if (x.is_exact()) {
    std::vector<double> p(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) p[i] = x.weight(i);
    return prob<R>::from_weighted_atoms(std::move(out), std::move(p), x.scores());
  }
  return prob<R>::from_checked_samples(std::move(out), x.weights(), {}, x.scores());
}

// map: apply f to every value. Exact stays exact (equal results merge); weights are kept.
// Pure: f is plain arithmetic (pure_operands_v).
template <bool Pure = false, class T, class F>
auto map(const prob<T>& x, F f) -> prob<map_result_t<F, T>> {
  using R = map_result_t<F, T>;
  const auto& xv = x.values();
  std::vector<R> out;
  bool nan_seen = false;
  if constexpr (split_v<Pure, R>) {
    out.resize(xv.size());
    nan_seen = sample_loop<true>(xv.size(), [&](std::size_t b, std::size_t e) {
      bool nan = false;
      for (std::size_t k = b; k < e; ++k) nan |= is_nan_value(out[k] = f(xv[k]));
      return nan;
    });
  } else {
    out.reserve(xv.size());
    for (const T& v : xv) {
      out.push_back(f(v));
      nan_seen |= is_nan_value(out.back());
    }
  }
  if (nan_seen) throw_nan_result();
  return mapped(x, std::move(out));
}

// A vectorised function over a prob<double>'s values: apply(in, out) is apply_elementwise (it
// returns whether a result is NaN).
template <class Apply>
prob<double> map_elementwise(const prob<double>& x, Apply apply) {
  const auto& xv = x.values();
  std::vector<double> out(xv.size());
  const bool nan_seen = sample_loop<true>(xv.size(), [&](std::size_t b, std::size_t e) {
    return apply(std::span<const double>(xv.data() + b, e - b),
                 std::span<double>(out.data() + b, e - b));
  });
  if (nan_seen) throw_nan_result();
  return mapped(x, std::move(out));
}

// Scores of a joint draw: the sum of each source's scores at the sample it contributed.
template <class Access>
scores_ptr joint_scores(const std::vector<const scores_ptr*>& sources, std::size_t n, Access&& at) {
  scores_ptr total;
  std::vector<std::uint32_t> idx(n);
  for (std::size_t j = 0; j < sources.size(); ++j) {
    if (!*sources[j]) continue;
    for (std::size_t k = 0; k < n; ++k) idx[k] = static_cast<std::uint32_t>(at(j, k));
    total = add_scores(total, gather_scores(*sources[j], idx));
  }
  return total;
}

// A prob<T> OP U whose result R is double, with T double and U a plain arithmetic type: a candidate
// for gaussian_map (gaussian.hpp) when the prob is a Gaussian.
template <class T, class U, class R>
inline constexpr bool gaussian_affine_v =
    std::is_same_v<T, double>&& std::is_arithmetic_v<U>&& std::is_same_v<R, double>;
constexpr affine_op unary_affine_of(const char* op) {
  return op[0] == '-' ? affine_op::neg : op[0] == '+' ? affine_op::pos : affine_op::none;
}

// No vectorised form of a combine's function.
struct no_bulk {};

// combine: f on independent draws of x and y. Pure: f is plain arithmetic (pure_operands_v).
// bulk, when given, computes f over contiguous runs: bulk(a, b, out, count) sets out[i] =
// f(a[i], b[i]) for i < count, as f itself would up to the vectorised function's accuracy, and
// returns whether one of them is NaN.
template <bool Pure = false, class T, class U, class F, class Bulk = no_bulk>
auto combine(const prob<T>& x, const prob<U>& y, F f, Bulk bulk = {})
    -> prob<combine_result_t<F, T, U>> {
  using R = combine_result_t<F, T, U>;
  const std::array<source_desc, 2> src{source_desc{x.size(), x.is_exact(), x.weights_or_null()},
                                       source_desc{y.size(), y.is_exact(), y.weights_or_null()}};
  const auto& xv = x.values();
  const auto& yv = y.values();
  if (enumerate_exactly(src)) {
    std::vector<R> out;
    std::vector<double> p;
    out.reserve(x.size() * y.size());
    p.reserve(x.size() * y.size());
    for_each_combination(src, [&](const std::size_t* idx, double w) {
      out.push_back(f(xv[idx[0]], yv[idx[1]]));
      p.push_back(w);
    });
    scores_ptr scores;
    if (x.scores() || y.scores()) {
      const std::size_t ny = y.size();
      scores =
          joint_scores({&x.scores(), &y.scores()}, out.size(),
                       [ny](std::size_t j, std::size_t k) { return j == 0 ? k / ny : k % ny; });
    }
    return prob<R>::from_weighted_atoms(std::move(out), std::move(p), std::move(scores));
  }
  const sample_plan plan = plan_samples(src);
  const std::size_t n = plan.evaluations;
  std::vector<R> out(n);
  bool nan_seen = false;
  const auto& a = plan.sources[0];
  const auto& b = plan.sources[1];
  using kind = source_access::kind;
  if (a.access_kind() == kind::linear && a.offset() == 0 && b.access_kind() == kind::linear) {
    // Split at the wrap of b's offset: two straight loops the compiler can vectorise.
    const std::size_t off = b.offset();
    const std::size_t first = n - off;
    nan_seen = sample_loop<split_v<Pure, R>>(n, [&](std::size_t lo, std::size_t hi) {
      bool nan = false;
      const std::size_t mid = std::min(std::max(lo, first), hi);
      if constexpr (!std::is_same_v<Bulk, no_bulk>) {
        nan |= bulk(xv.data() + lo, yv.data() + lo + off, out.data() + lo, mid - lo);
        nan |= bulk(xv.data() + mid, yv.data() + mid - first, out.data() + mid, hi - mid);
      } else {
        for (std::size_t k = lo; k < mid; ++k) nan |= is_nan_value(out[k] = f(xv[k], yv[k + off]));
        for (std::size_t k = mid; k < hi; ++k)
          nan |= is_nan_value(out[k] = f(xv[k], yv[k - first]));
      }
      return nan;
    });
  } else {
    nan_seen = sample_loop<split_v<Pure, R>>(n, [&](std::size_t lo, std::size_t hi) {
      bool nan = false;
      for (std::size_t k = lo; k < hi; ++k)
        nan |= is_nan_value(out[k] = f(xv[a.at(k)], yv[b.at(k)]));
      return nan;
    });
  }
  if (nan_seen) throw_nan_result();
  std::vector<double> w;
  if (plan.weighted) {
    w.resize(n);
    for (std::size_t k = 0; k < n; ++k) w[k] = plan.weight_at(k);
    if (!normalize(w)) throw error("a type-I operation produced weights that sum to zero");
  }
  scores_ptr scores;
  if (x.scores() || y.scores())
    scores = joint_scores({&x.scores(), &y.scores()}, n,
                          [&plan](std::size_t j, std::size_t k) { return plan.sources[j].at(k); });
  return prob<R>::from_checked_samples(std::move(out), std::move(w), {}, std::move(scores));
}

// A plain operand of a mixed operation: anything but a prob<> or a stream (so that
// `std::cout << x` prints x instead of shifting the stream into its values).
template <class X>
concept stream_like = requires(X& s) {
  s.rdbuf();
};
template <class X>
inline constexpr bool is_plain_operand_v = !is_prob_v<X> && !stream_like<std::remove_cvref_t<X>>;

} // namespace detail

// ---- binary operators: prob o prob, prob o plain, plain o prob ----
#define CES_DETAIL_BINARY_OPERATOR(OP, CHECK)                                                      \
  template <class T, class U>                                                                      \
  requires requires(const T& a, const U& b) {                                                      \
    a OP b;                                                                                        \
  }                                                                                                \
  auto operator OP(const prob<T>& x, const prob<U>& y) {                                           \
    if constexpr (detail::gaussian_affine_v<T, U,                                                  \
                                            decltype(std::declval<T>() OP std::declval<U>())> &&   \
                  std::is_same_v<U, double>)                                                       \
      if (x.gaussian_form() || y.gaussian_form() || x.mixture_form() || y.mixture_form()) {        \
        if (auto g = detail::gaussian_combine(x, y, #OP))                                          \
          return prob<double>::from_gaussian(std::move(g));                                        \
        if (auto r = detail::mixture_combine(x, y, #OP)) return std::move(*r);                     \
      }                                                                                            \
    return detail::combine<detail::pure_operands_v<T, U>>(x, y, [](const T& a, const U& b) {       \
      CHECK;                                                                                       \
      return a OP b;                                                                               \
    });                                                                                            \
  }                                                                                                \
  template <class T, class U>                                                                      \
  requires(detail::is_plain_operand_v<U> && requires(const T& a, const U& b) { a OP b; }) auto     \
  operator OP(const prob<T>& x, const U& c) {                                                      \
    if constexpr (detail::gaussian_affine_v<T, U,                                                  \
                                            decltype(std::declval<T>() OP std::declval<U>())>)     \
      if (x.gaussian_form())                                                                       \
        if (auto g = detail::gaussian_map(x, detail::affine_of(#OP, true), double(c)))             \
          return prob<double>::from_gaussian(std::move(g));                                        \
    if constexpr (detail::gaussian_affine_v<T, U,                                                  \
                                            decltype(std::declval<T>() OP std::declval<U>())>)     \
      if (x.mixture_form())                                                                        \
        if (auto r = detail::mixture_map(x, detail::affine_of(#OP, true), double(c)))              \
          return std::move(*r);                                                                    \
    return detail::map<detail::pure_operands_v<T, U>>(x, [&c](const T& a) {                        \
      const U& b = c;                                                                              \
      CHECK;                                                                                       \
      return a OP b;                                                                               \
    });                                                                                            \
  }                                                                                                \
  template <class T, class U>                                                                      \
  requires(detail::is_plain_operand_v<T> && requires(const T& a, const U& b) { a OP b; }) auto     \
  operator OP(const T& c, const prob<U>& y) {                                                      \
    if constexpr (detail::gaussian_affine_v<U, T,                                                  \
                                            decltype(std::declval<T>() OP std::declval<U>())>)     \
      if (y.gaussian_form())                                                                       \
        if (auto g = detail::gaussian_map(y, detail::affine_of(#OP, false), double(c)))            \
          return prob<double>::from_gaussian(std::move(g));                                        \
    if constexpr (detail::gaussian_affine_v<U, T,                                                  \
                                            decltype(std::declval<T>() OP std::declval<U>())>)     \
      if (y.mixture_form())                                                                        \
        if (auto r = detail::mixture_map(y, detail::affine_of(#OP, false), double(c)))             \
          return std::move(*r);                                                                    \
    return detail::map<detail::pure_operands_v<T, U>>(y, [&c](const U& b) {                        \
      const T& a = c;                                                                              \
      CHECK;                                                                                       \
      return a OP b;                                                                               \
    });                                                                                            \
  }

#define CES_DETAIL_NO_CHECK (void)0
// Integer division and remainder by zero are undefined in C++; here they are an error.
#define CES_DETAIL_INT_DIVISOR_CHECK(OPNAME)                                                       \
  if constexpr (std::is_integral_v<std::remove_cvref_t<decltype(b)>>)                              \
    if (b == 0) detail::throw_division_by_zero(OPNAME)

CES_DETAIL_BINARY_OPERATOR(+, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(-, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(*, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(/, CES_DETAIL_INT_DIVISOR_CHECK("/"))
CES_DETAIL_BINARY_OPERATOR(%, CES_DETAIL_INT_DIVISOR_CHECK("%"))
CES_DETAIL_BINARY_OPERATOR(&, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(|, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(^, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(<<, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(>>, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(==, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(!=, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(<, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(<=, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(>, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(>=, CES_DETAIL_NO_CHECK)
// && and || on prob<> evaluate both sides (there is nothing to short-circuit on a distribution).
CES_DETAIL_BINARY_OPERATOR(&&, CES_DETAIL_NO_CHECK)
CES_DETAIL_BINARY_OPERATOR(||, CES_DETAIL_NO_CHECK)

#undef CES_DETAIL_BINARY_OPERATOR

// ---- unary operators ----
#define CES_DETAIL_UNARY_OPERATOR(OP)                                                              \
  template <class T>                                                                               \
  requires requires(const T& a) {                                                                  \
    OP a;                                                                                          \
  }                                                                                                \
  auto operator OP(const prob<T>& x) {                                                             \
    if constexpr (std::is_same_v<decltype(OP std::declval<T>()), double>)                          \
      if (x.gaussian_form())                                                                       \
        if (auto g = detail::gaussian_map(x, detail::unary_affine_of(#OP), 0.0))                   \
          return prob<double>::from_gaussian(std::move(g));                                        \
    if constexpr (std::is_same_v<decltype(OP std::declval<T>()), double>)                          \
      if (x.mixture_form())                                                                        \
        if (auto r = detail::mixture_map(x, detail::unary_affine_of(#OP), 0.0))                    \
          return std::move(*r);                                                                    \
    return detail::map<detail::pure_operands_v<T, T>>(x, [](const T& a) { return OP a; });         \
  }
CES_DETAIL_UNARY_OPERATOR(-)
CES_DETAIL_UNARY_OPERATOR(+)
CES_DETAIL_UNARY_OPERATOR(!)
CES_DETAIL_UNARY_OPERATOR(~)
#undef CES_DETAIL_UNARY_OPERATOR

// ---- compound assignment: x op= y is x = x op y, converted back to prob<T> ----
#define CES_DETAIL_COMPOUND_ASSIGNMENT(OPEQ, OP)                                                   \
  template <class T, class Y>                                                                      \
  requires requires(const prob<T>& a, const Y& b) {                                                \
    a OP b;                                                                                        \
  }                                                                                                \
  prob<T>& operator OPEQ(prob<T>& x, const Y& y) {                                                 \
    x = prob<T>(x OP y);                                                                           \
    return x;                                                                                      \
  }
CES_DETAIL_COMPOUND_ASSIGNMENT(+=, +)
CES_DETAIL_COMPOUND_ASSIGNMENT(-=, -)
CES_DETAIL_COMPOUND_ASSIGNMENT(*=, *)
CES_DETAIL_COMPOUND_ASSIGNMENT(/=, /)
CES_DETAIL_COMPOUND_ASSIGNMENT(%=, %)
CES_DETAIL_COMPOUND_ASSIGNMENT(&=, &)
CES_DETAIL_COMPOUND_ASSIGNMENT(|=, |)
CES_DETAIL_COMPOUND_ASSIGNMENT(^=, ^)
CES_DETAIL_COMPOUND_ASSIGNMENT(<<=, <<)
CES_DETAIL_COMPOUND_ASSIGNMENT(>>=, >>)
#undef CES_DETAIL_COMPOUND_ASSIGNMENT

template <class T>
prob<T>& operator++(prob<T>& x) {
  return x += 1;
}
template <class T>
prob<T>& operator--(prob<T>& x) {
  return x -= 1;
}
template <class T>
prob<T> operator++(prob<T>& x, int) {
  prob<T> old = x;
  x += 1;
  return old;
}
template <class T>
prob<T> operator--(prob<T>& x, int) {
  prob<T> old = x;
  x -= 1;
  return old;
}

// ---- lifted <cmath> functions ----
// Found by argument-dependent lookup, so `cos(theta)` works on a prob<double> as written.
#define CES_DETAIL_LIFT_UNARY(NAME)                                                                \
  template <class T>                                                                               \
  requires requires(const T& a) {                                                                  \
    std::NAME(a);                                                                                  \
  }                                                                                                \
  auto NAME(const prob<T>& x) {                                                                    \
    return detail::map<detail::pure_operands_v<T, T>>(x, [](const T& a) { return std::NAME(a); }); \
  }
// ... and on prob<double>, vectorised (vector_math.hpp).
#define CES_DETAIL_LIFT_UNARY_VECTORISED(NAME)                                                     \
  template <class T>                                                                               \
  requires requires(const T& a) {                                                                  \
    std::NAME(a);                                                                                  \
  }                                                                                                \
  auto NAME(const prob<T>& x) {                                                                    \
    if constexpr (std::is_same_v<T, double>)                                                       \
      return detail::map_elementwise(x, [](std::span<const double> in, std::span<double> out) {    \
        return detail::apply_elementwise(detail::elementwise::NAME, in, out);                      \
      });                                                                                          \
    else                                                                                           \
      return detail::map<detail::pure_operands_v<T, T>>(x,                                         \
                                                        [](const T& a) { return std::NAME(a); });  \
  }
CES_DETAIL_LIFT_UNARY_VECTORISED(sin)
CES_DETAIL_LIFT_UNARY_VECTORISED(cos)
CES_DETAIL_LIFT_UNARY_VECTORISED(tan)
CES_DETAIL_LIFT_UNARY_VECTORISED(asin)
CES_DETAIL_LIFT_UNARY_VECTORISED(acos)
CES_DETAIL_LIFT_UNARY_VECTORISED(atan)
CES_DETAIL_LIFT_UNARY_VECTORISED(exp)
CES_DETAIL_LIFT_UNARY_VECTORISED(log)
CES_DETAIL_LIFT_UNARY_VECTORISED(log10)
CES_DETAIL_LIFT_UNARY_VECTORISED(sqrt)
#undef CES_DETAIL_LIFT_UNARY_VECTORISED
CES_DETAIL_LIFT_UNARY(fabs)
CES_DETAIL_LIFT_UNARY(abs)
CES_DETAIL_LIFT_UNARY(floor)
CES_DETAIL_LIFT_UNARY(ceil)
CES_DETAIL_LIFT_UNARY(round)
#undef CES_DETAIL_LIFT_UNARY

#define CES_DETAIL_LIFT_BINARY(NAME, FN)                                                           \
  template <class T, class U>                                                                      \
  requires requires(const T& a, const U& b) {                                                      \
    FN(a, b);                                                                                      \
  }                                                                                                \
  auto NAME(const prob<T>& x, const prob<U>& y) {                                                  \
    return detail::combine<detail::pure_operands_v<T, U>>(                                         \
        x, y, [](const T& a, const U& b) { return FN(a, b); });                                    \
  }                                                                                                \
  template <class T, class U>                                                                      \
  requires(detail::is_plain_operand_v<U> && requires(const T& a, const U& b) { FN(a, b); }) auto   \
  NAME(const prob<T>& x, const U& c) {                                                             \
    return detail::map<detail::pure_operands_v<T, U>>(x, [&c](const T& a) { return FN(a, c); });   \
  }                                                                                                \
  template <class T, class U>                                                                      \
  requires(detail::is_plain_operand_v<T> && requires(const T& a, const U& b) { FN(a, b); }) auto   \
  NAME(const T& c, const prob<U>& y) {                                                             \
    return detail::map<detail::pure_operands_v<T, U>>(y, [&c](const U& b) { return FN(c, b); });   \
  }

namespace detail {
template <class A, class B>
auto lifted_min(const A& a, const B& b) -> std::common_type_t<A, B> {
  return b < a ? b : a;
}
template <class A, class B>
auto lifted_max(const A& a, const B& b) -> std::common_type_t<A, B> {
  return a < b ? b : a;
}
} // namespace detail

// atan2 on two prob<double> or a prob<double> and a double: vectorised (vector_math.hpp).
inline prob<double> atan2(const prob<double>& y, const prob<double>& x) {
  return detail::combine<true>(
      y, x, [](double a, double b) { return std::atan2(a, b); },
      [](const double* a, const double* b, double* out, std::size_t n) {
        return detail::apply_elementwise(detail::elementwise2::atan2, {a, n}, {b, n}, {out, n});
      });
}
inline prob<double> atan2(const prob<double>& y, double x) {
  return detail::map_elementwise(y, [x](std::span<const double> in, std::span<double> out) {
    return detail::apply_elementwise(detail::elementwise2::atan2, in, {&x, 1}, out);
  });
}
inline prob<double> atan2(double y, const prob<double>& x) {
  return detail::map_elementwise(x, [y](std::span<const double> in, std::span<double> out) {
    return detail::apply_elementwise(detail::elementwise2::atan2, {&y, 1}, in, out);
  });
}
CES_DETAIL_LIFT_BINARY(atan2, std::atan2)
CES_DETAIL_LIFT_BINARY(pow, std::pow)
CES_DETAIL_LIFT_BINARY(fmod, std::fmod)
CES_DETAIL_LIFT_BINARY(hypot, std::hypot)
CES_DETAIL_LIFT_BINARY(min, detail::lifted_min)
CES_DETAIL_LIFT_BINARY(max, detail::lifted_max)
#undef CES_DETAIL_LIFT_BINARY

} // namespace ces
