// tracked_double: a plain number that carries its gradient (spec §5, paper §3.2).
//
//   double turn_cmd = double(orientation) + 3.1415;   // CES source
//   turn_cmd.train(target_cmd);
//
// cesc gives a plain arithmetic variable that is .train()-ed this type, and turns conversions
// of prob<> values in its computation into ces::expectation(); in plain C++ write
//   ces::tracked_double turn_cmd = ces::expectation(orientation) + 3.1415;
// It behaves as a double (implicit conversion both ways); arithmetic and the <cmath> functions
// on it are forward-mode differentiation. Its gradient is factored like a value's scores
// (learn.hpp): d value / d theta = sum over entries of J(record input row)^T coeff.
// The expectation's gradient is sum_i w_i (v_i - mean) s_i (docs/learning.md).
// train(target): loss (v - t)^2 / 2, one optimiser step for every approximator that
// influenced the value; outside training mode the error v - t is recorded under the label.
#pragma once

#include <ces/learn.hpp>
#include <ces/prob.hpp>

#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

namespace ces {

namespace detail {
struct gradient_entry {
  std::shared_ptr<const fa_record> rec;
  std::uint32_t row = 0;
  std::vector<double> coeff;
};
struct value_gradient {
  std::vector<gradient_entry> entries;
};
using gradient_ptr = std::shared_ptr<const value_gradient>;

// a * ga + b * gb (either may be null).
gradient_ptr combine_gradients(double a, const gradient_ptr& ga, double b, const gradient_ptr& gb);
// d/dtheta of sum_i w_i f_i, given the values' scores and w_i (f_i - mean f).
gradient_ptr expectation_gradient(const scores_ptr& s, const std::vector<double>& centred);
void train_tracked(double value, const gradient_ptr& g, double target, const char* label);
} // namespace detail

class tracked_double {
public:
  tracked_double(double v = 0.0) : v_(v) {}
  template <class U>
  requires(std::is_arithmetic_v<U> && !std::is_same_v<U, double>) tracked_double(U v)
      : v_(static_cast<double>(v)) {}
  tracked_double(double v, detail::gradient_ptr g) : v_(v), g_(std::move(g)) {}

  operator double() const { return v_; }
  double value() const { return v_; }
  const detail::gradient_ptr& gradient() const { return g_; }

  void train(double target, const char* label = nullptr) const {
    detail::train_tracked(v_, g_, target, label);
  }

  tracked_double& operator+=(const tracked_double& o) { return *this = *this + o; }
  tracked_double& operator-=(const tracked_double& o) { return *this = *this - o; }
  tracked_double& operator*=(const tracked_double& o) { return *this = *this * o; }
  tracked_double& operator/=(const tracked_double& o) { return *this = *this / o; }

  friend tracked_double operator+(const tracked_double& a, const tracked_double& b) {
    return {a.v_ + b.v_, detail::combine_gradients(1.0, a.g_, 1.0, b.g_)};
  }
  friend tracked_double operator-(const tracked_double& a, const tracked_double& b) {
    return {a.v_ - b.v_, detail::combine_gradients(1.0, a.g_, -1.0, b.g_)};
  }
  friend tracked_double operator*(const tracked_double& a, const tracked_double& b) {
    return {a.v_ * b.v_, detail::combine_gradients(b.v_, a.g_, a.v_, b.g_)};
  }
  friend tracked_double operator/(const tracked_double& a, const tracked_double& b) {
    return {a.v_ / b.v_, detail::combine_gradients(1.0 / b.v_, a.g_, -a.v_ / (b.v_ * b.v_), b.g_)};
  }
  friend tracked_double operator-(const tracked_double& a) {
    return {-a.v_, detail::combine_gradients(-1.0, a.g_, 0.0, nullptr)};
  }
  // Mixed with plain numbers (so that `t + 3.1415` is not ambiguous with double's built-ins).
#define CES_DETAIL_TRACKED_MIXED(OP)                                                               \
  template <class U>                                                                               \
  requires std::is_arithmetic_v<U>                                                                 \
  friend tracked_double operator OP(const tracked_double& a, U b) {                                \
    return a OP tracked_double(static_cast<double>(b));                                            \
  }                                                                                                \
  template <class U>                                                                               \
  requires std::is_arithmetic_v<U>                                                                 \
  friend tracked_double operator OP(U a, const tracked_double& b) {                                \
    return tracked_double(static_cast<double>(a)) OP b;                                            \
  }
  CES_DETAIL_TRACKED_MIXED(+)
  CES_DETAIL_TRACKED_MIXED(-)
  CES_DETAIL_TRACKED_MIXED(*)
  CES_DETAIL_TRACKED_MIXED(/)
#undef CES_DETAIL_TRACKED_MIXED

private:
  double v_;
  detail::gradient_ptr g_;
};

// Chain rule for the lifted functions: f(a) with derivative df.
#define CES_DETAIL_TRACKED_FN(NAME, DERIV)                                                         \
  inline tracked_double NAME(const tracked_double& a) {                                            \
    const double x = a.value();                                                                    \
    return {std::NAME(x), detail::combine_gradients(DERIV, a.gradient(), 0.0, nullptr)};           \
  }
CES_DETAIL_TRACKED_FN(sin, std::cos(x))
CES_DETAIL_TRACKED_FN(cos, -std::sin(x))
CES_DETAIL_TRACKED_FN(exp, std::exp(x))
CES_DETAIL_TRACKED_FN(log, 1.0 / x)
CES_DETAIL_TRACKED_FN(sqrt, 0.5 / std::sqrt(x))
CES_DETAIL_TRACKED_FN(tanh, 1.0 - std::tanh(x) * std::tanh(x))
CES_DETAIL_TRACKED_FN(fabs, (x < 0 ? -1.0 : 1.0))
#undef CES_DETAIL_TRACKED_FN

// The expectation of a prob<> as a tracked number: its gradient flows back through the scores.
template <class T>
requires std::is_arithmetic_v<T> tracked_double expectation(const prob<T>& x) {
  const double m = x.expectation();
  if (!x.scores()) return m;
  std::vector<double> centred(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    centred[i] = x.weight(i) * (static_cast<double>(x.values()[i]) - m);
  return {m, detail::expectation_gradient(x.scores(), centred)};
}

// P(cond) as a tracked number: probabilities are differentiable even where values are not
// (paper §3.3).
inline tracked_double probability(const prob<bool>& b) {
  return expectation(b);
}

} // namespace ces
