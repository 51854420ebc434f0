// The Gaussian-mixture form of prob<double> (docs/language.md §3.7, "Mixed states"): the
// Rao-Blackwellised state of a filter whose hypothesis is discrete and whose position is
// linear-Gaussian given it.
//
// Design overview
// ---------------
// A mixture holds K weighted Gaussians (weight w_k > 0, the weights summing to 1, mean m_k,
// variance v_k > 0) in place of N samples. It arises when a Gaussian (or a mixture) meets an
// exact value of several atoms in an affine way — `x + d`, `x - d`, `x * d`, `x / d` with d exact
// (BERNOULLI, UNIFORMINT, an enumeration, ... scaled or shifted): component (k, j) is the
// Gaussian's closed-form result for atom j, weighted w_k p_j. Each component is one hypothesis
// (one particle of a Rao-Blackwellised particle filter); its Gaussian is carried exactly.
//   * affine steps (x + c, c * x, -x, ...) map every component;
//   * x + g, x - g with g a Gaussian add g to every component (independent, as type-I operands
//     are); a mixture with a mixture gives every pair;
//   * multiply(x, normal_likelihood(z, r, h)) is the Kalman update of every component, each
//     reweighted by its evidence N(z; h m_k, h^2 v_k + r) (log_evidence: the log of their
//     weighted sum); multiply(x, g) of a mixture and a Gaussian (or two mixtures) multiplies
//     every pair, reweighted by N(m_i; m_j, v_i + v_j).
// Bounded size: a result of more than config().effective_exact_limit() components (the bound an
// exact value's atoms have, by default N) keeps that many, drawn by systematic resampling of the
// components' weights, and a component drawn several times is kept once with the summed weight.
// That draw is the only approximation: below the bound every rule is exact. Weights are exact, so
// nothing is resampled on a low effective sample size (a component of small weight costs one slot
// and loses nothing; the bound removes it when slots run out).
// A one-component result is the Gaussian form again (gaussian.hpp).
//
// Everything else reads values(): N i.i.d. samples of the mixture (component by a uniform word,
// then mean + sd * a normal), drawn on random-stream blocks reserved when the mixture was made, so
// the samples do not depend on when they are read; the operation continues on them. mean() and
// variance() are exact; the mixture also carries its exact log density (multiply of samples by a
// mixture uses it).
#pragma once

#include <ces/gaussian.hpp>
#include <ces/prob.hpp>

#include <optional>
#include <vector>

namespace ces {

struct mixture_component {
  double weight = 0.0;
  double mean = 0.0;
  double variance = 0.0;
};

// The components of a Gaussian (one) or a mixture (K); empty for any other form.
std::vector<mixture_component> mixture_components(const prob<double>& x);
inline bool is_mixture(const prob<double>& x) {
  return x.mixture_form() != nullptr;
}

namespace detail {

double mixture_variance(const gaussian_mixture& g);

// Each returns nothing when the rule does not apply; the caller then runs the operation on samples.
// x OP c on a mixture x (OP as gaussian_map's).
std::optional<prob<double>> mixture_map(const prob<double>& x, affine_op op, double c);
// x OP y for "+", "-" (Gaussians, mixtures, exact values) and "*", "/" (with an exact operand),
// when at least one is a mixture, or one is a Gaussian and the other exact with several atoms.
std::optional<prob<double>> mixture_combine(const prob<double>& x, const prob<double>& y,
                                            const char* op);
// multiply(x, y) of Gaussians and mixtures, at least one a mixture.
std::optional<prob<double>> mixture_multiply(const prob<double>& x, const prob<double>& y);
// multiply(x, f) on a mixture x: each component's Kalman update, reweighted by its evidence.
std::optional<prob<double>> mixture_update(const prob<double>& x, const normal_likelihood& f,
                                           double* log_evidence);

} // namespace detail
} // namespace ces
