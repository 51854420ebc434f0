// The parametric (Gaussian) form of prob<double> (docs/language.md, "Parametric form").
//
// Design overview
// ---------------
// NORMAL1D(m, v) with v > 0 returns a prob<double> that holds N(m, v) as its two parameters
// instead of N drawn samples. The operations whose result is again Gaussian compute it in closed
// form: x + c, x - c, c - x, x * c, x / c, -x (c a plain number or a point mass), x + y and x - y
// of two Gaussians (type-I operands are independent draws, also `x + x`, as on samples), and
// multiply(x, y) of two Gaussians. Every other operation reads the prob's values(), which computes
// the N samples once, and continues on them as before.
//
// Those samples are the ones the eager operations would have produced, bit for bit: NORMAL1D
// reserves its block of the counter-based random stream when it is called (random.hpp), and each
// lazy operation records the same sample-wise arithmetic and consumes the engine exactly as the
// eager one does (x + y draws its cyclic pairing offset when it is written). So a program whose
// Gaussians all meet samples gets the same numbers as before; only mean(), variance() and
// stddev() of a Gaussian (exact now) and multiply() of two Gaussians (the exact product, whose
// samples are a fresh draw rather than x's samples reweighted) differ.
//
// config().parametric = false (or CES_PARAMETRIC=0 in the environment) makes NORMAL1D sample
// eagerly again: the sampled reference for tests and benchmarks.
#pragma once

#include <ces/prob.hpp>

namespace ces {

// Which state a prob holds: exact atoms, N samples, the Gaussian form or the Gaussian-mixture
// form (gaussian_mixture.hpp; both stand for N samples, computed on first use).
enum class prob_form { exact, sampled, gaussian, mixture };

template <class T>
prob_form form(const prob<T>& x) {
  if (x.is_exact()) return prob_form::exact;
  if constexpr (detail::has_gaussian_form_v<T>) // prob<double>, prob<vector<double>>
    if (x.gaussian_form()) return prob_form::gaussian;
  if constexpr (std::is_same_v<T, double>)
    if (x.mixture_form()) return prob_form::mixture;
  return prob_form::sampled;
}
inline bool is_gaussian(const prob<double>& x) {
  return x.gaussian_form() != nullptr;
}
const char* form_name(prob_form f); // "exact", "sampled", "gaussian", "mixture"

namespace detail {

// Whether NORMAL1D returns the Gaussian form: config().parametric and not CES_PARAMETRIC=0.
bool parametric_enabled();
// NORMAL1D(mean, variance) in the Gaussian form, variance > 0 (library.cpp checks the arguments).
prob<double> normal_parametric(double mean, double variance);

// The affine operations with a plain operand c: x + c, x - c, c - x, x * c, x / c, -x, +x.
enum class affine_op : unsigned char { none, add, sub, rsub, mul, div, neg, pos };
// The operation `x OP c` (prob_left) or `c OP x` for the operator spelt op ("+", "-", ...).
constexpr affine_op affine_of(const char* op, bool prob_left) {
  if (op[0] == 0 || op[1] != 0) return affine_op::none;
  switch (op[0]) {
  case '+':
    return affine_op::add;
  case '-':
    return prob_left ? affine_op::sub : affine_op::rsub;
  case '*':
    return affine_op::mul;
  case '/':
    return prob_left ? affine_op::div : affine_op::none;
  default:
    return affine_op::none;
  }
}

// Each returns the result's node, or null when the result is not a Gaussian the rule can give (the
// caller then runs the operation on samples); the caller wraps the node with
// prob<double>::from_gaussian, so no prob is built and moved on the way.
// x affine c, x a Gaussian.
gaussian_ptr gaussian_map(const prob<double>& x, affine_op op, double c);
// x OP y for op "+", "-", "*", "/": two Gaussians (+, -), or a Gaussian and a point mass.
gaussian_ptr gaussian_combine(const prob<double>& x, const prob<double>& y, const char* op);
// multiply(x, y) of two Gaussians: N((m1 v2 + m2 v1) / (v1 + v2), v1 v2 / (v1 + v2)).
gaussian_ptr gaussian_multiply(const prob<double>& x, const prob<double>& y);

} // namespace detail

// p(z | v) = N(z; h v, r): a linear-Gaussian measurement model for multiply(x, f). On a Gaussian
// x the product is exact (the Kalman update); on any other x it is an ordinary likelihood.
struct normal_likelihood {
  double z = 0.0;
  double r = 1.0; // the measurement's variance, > 0
  double h = 1.0; // the measurement's gain
  normal_likelihood(double z, double r, double h = 1.0);
  double operator()(double v) const;
};
namespace detail {
// multiply(x, f) on a Gaussian x, exactly (the Kalman update); log_evidence (optional) receives
// log N(z; h m, h^2 v + r). Null when x is not a Gaussian: likelihood.hpp reweights samples.
gaussian_ptr gaussian_update(const prob<double>& x, const normal_likelihood& f,
                             double* log_evidence);
} // namespace detail

} // namespace ces
