// The observation API (spec §1): what a program, a test or a tool can ask of a prob<T>.
#pragma once

#include <ces/gaussian.hpp>
#include <ces/gaussian_mixture.hpp>
#include <ces/prob.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <type_traits>
#include <utility>
#include <vector>

namespace ces {

namespace detail {
std::size_t draw_index(const double* weights, std::size_t n); // weights null: uniform
[[noreturn]] void throw_bad_quantile(double q);
} // namespace detail

template <class T>
requires std::is_arithmetic_v<T>
double mean(const prob<T>& x) {
  return x.expectation();
}
inline std::vector<double> mean(const prob<std::vector<double>>& x) {
  return x.expectation_vector();
}

template <class T>
requires std::is_arithmetic_v<T>
double variance(const prob<T>& x) {
  if constexpr (std::is_same_v<T, double>)
    if (x.gaussian_form()) return detail::gaussian_variance(*x.gaussian_form()); // exact
  if constexpr (std::is_same_v<T, double>)
    if (x.mixture_form()) return detail::mixture_variance(*x.mixture_form()); // exact
  const double m = x.expectation();
  double s = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d = static_cast<double>(x.values()[i]) - m;
    s += x.weight(i) * d * d;
  }
  return s;
}

template <class T>
requires std::is_arithmetic_v<T>
double stddev(const prob<T>& x) {
  return std::sqrt(variance(x));
}

// P(b): the probability that a prob<bool> is true.
inline double P(const prob<bool>& b) {
  double p = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b.values()[i]) p += b.weight(i);
  return p;
}

// mass(x, v): P(x == v).
template <class T>
requires std::equality_comparable<T>
double mass(const prob<T>& x, const std::type_identity_t<T>& v) {
  double p = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x.values()[i] == v) p += x.weight(i);
  return p;
}

// support(x): {value, probability} pairs, equal values merged, sorted where T is ordered.
template <class T>
std::vector<std::pair<T, double>> support(const prob<T>& x) {
  std::vector<T> v = x.values();
  std::vector<double> p(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) p[i] = x.weight(i);
  detail::merge_atoms(v, p);
  std::vector<std::pair<T, double>> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out.emplace_back(std::move(v[i]), p[i]);
  return out;
}

// quantile(x, q): the smallest value whose cumulative probability reaches q, q in [0, 1].
template <class T>
requires std::totally_ordered<T> T quantile(const prob<T>& x, double q) {
  if (!(q >= 0.0 && q <= 1.0)) detail::throw_bad_quantile(q);
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto& v = x.values();
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  double cum = 0.0;
  for (std::size_t i : order) {
    cum += x.weight(i);
    if (cum >= q) return v[i];
  }
  return v[order.back()];
}

// sample(x): one draw.
template <class T>
T sample(const prob<T>& x) {
  return x.values()[detail::draw_index(x.weights_or_null(), x.size())];
}

} // namespace ces
