// The Gaussian form of prob<std::vector<double>> (docs/language.md §3.7, docs/runtime.md "The
// Gaussian form").
//
// Design overview
// ---------------
// NORMALND(m, C) returns a prob<vector<double>> that holds N(m, C) as its parameters (mean vector,
// covariance) instead of N drawn vectors, as NORMAL1D does for prob<double> (gaussian.hpp). The
// operations whose result is again Gaussian compute it in closed form:
//   * linear_step(A, x, b), A * x   A x + b (A a `matrix`, b a vector or empty for 0);
//   * x + y, x - y               of two Gaussians (independent draws, as every type-I operand);
//   * multiply(x, y)             of two Gaussians of one dimension;
//   * multiply(x, f)             f a normal_likelihood_nd(z, H, R): the Kalman update, with the
//                                reading's log evidence through multiply(x, f, &log_evidence).
// Every other operation reads values(), which computes the N sample vectors once, and continues
// on them as before; linear_step, +, - and normal_likelihood_nd work on any prob<vector<double>>
// (sample-wise, or reweighting the samples).
//
// The samples are the ones the eager operations would have produced, bit for bit: NORMALND
// reserves its block of the counter-based random stream when it is called (both forms draw its
// d * N normals with the bulk draw), linear_step, + and - record the same sample-wise arithmetic
// (one compiled function each, used by the eager and the lazy path), and x + y draws its cyclic
// pairing offset when it is written. config().parametric = false (or CES_PARAMETRIC=0) makes
// NORMALND sample eagerly: the sampled reference.
//
// Eigen is used inside core/gaussian_nd.cpp and gaussian_nd_rules.cpp only; this header is light.
#pragma once

#include <ces/prob.hpp>

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <vector>

namespace ces {

// A dense row-major matrix of doubles: element (i, j) is data[i * cols + j].
struct matrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> data;
  matrix() = default;
  // rows x cols from row-major values (rows * cols of them, all finite).
  matrix(std::size_t rows, std::size_t cols, std::vector<double> values);
  // {{a, b}, {c, d}}: one braced list per row, all of one length.
  matrix(std::initializer_list<std::initializer_list<double>> rows);
  double operator()(std::size_t i, std::size_t j) const { return data[i * cols + j]; }
  static matrix identity(std::size_t n);
};

inline bool is_gaussian(const prob<std::vector<double>>& x) {
  return x.gaussian_form() != nullptr;
}

// A x + b on every value of x (b empty: 0). Exact on a Gaussian x: N(A m + b, A C A^T). (Not
// `linear`: that name is the approximator kind, approximator.hpp.)
prob<std::vector<double>> linear_step(const matrix& a, const prob<std::vector<double>>& x,
                                      const std::vector<double>& b = {});
// A * x is linear_step(A, x).
prob<std::vector<double>> operator*(const matrix& a, const prob<std::vector<double>>& x);

// Elementwise sum and difference of independent draws of x and y (vectors of one size). Exact on
// two Gaussians: N(m1 +- m2, C1 + C2).
prob<std::vector<double>> operator+(const prob<std::vector<double>>& x,
                                    const prob<std::vector<double>>& y);
prob<std::vector<double>> operator-(const prob<std::vector<double>>& x,
                                    const prob<std::vector<double>>& y);

// The covariance matrix of x (d x d, rows as vectors): exact for a Gaussian, else the weighted
// sample covariance about the mean.
std::vector<std::vector<double>> covariance(const prob<std::vector<double>>& x);

// p(z | v) = N(z; H v, R): a linear-Gaussian measurement model of a vector state for
// multiply(x, f). On a Gaussian x the product is exact (the Kalman update); on any other x it is
// an ordinary likelihood.
struct normal_likelihood_nd {
  std::vector<double> z; // the reading, m values
  matrix h;              // m x d
  matrix r;              // m x m, symmetric positive definite
  normal_likelihood_nd(std::vector<double> z, matrix h, matrix r);
  double operator()(const std::vector<double>& v) const;
  double log_density(const std::vector<double>& v) const; // log N(z; H v, R)

private:
  std::vector<double> lower_; // Cholesky factor of R, row-major
  double log_norm_ = 0.0;     // -(m log 2 pi) / 2 - sum log L_ii
};

namespace detail {

// NORMALND's two halves (library.cpp checks the arguments): mean (d), covariance (d x d,
// row-major, symmetric). Throws the NORMALND error when it is not positive semi-definite.
prob<std::vector<double>> normal_nd(const std::vector<double>& mean, std::vector<double> cov);

// multiply(x, y) of two Gaussians of one dimension, exactly; nothing when a rule does not apply.
std::optional<prob<std::vector<double>>> gaussian_nd_multiply(const prob<std::vector<double>>& x,
                                                              const prob<std::vector<double>>& y);
// multiply(x, f) on a Gaussian x, exactly; log_evidence (optional) receives log N(z; H m, H C H^T
// + R). Nothing when x is not a Gaussian: likelihood.hpp reweights samples.
std::optional<prob<std::vector<double>>> gaussian_nd_update(const prob<std::vector<double>>& x,
                                                            const normal_likelihood_nd& f,
                                                            double* log_evidence);

// For snapshots (replay.hpp): the parameters, and a Gaussian restored with its parameters and the
// samples the recorded run had (with its density when with_density and positive definite).
std::vector<double> gaussian_nd_covariance(const gaussian_nd& g); // row-major
bool gaussian_nd_has_density(const gaussian_nd& g);
prob<std::vector<double>> gaussian_nd_restored(const std::vector<double>& mean,
                                               const std::vector<double>& cov,
                                               std::vector<std::vector<double>> samples,
                                               bool with_density);

} // namespace detail

} // namespace ces
