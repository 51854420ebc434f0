// Private: density estimates of sampled values, for multiply() and truncate().
//
// kde1d is a Gaussian kernel density estimate (Silverman's bandwidth, from the weighted
// standard deviation and interquartile range and the effective sample size), binned: the
// weighted samples are linearly binned onto a grid of spacing h/4 and convolved with the
// kernel, so building it is O(N + G·L) and evaluating it O(1). Where the binned density is tiny
// (far tails, gaps between clusters) it is evaluated exactly, in log space, from the nearest
// 32 kernel centres, so log densities never underflow to -inf: Bayes updates of poorly
// overlapping distributions stay well defined.
//
// kde_nd is the same for vectors: a product Gaussian kernel (Scott's bandwidth per dimension)
// over at most 256 centres (a stratified subset of the samples when there are more), evaluated
// exactly in log space.
#pragma once

#include <ces/prob.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace ces::detail {

class kde1d {
public:
  // weights null: all equal.
  kde1d(const double* values, const double* weights, std::size_t n);
  double log_density(double x) const;
  // The kernel responsibilities at x of the `window` nearest centres: cols receive the centres'
  // indices in the original sample order, r their normalised shares.
  void responsibilities(double x, std::uint32_t* cols, double* r) const;
  static constexpr std::size_t window = 32;
  std::size_t window_size() const { return std::min(window, centres_.size()); }
  double bandwidth() const { return h_; }
  double lower() const { return lo_; }
  double upper() const { return hi_; }

private:
  double log_density_exact(double x) const;
  double h_ = 1.0, lo_ = 0.0, hi_ = 0.0, delta_ = 1.0, peak_ = 0.0;
  std::vector<double> grid_;
  std::vector<double> centres_, log_w_;  // sorted by centre
  std::vector<std::uint32_t> order_;     // sorted position -> original index
};

class kde_nd {
public:
  kde_nd(const std::vector<std::vector<double>>& values, const double* weights);
  double log_density(const std::vector<double>& x) const;

private:
  std::size_t dim_ = 0;
  std::vector<double> centres_;   // row-major, one centre per row
  std::vector<double> log_w_;
  std::vector<double> inv_h2_;    // 1 / (2 h_d^2)
  double log_norm_ = 0.0;
};

// log density of a prob<double> at a point: its exact density when it carries one, its
// log mass when exact, else its kernel density estimate. Build once, evaluate many times.
std::function<double(double)> log_density_of(const prob<double>& x);
std::function<double(const std::vector<double>&)> log_density_of(
    const prob<std::vector<double>>& x);

double log_sum_exp(const std::vector<double>& v);

} // namespace ces::detail
