// The closed-form rules of the Gaussian form of prob<vector<double>> and their sampled fallbacks
// (design in include/ces/gaussian_nd.hpp, the node in core/gaussian_nd.hpp).
//
// Each rule writes its result's mean and covariance straight into the new node's one buffer:
// a rule costs the node, that buffer and the arithmetic (small matrices live on the stack, in
// fixed-capacity Eigen matrices up to dimension 8). Covariances are kept exactly symmetric (the
// upper triangle computed, mirrored). Where a rule does not apply (an operand not a Gaussian,
// sizes that differ, a result that is not finite) the operation runs on values() as before.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/gaussian.hpp>
#include <ces/ops.hpp>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include <cmath>

#include "core/gaussian_nd.hpp"

namespace ces {
namespace detail {
namespace {

constexpr int cap = 8;
using mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, cap, cap>;
using col = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, cap, 1>;
using row_map = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                               Eigen::RowMajor>>;
using vec_map = Eigen::Map<const Eigen::VectorXd>;

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// A fresh draw of the closed-form result (mean m, covariance c) of a rule on n samples; nothing
// when it is not finite.
template <class M, class C>
std::optional<prob<std::vector<double>>> fresh_result(const M& m, C& c, std::size_t n) {
  const auto d = static_cast<std::size_t>(m.size());
  double buf_m[cap], buf_c[cap * cap];
  if (d > static_cast<std::size_t>(cap)) return std::nullopt; // the caller checked
  for (std::size_t i = 0; i < d; ++i) {
    buf_m[i] = m(static_cast<Eigen::Index>(i));
    for (std::size_t j = i; j < d; ++j) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      buf_c[i * d + j] = buf_c[j * d + i] = 0.5 * (c(ii, jj) + c(jj, ii));
    }
  }
  for (std::size_t i = 0; i < d; ++i)
    if (!std::isfinite(buf_m[i])) return std::nullopt;
  for (std::size_t i = 0; i < d * d; ++i)
    if (!std::isfinite(buf_c[i])) return std::nullopt;
  return nd_prob(fresh_nd(buf_m, buf_c, d, n, false));
}

} // namespace

std::optional<prob<std::vector<double>>> gaussian_nd_multiply(const prob<std::vector<double>>& x,
                                                              const prob<std::vector<double>>& y) {
  const gaussian_nd_ptr& gx = x.gaussian_form();
  const gaussian_nd_ptr& gy = y.gaussian_form();
  if (!gx || !gy || gx->d != gy->d || gx->d > static_cast<std::size_t>(cap)) return std::nullopt;
  const auto d = static_cast<Eigen::Index>(gx->d);
  const mat c1 = row_map(gx->cov(), d, d), c2 = row_map(gy->cov(), d, d);
  const col m1 = vec_map(gx->mean(), d), m2 = vec_map(gy->mean(), d);
  // N(m1, C1) N(m2, C2) is N(m, C): S = C1 + C2, C = C1 S^-1 C2, m = C2 S^-1 m1 + C1 S^-1 m2.
  const mat s = c1 + c2;
  Eigen::LLT<mat> llt(s);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const mat s_inv_c2 = llt.solve(c2);
  const mat c = c1 * s_inv_c2;
  const col m = c2 * llt.solve(m1) + c1 * llt.solve(m2);
  return fresh_result(m, c, gx->n);
}

std::optional<prob<std::vector<double>>>
gaussian_nd_update(const prob<std::vector<double>>& x, const normal_likelihood_nd& f,
                   double* log_evidence) {
  const gaussian_nd_ptr& g = x.gaussian_form();
  if (!g || g->d != f.h.cols || g->d > static_cast<std::size_t>(cap) ||
      f.z.size() > static_cast<std::size_t>(cap))
    return std::nullopt;
  const auto d = static_cast<Eigen::Index>(g->d);
  const auto k = static_cast<Eigen::Index>(f.z.size());
  const mat p = row_map(g->cov(), d, d);
  const col m = vec_map(g->mean(), d);
  const mat h = row_map(f.h.data.data(), k, d);
  const mat r = row_map(f.r.data.data(), k, k);
  // S = H P H^T + R, K = P H^T S^-1, m' = m + K (z - H m), P' = P - K H P.
  const mat hp = h * p; // H P (k x d); P H^T is its transpose
  const mat s = hp * h.transpose() + r;
  Eigen::LLT<mat> llt(s);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const col innovation = vec_map(f.z.data(), k) - h * m;
  const mat gain_t = llt.solve(hp); // K^T = S^-1 H P
  const col m_post = m + gain_t.transpose() * innovation;
  const mat p_post = p - gain_t.transpose() * hp;
  if (log_evidence) {
    const mat l = llt.matrixL();
    const col w = l.triangularView<Eigen::Lower>().solve(innovation);
    double log_det = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) log_det += std::log(l(i, i));
    *log_evidence = -0.5 * static_cast<double>(k) * std::log(2.0 * M_PI) - log_det -
                    0.5 * w.squaredNorm();
  }
  return fresh_result(m_post, p_post, g->n);
}

} // namespace detail

prob<std::vector<double>> linear_step(const matrix& a, const prob<std::vector<double>>& x,
                                 const std::vector<double>& b) {
  if (!b.empty() && b.size() != a.rows)
    throw error(fmt::format("linear_step(A, x, b): b has {} elements, A has {} rows", b.size(), a.rows));
  if (a.rows == 0 || a.cols == 0) throw error("linear_step(A, x, b): A is empty");
  if (!detail::all_finite(b)) throw error("linear_step(A, x, b): b has an entry that is not finite");
  const double* bp = b.empty() ? nullptr : b.data();
  if (const detail::gaussian_nd_ptr& g = x.gaussian_form(); g && g->d == a.cols) {
    const std::size_t rows = a.rows, cols = a.cols;
    auto r = std::make_shared<detail::gaussian_nd>();
    r->d = rows;
    r->n = g->n;
    r->d_in = cols;
    r->k = detail::gaussian_nd::kind::linear;
    r->has_b = bp != nullptr;
    r->par.resize(rows + rows * rows + rows * cols + (bp ? rows : 0));
    double* m = r->mean();
    double* c = r->cov();
    const double* gm = g->mean();
    const double* gc = g->cov();
    // mean A m + b (the order of linear_value's sum); covariance (A C) A^T, upper triangle.
    for (std::size_t i = 0; i < rows; ++i) {
      double acc = 0.0;
      for (std::size_t j = 0; j < cols; ++j) acc += a.data[i * cols + j] * gm[j];
      m[i] = bp ? acc + bp[i] : acc;
    }
    double t_small[64];
    std::vector<double> t_big(rows * cols > 64 ? rows * cols : 0);
    double* t = rows * cols > 64 ? t_big.data() : t_small;
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = 0; j < cols; ++j) {
        double acc = 0.0;
        for (std::size_t l = 0; l < cols; ++l) acc += a.data[i * cols + l] * gc[l * cols + j];
        t[i * cols + j] = acc;
      }
    bool ok = true;
    for (std::size_t i = 0; i < rows; ++i)
      for (std::size_t j = i; j < rows; ++j) {
        double acc = 0.0;
        for (std::size_t l = 0; l < cols; ++l) acc += t[i * cols + l] * a.data[j * cols + l];
        c[i * rows + j] = c[j * rows + i] = acc;
        ok = ok && std::isfinite(acc);
      }
    for (std::size_t i = 0; i < rows; ++i) ok = ok && std::isfinite(m[i]);
    if (ok) {
      std::copy(a.data.begin(), a.data.end(), r->extra());
      if (bp) std::copy(bp, bp + rows, r->extra() + rows * cols);
      r->a = detail::nd_operand(g);
      r->depth = detail::nd_pending_depth(r->a) + 1;
      return prob<std::vector<double>>::from_gaussian(std::move(r)); // a map drops the density
    }
  }
  return detail::map(x, [&a, bp](const std::vector<double>& v) {
    return detail::linear_value(a.data.data(), a.rows, a.cols, bp, v);
  });
}

prob<std::vector<double>> operator*(const matrix& a, const prob<std::vector<double>>& x) {
  return linear_step(a, x);
}

namespace {

prob<std::vector<double>> add_or_subtract(const prob<std::vector<double>>& x,
                                          const prob<std::vector<double>>& y, bool sub) {
  const detail::gaussian_nd_ptr& gx = x.gaussian_form();
  const detail::gaussian_nd_ptr& gy = y.gaussian_form();
  // The joint-draw engine pairs two sampled sources of N = sample_count() samples linearly: x at
  // offset 0, y at 1 + uniform_index(N - 1) (engine.cpp's plan_samples).
  const std::size_t n = detail::sample_count();
  if (gx && gy && gx->d == gy->d && gx->n == n && gy->n == n && n >= 2) {
    const std::size_t d = gx->d;
    auto r = std::make_shared<detail::gaussian_nd>();
    r->d = d;
    r->n = n;
    r->k = sub ? detail::gaussian_nd::kind::difference : detail::gaussian_nd::kind::sum;
    r->par.resize(d + d * d);
    bool ok = true;
    for (std::size_t i = 0; i < d + d * d; ++i) {
      r->par[i] = i < d && sub ? gx->par[i] - gy->par[i] : gx->par[i] + gy->par[i];
      ok = ok && std::isfinite(r->par[i]);
    }
    if (ok) {
      r->offset = static_cast<std::size_t>(1 + detail::uniform_index(n - 1));
      r->a = detail::nd_operand(gx);
      r->b = detail::nd_operand(gy);
      r->depth = std::max(detail::nd_pending_depth(r->a), detail::nd_pending_depth(r->b)) + 1;
      return prob<std::vector<double>>::from_gaussian(std::move(r));
    }
  }
  return detail::combine(x, y, [sub](const std::vector<double>& a, const std::vector<double>& b) {
    return detail::add_values(a, b, sub);
  });
}

} // namespace

prob<std::vector<double>> operator+(const prob<std::vector<double>>& x,
                                    const prob<std::vector<double>>& y) {
  return add_or_subtract(x, y, false);
}
prob<std::vector<double>> operator-(const prob<std::vector<double>>& x,
                                    const prob<std::vector<double>>& y) {
  return add_or_subtract(x, y, true);
}

normal_likelihood_nd::normal_likelihood_nd(std::vector<double> z_, matrix h_, matrix r_)
    : z(std::move(z_)), h(std::move(h_)), r(std::move(r_)) {
  const std::size_t k = z.size();
  if (k == 0) throw error("normal_likelihood_nd(z, H, R): the reading z is empty");
  if (!detail::all_finite(z)) throw error("normal_likelihood_nd(z, H, R): z has an entry that is not finite");
  if (h.rows != k || h.cols == 0)
    throw error(fmt::format("normal_likelihood_nd(z, H, R): H is {} x {}, z has {} elements", h.rows,
                            h.cols, k));
  if (r.rows != k || r.cols != k)
    throw error(fmt::format("normal_likelihood_nd(z, H, R): R is {} x {}, not {} x {}", r.rows,
                            r.cols, k, k));
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (std::abs(r(i, j) - r(j, i)) > 1e-9 * std::max(1.0, std::abs(r(i, j))))
        throw error("normal_likelihood_nd(z, H, R): R is not symmetric");
  lower_.resize(k * k);
  if (!detail::factor_of(r.data.data(), k, lower_.data(), &log_norm_, false))
    throw error("normal_likelihood_nd(z, H, R): R is not positive definite");
}

double normal_likelihood_nd::log_density(const std::vector<double>& v) const {
  const std::size_t k = z.size(), d = h.cols;
  if (v.size() != d)
    throw error(fmt::format("normal_likelihood_nd: a value has {} elements, H has {} columns",
                            v.size(), d));
  // e = z - H v; q = |L^-1 e|^2 by forward substitution.
  double w_small[8];
  std::vector<double> w_big(k > 8 ? k : 0);
  double* w = k > 8 ? w_big.data() : w_small;
  double q = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    double e = z[i];
    for (std::size_t j = 0; j < d; ++j) e -= h.data[i * d + j] * v[j];
    for (std::size_t j = 0; j < i; ++j) e -= lower_[i * k + j] * w[j];
    w[i] = e / lower_[i * k + i];
    q += w[i] * w[i];
  }
  return log_norm_ - 0.5 * q;
}

double normal_likelihood_nd::operator()(const std::vector<double>& v) const {
  return std::exp(log_density(v));
}

} // namespace ces
