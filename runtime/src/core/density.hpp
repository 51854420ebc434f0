// Private: density estimates of sampled values, for multiply() and truncate().
//
// kde1d is a Gaussian kernel density estimate (Silverman's bandwidth, from the weighted
// standard deviation and interquartile range and the effective sample size), binned: the
// weighted samples are linearly binned onto a grid of spacing h/4 and convolved with the
// kernel, so building it is O(N + G·L) and evaluating it O(1). Where the binned density is tiny
// (far tails, gaps between clusters) it is evaluated exactly, in log space, from the nearest
// 32 kernel centres, so log densities never underflow to -inf: Bayes updates of poorly
// overlapping distributions stay well defined.
// Nothing is sorted up front (a sort would make the estimate O(N log N), and dominate multiply's
// time): the quartiles come from a histogram and a selection in the one bin that holds each; the
// exact window of a point below or above every sample (most tail queries) is the 32 smallest or
// 16 largest samples, collected from the same histogram; a point in a gap between samples finds
// its window in the samples bucketed by cell (a counting sort, built on the first such query);
// only the responsibilities of learning, which need every centre in order, sort (within the
// cells, on their first call). The lazy parts are built under std::call_once, so concurrent
// evaluations are safe.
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
#include <limits>
#include <mutex>
#include <vector>

namespace ces::detail {

inline constexpr double neg_inf = -std::numeric_limits<double>::infinity();
inline constexpr double log_sqrt_2pi = 0.91893853320467274178; // log(sqrt(2 pi))

class kde1d {
public:
  // weights null: all equal.
  kde1d(const double* values, const double* weights, std::size_t n);
  double log_density(double x) const;
  // out[i] = log_density(x[i]).
  void log_density(const double* x, std::size_t n, double* out) const;
  // out[i] = density(x[i]) / exp(L), L = the largest log density among the x (returned; -inf
  // when every density is 0): Bayes-update weights without a log and an exp per point where the
  // binned density serves (the exact tails still go through log space). total (optional, and
  // only set when L > -inf) receives the sum of out[0..n) in index order.
  double relative_density(const double* x, std::size_t n, double* out,
                          double* total = nullptr) const;
  // The kernel responsibilities at x of the `window` nearest centres: cols receive the centres'
  // indices in the original sample order, r their normalised shares.
  void responsibilities(double x, std::uint32_t* cols, double* r) const;
  static constexpr std::size_t window = 32;
  std::size_t window_size() const { return std::min(window, values_.size()); }
  double bandwidth() const { return h_; }
  double lower() const { return lo_; }
  double upper() const { return hi_; }

private:
  double log_density_exact(double x) const;
  double log_weight(std::uint32_t i) const { return w_.empty() ? log_w_equal_ : std::log(w_[i]); }
  std::size_t cell_of(double x) const;
  double exact_terms(double x, const double* c, const double* lw, std::size_t m) const;
  double exact_below(double x) const;
  void build_cells() const;
  void build_sorted() const;
  double log_h_ = 0.0;
  double h_ = 1.0, lo_ = 0.0, hi_ = 0.0, delta_ = 1.0, inv_delta_ = 1.0, peak_ = 0.0, min_ = 0.0,
         max_ = 0.0;
  std::vector<double> grid_;
  std::vector<double> values_, w_; // original order; w_ normalised, empty when all are equal
  double log_w_equal_ = 0.0;
  std::vector<std::uint32_t> counts_; // samples per grid cell
  // Lazy: the samples bucketed by grid cell (cell c holds cell_start_[c] .. cell_start_[c+1]).
  mutable std::once_flag cells_once_;
  mutable std::vector<std::uint32_t> cell_start_, cell_index_;
  mutable std::vector<double> cell_value_;
  // The exact window of every x below all samples (the 32 smallest) and above all of them (the
  // 16 largest): centres in ascending order and their log weights. Most tail queries.
  struct exact_set {
    std::vector<double> c, lw;
  };
  exact_set below_all_, above_all_;
  // Lazy: every centre sorted (responsibilities).
  mutable std::once_flag sorted_once_;
  mutable std::vector<double> centres_, log_w_; // sorted by centre
  mutable std::vector<std::uint32_t> order_;    // sorted position -> original index
};

class kde_nd {
public:
  kde_nd(const std::vector<std::vector<double>>& values, const double* weights);
  double log_density(const std::vector<double>& x) const;

private:
  std::size_t dim_ = 0;
  std::vector<double> centres_; // row-major, one centre per row
  std::vector<double> log_w_;
  std::vector<double> inv_h2_; // 1 / (2 h_d^2)
  double log_norm_ = 0.0;
};

// log density of a prob<double> at a point: its exact density when it carries one, its
// log mass when exact, else its kernel density estimate. Build once, evaluate many times.
std::function<double(double)> log_density_of(const prob<double>& x);
std::function<double(const std::vector<double>&)>
log_density_of(const prob<std::vector<double>>& x);

double log_sum_exp(const std::vector<double>& v);

} // namespace ces::detail
