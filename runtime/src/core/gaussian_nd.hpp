// Private: the node of the Gaussian form of prob<vector<double>> (design in
// include/ces/gaussian_nd.hpp), shared by gaussian_nd.cpp (nodes, draws, samples) and
// gaussian_nd_rules.cpp (the closed-form rules).
//
// A node holds the exact mean and covariance and the recipe of its N sample vectors: a draw (a
// reserved block of the random stream and the factor F with C = F F^T: sample i is m + F z_i, z_i
// the d normals i d .. i d + d - 1 of the block), a linear step A v + b of another node, or the sum
// or difference of two nodes paired by a cyclic offset. Invariants: the parameters are finite, the
// covariance symmetric (exactly: both triangles hold the same numbers) and positive semi-definite;
// a node is immutable but for its sample cache, filled under std::call_once; once filled, the node
// drops its children. A draw node whose covariance is positive definite is also its log density
// (F is then the Cholesky factor L).
#pragma once

#include <ces/gaussian_nd.hpp>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "kernels/random.hpp"

namespace ces::detail {

// A node's parameters: inside the node up to dimension 4 (mean, covariance and a 4 x 4 factor, or
// A and b), on the heap beyond. The node is neither copied nor moved, so data() stays valid.
class node_params {
public:
  node_params() = default;
  node_params(const node_params&) = delete;
  node_params& operator=(const node_params&) = delete;
  void resize(std::size_t n) {
    size_ = n;
    if (n > local_size) {
      heap_ = std::make_unique<double[]>(n);
      data_ = heap_.get();
    } else {
      std::fill(local_, local_ + n, 0.0);
    }
  }
  std::size_t size() const { return size_; }
  double* data() { return data_; }
  const double* data() const { return data_; }
  double& operator[](std::size_t i) { return data_[i]; }
  double operator[](std::size_t i) const { return data_[i]; }

private:
  static constexpr std::size_t local_size = 40;
  double local_[local_size];
  double* data_ = local_;
  std::unique_ptr<double[]> heap_;
  std::size_t size_ = 0;
};

struct gaussian_nd final : log_density<std::vector<double>> {
  enum class kind : unsigned char { draw, linear, sum, difference };
  std::size_t d = 0;    // the dimension
  std::size_t n = 0;    // the samples it stands for
  std::size_t d_in = 0; // linear: the operand's dimension
  // mean (d), covariance (d x d, row-major), then draw: F (d x d); linear: A (d x d_in), b (d, when
  // has_b). One buffer, inside the node for small dimensions.
  node_params par;
  bool has_density = false; // draw: F is the Cholesky factor of a positive definite covariance
  bool has_b = false;
  kind k = kind::draw;
  int depth = 0; // recipe steps below this node whose samples are not yet computed
  double log_norm = 0.0;
  bulk_stream stream;
  std::size_t offset = 0;
  mutable gaussian_nd_ptr a, b;
  mutable std::once_flag once;
  mutable std::atomic<bool> ready{false};
  mutable std::vector<std::vector<double>> samples;

  const double* mean() const { return par.data(); }
  const double* cov() const { return par.data() + d; }
  const double* extra() const { return par.data() + d + d * d; }
  double* mean() { return par.data(); }
  double* cov() { return par.data() + d; }
  double* extra() { return par.data() + d + d * d; }

  // log N(v; m, C) through F = L (has_density only).
  double operator()(const std::vector<double>& v) const override;
};

inline constexpr int nd_max_depth = 64;

// The factor F of a covariance (d x d, row-major) into f (d x d): the Cholesky factor L when it is
// positive definite (returns true, log_norm set to -(d log 2 pi) / 2 - sum log L_ii), else the
// eigen decomposition's V sqrt(max(lambda, 0)). Throws NORMALND's error when an eigenvalue is below
// -1e-12 max(1, max |C_ij|) and strict is set; clamps it otherwise (round-off of a closed form).
bool factor_of(const double* cov, std::size_t d, double* f, double* log_norm, bool strict);

// A fresh draw of N(mean, cov): its stream of n d normals reserved now.
gaussian_nd_ptr fresh_nd(const double* mean, const double* cov, std::size_t d, std::size_t n,
                         bool strict);
// The Gaussian prob of a node, with its density when it has one.
prob<std::vector<double>> nd_prob(gaussian_nd_ptr g);
// The operand of a new recipe step, its samples computed first when the recipe grows too deep.
gaussian_nd_ptr nd_operand(const gaussian_nd_ptr& g);
int nd_pending_depth(const gaussian_nd_ptr& g);

// The sample-wise arithmetic both forms use (one compiled copy, so the same bits): A v + b (b null:
// none), and a + b or a - b. Each checks the sizes (a ces::error).
std::vector<double> linear_value(const double* a, std::size_t rows, std::size_t cols,
                                 const double* b, const std::vector<double>& v);
std::vector<double> add_values(const std::vector<double>& a, const std::vector<double>& b,
                               bool subtract);

} // namespace ces::detail
