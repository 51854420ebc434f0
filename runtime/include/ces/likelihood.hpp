// Bayes rule with a measurement model (spec §3): multiply(x, f) and multiply(x, log_likelihood(f)).
//
// f is p(z | v) for the current reading z: a callable on a `const T&` returning a likelihood, a
// non-negative double, not normalised (or its logarithm, wrapped in log_likelihood(f)). The
// result is x's values, each weight multiplied by f of its value and the whole normalised:
//   * exact x: its atoms reweighted, exact (atoms of likelihood 0 dropped);
//   * sampled x: its samples reweighted in log space, then resampled (systematic, shuffled) when
//     the effective sample size falls below config().resample_ess of N.
// Evaluation: f is called once per atom or sample, from several threads at once when there are
// at least likelihood_parallel_items values (so f must only read shared state). Each weight is a
// function of its own value alone and the normalising sum runs in one thread in sample order, so
// the result is bit-identical for any thread count. Cost: N calls of f, plus O(N) for the weights
// and, when it resamples, O(N) for the copy.
// Errors (ces::error): a negative or NaN likelihood (quoting the value and the sample), and a
// likelihood of 0 for every value ("the reading is impossible under every value").
// log_evidence, when given, receives log(sum_i w_i f(v_i)) with x's normalised weights: the log
// of the reading's predictive likelihood, which tells a filter how well its values explain the
// reading (augmented MCL's w_slow / w_fast use it).
#pragma once

#include <ces/engine.hpp>
#include <ces/gaussian.hpp>
#include <ces/gaussian_mixture.hpp>
#include <ces/gaussian_nd.hpp>
#include <ces/learn.hpp>
#include <ces/multiply.hpp>
#include <ces/parallel.hpp>
#include <ces/prob.hpp>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace ces {

// A log-domain measurement model: multiply(x, log_likelihood(f)) with f returning log p(z | v).
template <class F>
struct log_likelihood_fn {
  F f;
};
template <class F>
log_likelihood_fn<std::decay_t<F>> log_likelihood(F&& f) {
  return {std::forward<F>(f)};
}

namespace detail {

// From this many values on, the likelihood is evaluated on several threads: a measurement model
// costs microseconds per value (a laser scan's beams), far more than handing work over.
inline constexpr std::size_t likelihood_parallel_items = 256;

[[noreturn]] void throw_bad_likelihood(double value, std::size_t index, bool log_domain);
[[noreturn]] void throw_impossible_reading();
// lw holds log f(v_i) (any value >= -inf, no NaN); adds log w_i, normalises in place into
// weights and returns their log normaliser (the log evidence). Throws when all are -inf.
double normalise_log_likelihoods(std::vector<double>& lw, const double* weights);

template <class T, class F>
void evaluate_log_likelihoods(const std::vector<T>& v, F& f, bool log_domain,
                              std::vector<double>& out) {
  const std::size_t n = v.size();
  out.resize(n);
  auto chunk = [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const double l = static_cast<double>(f(v[i]));
      if (log_domain) {
        if (std::isnan(l) || l == std::numeric_limits<double>::infinity())
          throw_bad_likelihood(l, i, true);
        out[i] = l;
      } else {
        if (!(l >= 0.0) || !std::isfinite(l)) throw_bad_likelihood(l, i, false);
        out[i] = std::log(l);
      }
    }
  };
  if (n < likelihood_parallel_items || threads() <= 1) {
    chunk(0, n);
    return;
  }
  using C = decltype(chunk);
  run_chunks(
      n, [](void* c, std::size_t b, std::size_t e) { (*static_cast<C*>(c))(b, e); },
      static_cast<void*>(&chunk));
}

template <class T, class F>
prob<T> multiply_by_likelihood(const prob<T>& x, F& f, bool log_domain, double* log_evidence) {
  if constexpr (std::is_same_v<T, double> &&
                std::is_same_v<std::remove_cvref_t<F>, normal_likelihood>)
    if (!log_domain && x.gaussian_form()) // the Kalman update (gaussian.hpp)
      if (auto g = gaussian_update(x, f, log_evidence))
        return prob<double>::from_gaussian(std::move(g));
  if constexpr (std::is_same_v<T, double> &&
                std::is_same_v<std::remove_cvref_t<F>, normal_likelihood>)
    if (!log_domain && x.mixture_form()) // the Kalman update per component (gaussian_mixture.hpp)
      if (auto r = mixture_update(x, f, log_evidence)) return std::move(*r);
  if constexpr (std::is_same_v<T, std::vector<double>> &&
                std::is_same_v<std::remove_cvref_t<F>, normal_likelihood_nd>)
    if (!log_domain && x.gaussian_form()) // the Kalman update (gaussian_nd.hpp)
      if (auto r = gaussian_nd_update(x, f, log_evidence)) return std::move(*r);
  std::vector<double> w;
  evaluate_log_likelihoods(x.values(), f, log_domain, w);
  const double log_z = normalise_log_likelihoods(w, x.weights_or_null());
  if (log_evidence) *log_evidence = log_z;
  if (x.is_exact()) {
    std::vector<T> v;
    std::vector<double> p;
    std::vector<std::uint32_t> kept;
    for (std::size_t i = 0; i < w.size(); ++i)
      if (w[i] > 0.0) {
        v.push_back(x.values()[i]);
        p.push_back(w[i]);
        kept.push_back(static_cast<std::uint32_t>(i));
      }
    return prob<T>::from_weighted_atoms(std::move(v), std::move(p),
                                        gather_scores(x.scores(), kept));
  }
  return resample_if_degenerate(x.values(), std::move(w), decay_scores(x.scores()));
}

template <class F, class T>
concept likelihood_of =
    std::invocable<F&, const T&> && std::convertible_to < std::invoke_result_t<F&, const T&>,
double > &&!is_prob_v<F> && !std::convertible_to<F, T>;

} // namespace detail

// Bayes rule with a likelihood f(v) = p(z | v) >= 0.
template <class T, class F>
requires detail::likelihood_of<F, T> prob<T> multiply(const prob<T>& x, F&& likelihood,
                                                      double* log_evidence = nullptr) {
  return detail::multiply_by_likelihood(x, likelihood, false, log_evidence);
}

// Bayes rule with a log likelihood f(v) = log p(z | v) (-inf: impossible).
template <class T, class F>
requires std::invocable<F&, const T&> prob<T> multiply(const prob<T>& x, log_likelihood_fn<F> model,
                                                       double* log_evidence = nullptr) {
  return detail::multiply_by_likelihood(x, model.f, true, log_evidence);
}

} // namespace ces
