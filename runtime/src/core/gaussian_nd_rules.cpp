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

// Matrices of D x E, fixed-size when D and E are (Eigen unrolls them), else of capacity cap (no
// heap either way). Column-major (a row vector row-major): a row-major matrix is read as its
// transpose.
template <int D>
constexpr int max_of = D == Eigen::Dynamic ? cap : D;
template <int D, int E>
using fixed = Eigen::Matrix<double, D, E, D == 1 && E != 1 ? Eigen::RowMajor : Eigen::ColMajor,
                            max_of<D>, max_of<E>>;

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// A fresh draw of the closed-form result (mean m, covariance c) of a rule on n samples; nothing
// when it is not finite. The covariance is made exactly symmetric (the mean of both triangles).
template <class M, class C>
std::optional<prob<std::vector<double>>> fresh_result(const M& m, const C& c, std::size_t n) {
  const auto d = static_cast<std::size_t>(m.size());
  double buf_m[cap], buf_c[cap * cap];
  for (std::size_t i = 0; i < d; ++i) {
    buf_m[i] = m(static_cast<Eigen::Index>(i));
    if (!std::isfinite(buf_m[i])) return std::nullopt;
    for (std::size_t j = i; j < d; ++j) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      buf_c[i * d + j] = buf_c[j * d + i] = 0.5 * (c(ii, jj) + c(jj, ii));
      if (!std::isfinite(buf_c[i * d + j])) return std::nullopt;
    }
  }
  return nd_prob(fresh_nd(buf_m, buf_c, d, n, false));
}

template <int D>
std::optional<prob<std::vector<double>>> product(const gaussian_nd& gx, const gaussian_nd& gy) {
  using mat = fixed<D, D>;
  using col = fixed<D, 1>;
  const auto d = static_cast<Eigen::Index>(gx.d);
  const mat c1 = Eigen::Map<const mat>(gx.cov(), d, d), c2 = Eigen::Map<const mat>(gy.cov(), d, d);
  const col m1 = Eigen::Map<const col>(gx.mean(), d), m2 = Eigen::Map<const col>(gy.mean(), d);
  // N(m1, C1) N(m2, C2) is N(m, C): S = C1 + C2, C = C1 S^-1 C2, m = C2 S^-1 m1 + C1 S^-1 m2.
  const Eigen::LLT<mat> llt(c1 + c2);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const mat c = c1 * llt.solve(c2);
  const col m = c2 * llt.solve(m1) + c1 * llt.solve(m2);
  return fresh_result(m, c, gx.n);
}

template <int D, int K>
std::optional<prob<std::vector<double>>> update(const gaussian_nd& g, const normal_likelihood_nd& f,
                                                double* log_evidence) {
  const auto d = static_cast<Eigen::Index>(g.d);
  const auto k = static_cast<Eigen::Index>(f.z.size());
  const fixed<D, D> p = Eigen::Map<const fixed<D, D>>(g.cov(), d, d); // symmetric
  const fixed<D, 1> m = Eigen::Map<const fixed<D, 1>>(g.mean(), d);
  const fixed<D, K> ht = Eigen::Map<const fixed<D, K>>(f.h.data.data(), d, k); // H^T
  const fixed<K, K> r = Eigen::Map<const fixed<K, K>>(f.r.data.data(), k, k);
  // S = H P H^T + R, K = P H^T S^-1, m' = m + K (z - H m), P' = P - K H P.
  const fixed<K, D> hp = ht.transpose() * p; // H P; P H^T is its transpose
  const fixed<K, K> s = hp * ht + r;
  const Eigen::LLT<fixed<K, K>> llt(s);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const fixed<K, 1> innovation = Eigen::Map<const fixed<K, 1>>(f.z.data(), k) - ht.transpose() * m;
  const fixed<K, D> gain_t = llt.solve(hp); // K^T = S^-1 H P
  const fixed<D, 1> m_post = m + gain_t.transpose() * innovation;
  const fixed<D, D> p_post = p - gain_t.transpose() * hp;
  if (log_evidence) {
    const fixed<K, K> l = llt.matrixL();
    const fixed<K, 1> w = l.template triangularView<Eigen::Lower>().solve(innovation);
    double log_det = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) log_det += std::log(l(i, i));
    *log_evidence =
        -0.5 * static_cast<double>(k) * std::log(2.0 * M_PI) - log_det - 0.5 * w.squaredNorm();
  }
  return fresh_result(m_post, p_post, g.n);
}

template <int D>
std::optional<prob<std::vector<double>>> update_d(const gaussian_nd& g,
                                                  const normal_likelihood_nd& f, double* ev) {
  switch (f.z.size()) {
  case 1:
    return update<D, 1>(g, f, ev);
  case 2:
    return update<D, 2>(g, f, ev);
  default:
    return update<D, Eigen::Dynamic>(g, f, ev);
  }
}

// The parameters of A x + b: m = A m_x + b, C = A C_x A^T (upper triangle, mirrored).
template <int D>
void linear_fixed(const double* a, const double* gm, const double* gc, const double* b, double* m,
                  double* c) {
  using mat = Eigen::Matrix<double, D, D, Eigen::RowMajor>;
  using col = Eigen::Matrix<double, D, 1>;
  const Eigen::Map<const mat> am(a);
  col mo = am * Eigen::Map<const col>(gm);
  if (b) mo += Eigen::Map<const col>(b);
  const mat co = am * Eigen::Map<const mat>(gc) * am.transpose();
  for (int i = 0; i < D; ++i) {
    m[i] = mo(i);
    for (int j = i; j < D; ++j) c[i * D + j] = c[j * D + i] = co(i, j);
  }
}

void linear_general(const double* a, std::size_t rows, std::size_t cols, const double* gm,
                    const double* gc, const double* b, double* m, double* c) {
  for (std::size_t i = 0; i < rows; ++i) {
    double acc = 0.0;
    for (std::size_t j = 0; j < cols; ++j) acc += a[i * cols + j] * gm[j];
    m[i] = b ? acc + b[i] : acc;
  }
  std::vector<double> t(rows * cols); // A C
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = 0; j < cols; ++j) {
      double acc = 0.0;
      for (std::size_t l = 0; l < cols; ++l) acc += a[i * cols + l] * gc[l * cols + j];
      t[i * cols + j] = acc;
    }
  for (std::size_t i = 0; i < rows; ++i)
    for (std::size_t j = i; j < rows; ++j) {
      double acc = 0.0;
      for (std::size_t l = 0; l < cols; ++l) acc += t[i * cols + l] * a[j * cols + l];
      c[i * rows + j] = c[j * rows + i] = acc;
    }
}

void linear_params(const double* a, std::size_t rows, std::size_t cols, const double* gm,
                   const double* gc, const double* b, double* m, double* c) {
  if (rows == cols && rows == 2) return linear_fixed<2>(a, gm, gc, b, m, c);
  if (rows == cols && rows == 3) return linear_fixed<3>(a, gm, gc, b, m, c);
  if (rows == cols && rows == 4) return linear_fixed<4>(a, gm, gc, b, m, c);
  linear_general(a, rows, cols, gm, gc, b, m, c);
}

} // namespace

// The dimensions most filters have (2 to 4, readings of 1 or 2) run on fixed-size matrices.
std::optional<prob<std::vector<double>>> gaussian_nd_multiply(const prob<std::vector<double>>& x,
                                                              const prob<std::vector<double>>& y) {
  const gaussian_nd_ptr& gx = x.gaussian_form();
  const gaussian_nd_ptr& gy = y.gaussian_form();
  if (!gx || !gy || gx->d != gy->d || gx->d > static_cast<std::size_t>(cap)) return std::nullopt;
  switch (gx->d) {
  case 2:
    return product<2>(*gx, *gy);
  case 3:
    return product<3>(*gx, *gy);
  case 4:
    return product<4>(*gx, *gy);
  default:
    return product<Eigen::Dynamic>(*gx, *gy);
  }
}

std::optional<prob<std::vector<double>>> gaussian_nd_update(const prob<std::vector<double>>& x,
                                                            const normal_likelihood_nd& f,
                                                            double* log_evidence) {
  const gaussian_nd_ptr& g = x.gaussian_form();
  if (!g || g->d != f.h.cols || g->d > static_cast<std::size_t>(cap) ||
      f.z.size() > static_cast<std::size_t>(cap))
    return std::nullopt;
  switch (g->d) {
  case 2:
    return update_d<2>(*g, f, log_evidence);
  case 3:
    return update_d<3>(*g, f, log_evidence);
  case 4:
    return update_d<4>(*g, f, log_evidence);
  default:
    return update<Eigen::Dynamic, Eigen::Dynamic>(*g, f, log_evidence);
  }
}

} // namespace detail

prob<std::vector<double>> linear_step(const matrix& a, const prob<std::vector<double>>& x,
                                      const std::vector<double>& b) {
  if (!b.empty() && b.size() != a.rows)
    throw error(
        fmt::format("linear_step(A, x, b): b has {} elements, A has {} rows", b.size(), a.rows));
  if (a.rows == 0 || a.cols == 0) throw error("linear_step(A, x, b): A is empty");
  if (!detail::all_finite(b))
    throw error("linear_step(A, x, b): b has an entry that is not finite");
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
    detail::linear_params(a.data.data(), rows, cols, g->mean(), g->cov(), bp, m, c);
    bool ok = true;
    for (std::size_t i = 0; i < rows * rows; ++i) ok = ok && std::isfinite(c[i]);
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
  if (!detail::all_finite(z))
    throw error("normal_likelihood_nd(z, H, R): z has an entry that is not finite");
  if (h.rows != k || h.cols == 0)
    throw error(fmt::format("normal_likelihood_nd(z, H, R): H is {} x {}, z has {} elements",
                            h.rows, h.cols, k));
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
