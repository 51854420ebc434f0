// Type-II operations (paper §2.2, spec §3): multiply() — Bayes rule — and truncation.
//
// multiply(x, y) is the normalised pointwise product of the two densities:
//   * exact with exact: pointwise on the common support (none: ces::error);
//   * exact with sampled: the exact side's atoms, each weighted by the other side's density at
//     it (its exact density when it carries one, a kernel density estimate for double and
//     vector<double>, the empirical mass for other types); the result stays exact;
//   * sampled with sampled: x's samples reweighted by y's density (computed in log space), then
//     resampled when the effective sample size drops below config().resample_ess * N. When the
//     reweighting collapses (effective sample size below config().multiply_min_ess * N, the two
//     overlap poorly) the result is built robustly instead: for double, the product of the two
//     densities on an adaptive grid, sampled afresh; for vector<double> and other types, a
//     balanced mixture of x's samples weighted by y's density and y's samples weighted by x's
//     density (as Mixture-MCL does).
// Two Gaussians (gaussian.hpp) multiply exactly, in closed form, and the product is a Gaussian.
// Kernel density estimates are Gaussian, Silverman's bandwidth, binned (linear in N) for double.
// For double and vector<double> one dispatcher (runtime/src/core/multiply.cpp) picks the
// strategy, each in a file of its own (runtime/src/core/multiply_strategies.hpp lists them).
#pragma once

#include <ces/core_events.hpp>
#include <ces/engine.hpp>
#include <ces/gaussian.hpp>
#include <ces/learn.hpp>
#include <ces/observe.hpp>
#include <ces/prob.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace ces {

namespace detail {
[[noreturn]] void throw_no_common_support(const char* where);

prob<double> multiply_double(const prob<double>& x, const prob<double>& y);
prob<std::vector<double>> multiply_vector(const prob<std::vector<double>>& x,
                                          const prob<std::vector<double>>& y);

// P(other == v) for each v, by binary search in other's merged support where T is ordered.
template <class T>
std::vector<double> empirical_mass_at(const prob<T>& other, const std::vector<T>& points) {
  std::vector<double> m(points.size(), 0.0);
  if constexpr (std::totally_ordered<T>) {
    const auto atoms = support(other);
    for (std::size_t i = 0; i < points.size(); ++i) {
      auto it = std::lower_bound(atoms.begin(), atoms.end(), points[i],
                                 [](const auto& a, const T& v) { return a.first < v; });
      if (it != atoms.end() && it->first == points[i]) m[i] = it->second;
    }
  } else {
    for (std::size_t i = 0; i < points.size(); ++i) m[i] = mass(other, points[i]);
  }
  return m;
}

// Resample a sampled value whose effective sample size has dropped too far (scores follow).
// ess: the weights' effective sample size when the caller has it already (negative: compute it).
// values are the reweighted operand's own: copied only when they are kept as they are, so a
// resampled result copies each chosen value once (for vector<double> an allocation per sample).
template <class T>
// weights_valid: the caller computed the weights as finite values >= 0, one per value (they are not
// checked again).
prob<T> resample_if_degenerate(const std::vector<T>& values, std::vector<double> weights,
                               scores_ptr scores = {}, double ess = -1.0,
                               bool weights_valid = false) {
  const std::size_t n = values.size();
  if (!weights.empty() && ess < 0.0) ess = effective_sample_size(weights, n);
  if (!weights.empty() && ess < config().resample_ess * double(n)) {
    detail::count_resample();
    const auto idx = resample_indices(weights.data(), n, n);
    std::vector<T> out;
    out.reserve(n);
    for (auto i : idx) out.push_back(values[i]);
    return prob<T>::from_checked_samples(std::move(out), {}, {}, gather_scores(scores, idx));
  }
  if (weights_valid)
    return prob<T>::from_valid_samples(std::vector<T>(values), std::move(weights), {},
                                       std::move(scores));
  return prob<T>::from_checked_samples(std::vector<T>(values), std::move(weights), {},
                                       std::move(scores));
}

// Scores of atoms kept from `base`, each also taking the score of the matching atom of an exact
// `other` (pointwise products of exact values).
template <class T>
scores_ptr matched_atom_scores(const prob<T>& base, const std::vector<std::uint32_t>& kept,
                               const prob<T>& other) {
  scores_ptr own = gather_scores(base.scores(), kept);
  if (!other.scores() || !other.is_exact()) return own;
  std::vector<std::uint32_t> match(kept.size(), 0);
  for (std::size_t i = 0; i < kept.size(); ++i)
    for (std::size_t j = 0; j < other.size(); ++j)
      if (other.values()[j] == base.values()[kept[i]]) match[i] = static_cast<std::uint32_t>(j);
  return add_scores(own, gather_scores(other.scores(), match));
}

// Multiply for types without a density: probabilities are the (empirical) masses.
template <class T>
prob<T> multiply_by_mass(const prob<T>& x, const prob<T>& y) {
  const bool x_exact = x.is_exact();
  const prob<T>& base = x_exact || !y.is_exact() ? x : y; // whose values the result keeps
  const prob<T>& other = &base == &x ? y : x;
  std::vector<double> w = empirical_mass_at(other, base.values());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] *= base.weight(i);
  if (!normalize(w)) throw_no_common_support("multiply");
  if (base.is_exact()) {
    std::vector<T> v;
    std::vector<double> p;
    std::vector<std::uint32_t> kept;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (w[i] > 0.0) {
        v.push_back(base.values()[i]);
        p.push_back(w[i]);
        kept.push_back(static_cast<std::uint32_t>(i));
      }
    scores_ptr scores;
    if (base.scores() || other.scores()) scores = matched_atom_scores(base, kept, other);
    return prob<T>::from_weighted_atoms(std::move(v), std::move(p), std::move(scores));
  }
  return resample_if_degenerate(base.values(), std::move(w), decay_scores(base.scores()));
}
} // namespace detail

template <class T>
prob<T> multiply(const prob<T>& x, const prob<T>& y) {
  if constexpr (std::is_same_v<T, double>) {
    return detail::multiply_double(x, y);
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return detail::multiply_vector(x, y);
  } else {
    static_assert(std::equality_comparable<T>,
                  "multiply() needs values that can be compared with == (or double / "
                  "vector<double>, which have densities)");
    return detail::multiply_by_mass(x, y);
  }
}

// Mixed forms: a plain value is a point mass.
template <class T>
prob<T> multiply(const prob<T>& x, const std::type_identity_t<T>& y) {
  return multiply(x, prob<T>(y));
}
template <class T>
prob<T> multiply(const std::type_identity_t<T>& x, const prob<T>& y) {
  return multiply(prob<T>(x), y);
}

namespace detail {
// Generic sampled truncation: the empirical mass of each sample's value is its density.
template <class T>
void truncate_sampled(prob<T>& x, double eps) {
  if constexpr (std::equality_comparable<T>) {
    // Equal values merged into atoms; an atom's score is its samples' weighted mean score.
    std::vector<T> v(x.values().begin(), x.values().end());
    std::vector<double> p(x.size());
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = x.weight(i);
    prob<T> merged = prob<T>::from_weighted_atoms(std::move(v), std::move(p), x.scores());
    merged.truncate(eps);
    // Back to N samples drawn from what is left; each keeps its atom's score.
    const std::size_t n = sample_count();
    const auto idx = resample_indices(merged.weights_or_null(), merged.size(), n);
    std::vector<T> out;
    out.reserve(n);
    for (auto i : idx) out.push_back(merged.values()[i]);
    x = prob<T>::from_checked_samples(std::move(out), {}, {}, gather_scores(merged.scores(), idx));
  } else {
    (void)x;
    (void)eps;
    throw error("truncate() of a sampled distribution needs values comparable with == "
                "(or double / vector<double>, which have densities)");
  }
}
} // namespace detail

} // namespace ces
