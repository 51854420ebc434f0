// The strategies of multiply() for double and vector<double> (design in ces/multiply.hpp), each
// in a file of its own, and what they share. The dispatcher (multiply.cpp) picks one by the
// operands' forms; a strategy that finds the reweighting collapsed hands over to a fallback
// (multiply_fallback.cpp) itself, so a call goes down this list and never back up:
//   Gaussian x Gaussian gaussian_multiply (gaussian.cpp): the closed-form product
//   exact x exact       multiply_by_mass (ces/multiply.hpp, shared with types without a density)
//   exact x any         multiply_exact.cpp     the atoms weighted by the other side's density
//   sampled x sampled   multiply_reweight.cpp  x's samples reweighted by y's own density or by
//                                              its kernel density estimate
//   collapsed           multiply_fallback.cpp  the grid product (double), the balanced mixture
//                                              (vector<double>)
#pragma once

#include <ces/multiply.hpp>
#include <ces/prob.hpp>

#include <functional>
#include <vector>

#include "core/density.hpp" // kde1d, neg_inf

namespace ces::detail {

// ---- multiply_weights.cpp: the weights and scores every strategy computes ----
// Divides the weights by their sum and returns their effective sample size, in the one pass.
double normalise_with_ess(std::vector<double>& w, double sum);
// exp(lw - max) normalised; false when every log weight is -inf. ess (optional) receives the
// effective sample size of the result, computed in the normalising pass: the same sums in the
// same order as normalize() and effective_sample_size(), one pass over the weights instead of
// three.
bool weights_from_logs(std::vector<double>& lw, double* ess = nullptr);
// The score of a kernel density estimate of `of` at each of `points`: the responsibility-
// weighted scores of its samples (docs/learning.md). k: of's estimate when the caller has built
// it already.
scores_ptr kde_scores(const prob<double>& of, const std::vector<double>& points,
                      const kde1d* k = nullptr);

// ---- multiply_exact.cpp ----
// The exact side's atoms, each weighted by the other side's density there (double: with the
// atoms' scores and the scores of the other side's density estimate).
prob<double> exact_by_density(const prob<double>& atoms, const prob<double>& other);
prob<std::vector<double>> exact_by_density(const prob<std::vector<double>>& atoms,
                                           const prob<std::vector<double>>& other);

// ---- multiply_reweight.cpp ----
// x's samples reweighted by y's own density (y.density() is set).
prob<double> reweight_by_own_density(const prob<double>& x, const prob<double>& y);
// x's samples reweighted by the kernel density estimate of y's samples.
prob<double> reweight_by_estimate(const prob<double>& x, const prob<double>& y);
// x's samples reweighted by y's density (its own or estimated).
prob<std::vector<double>> reweight_by_density(const prob<std::vector<double>>& x,
                                              const prob<std::vector<double>>& y);

// ---- multiply_fallback.cpp: when the reweighting collapsed (the operands overlap poorly) ----
// The product of the two log densities on an adaptive grid, sampled afresh (N samples).
prob<double> grid_product(const prob<double>& x, const prob<double>& y,
                          const std::function<double(double)>& lqx,
                          const std::function<double(double)>& lqy);
// A balanced mixture of both sample sets (multiple importance sampling with the balance
// heuristic), resampled to N.
prob<std::vector<double>>
balanced_mixture(const prob<std::vector<double>>& x, const prob<std::vector<double>>& y,
                 const std::function<double(const std::vector<double>&)>& lqx,
                 const std::function<double(const std::vector<double>&)>& lqy);

} // namespace ces::detail
