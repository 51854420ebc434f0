// The Gaussian form of prob<vector<double>>: nodes, their draws and samples, NORMALND's two
// halves (design in include/ces/gaussian_nd.hpp, the node in core/gaussian_nd.hpp).
//
// Both forms of NORMALND draw the same way: the d N normals of one bulk draw (reserve_normal, then
// draw_normal_on, core/draws.hpp), sample i being m + F z_i with z_i normals i d .. i d + d - 1,
// computed by draw_samples below. The eager form calls it at once, the Gaussian form when its
// values are first read: the stream is counter-based, so the words are the same either way.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/gaussian.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/draws.hpp"
#include "core/gaussian_nd.hpp"

namespace ces {
namespace detail {
namespace {

constexpr double neg_inf = -std::numeric_limits<double>::infinity();

// Covariances up to this dimension are factored in fixed-capacity matrices (no heap).
constexpr int small_dim = 8;

template <class M>
bool factor_in(const double* cov, std::size_t d, double* f, double* log_norm, bool strict) {
  const auto n = static_cast<Eigen::Index>(d);
  M c(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) c(i, j) = cov[i * n + j];
  Eigen::LLT<M> llt(c);
  if (llt.info() == Eigen::Success) {
    const M l = llt.matrixL();
    double s = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) s += std::log(l(i, i));
    *log_norm = -0.5 * static_cast<double>(d) * std::log(2.0 * M_PI) - s;
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) f[i * n + j] = l(i, j);
    return true;
  }
  // Singular but positive semi-definite: sample through the eigen decomposition; no density.
  Eigen::SelfAdjointEigenSolver<M> eig(c);
  const double scale = std::max(1.0, c.cwiseAbs().maxCoeff());
  if (strict && eig.eigenvalues().minCoeff() < -1e-12 * scale)
    throw error(
        fmt::format("NORMALND: the covariance is not positive semi-definite (eigenvalue {})",
                    eig.eigenvalues().minCoeff()));
  const M v = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) f[i * n + j] = v(i, j);
  return false;
}

// The samples of a draw: out[i] = m + F z_i.
void draw_samples(const gaussian_nd& g, std::vector<std::vector<double>>& out) {
  const std::size_t d = g.d;
  std::vector<double> z(g.n * d);
  draw_normal_on(g.stream, z.data(), z.size(), 0.0, 1.0);
  out.assign(g.n, std::vector<double>(d));
  const double* m = g.mean();
  const double* f = g.extra();
  for (std::size_t i = 0; i < g.n; ++i) {
    const double* zi = z.data() + i * d;
    double* o = out[i].data();
    for (std::size_t r = 0; r < d; ++r) {
      double acc = 0.0;
      for (std::size_t c = 0; c < d; ++c) acc += f[r * d + c] * zi[c];
      o[r] = m[r] + acc;
    }
  }
}

void compute(const gaussian_nd& g) {
  std::vector<std::vector<double>> out;
  switch (g.k) {
  case gaussian_nd::kind::draw:
    draw_samples(g, out);
    break;
  case gaussian_nd::kind::linear: {
    const auto& in = gaussian_nd_values(*g.a);
    const double* a = g.extra();
    const double* b = g.has_b ? a + g.d * g.d_in : nullptr;
    out.reserve(g.n);
    for (const auto& v : in) out.push_back(linear_value(a, g.d, g.d_in, b, v));
    break;
  }
  case gaussian_nd::kind::sum:
  case gaussian_nd::kind::difference: {
    // ops.hpp's combine: out[k] = x[k] o y[(k + off) mod n], in its two straight loops.
    const auto& x = gaussian_nd_values(*g.a);
    const auto& y = gaussian_nd_values(*g.b);
    const bool sub = g.k == gaussian_nd::kind::difference;
    const std::size_t first = g.n - g.offset;
    out.reserve(g.n);
    for (std::size_t k = 0; k < first; ++k) out.push_back(add_values(x[k], y[k + g.offset], sub));
    for (std::size_t k = first; k < g.n; ++k) out.push_back(add_values(x[k], y[k - first], sub));
    break;
  }
  }
  g.samples = std::move(out);
  g.a.reset();
  g.b.reset();
  g.ready.store(true, std::memory_order_release);
}

} // namespace

double gaussian_nd::operator()(const std::vector<double>& v) const {
  if (v.size() != d) return neg_inf;
  // z = L^-1 (v - m) by forward substitution.
  const double* l = extra();
  const double* m = mean();
  double z_small[small_dim];
  std::vector<double> z_big(d > small_dim ? d : 0);
  double* z = d > small_dim ? z_big.data() : z_small;
  double q = 0.0;
  for (std::size_t i = 0; i < d; ++i) {
    double s = v[i] - m[i];
    for (std::size_t j = 0; j < i; ++j) s -= l[i * d + j] * z[j];
    z[i] = s / l[i * d + i];
    q += z[i] * z[i];
  }
  return log_norm - 0.5 * q;
}

bool factor_of(const double* cov, std::size_t d, double* f, double* log_norm, bool strict) {
  using small =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, small_dim, small_dim>;
  // Fixed sizes for the dimensions most filters have (Eigen unrolls them).
  if (d == 2) return factor_in<Eigen::Matrix2d>(cov, d, f, log_norm, strict);
  if (d == 3) return factor_in<Eigen::Matrix3d>(cov, d, f, log_norm, strict);
  if (d == 4) return factor_in<Eigen::Matrix4d>(cov, d, f, log_norm, strict);
  if (d <= small_dim) return factor_in<small>(cov, d, f, log_norm, strict);
  return factor_in<Eigen::MatrixXd>(cov, d, f, log_norm, strict);
}

gaussian_nd_ptr fresh_nd(const double* mean, const double* cov, std::size_t d, std::size_t n,
                         bool strict) {
  auto g = std::make_shared<gaussian_nd>();
  g->d = d;
  g->n = n;
  g->k = gaussian_nd::kind::draw;
  g->par.resize(d + 2 * d * d);
  std::copy(mean, mean + d, g->mean());
  std::copy(cov, cov + d * d, g->cov());
  g->has_density = factor_of(cov, d, g->extra(), &g->log_norm, strict);
  g->stream = reserve_normal(n * d);
  return g;
}

prob<std::vector<double>> nd_prob(gaussian_nd_ptr g) {
  if (!g->has_density) return prob<std::vector<double>>::from_gaussian(std::move(g));
  density_ptr<std::vector<double>> dens(
      g, static_cast<const log_density<std::vector<double>>*>(g.get()));
  return prob<std::vector<double>>::from_gaussian(std::move(g), std::move(dens));
}

int nd_pending_depth(const gaussian_nd_ptr& g) {
  return g->ready.load(std::memory_order_acquire) ? 0 : g->depth;
}

gaussian_nd_ptr nd_operand(const gaussian_nd_ptr& g) {
  if (nd_pending_depth(g) >= nd_max_depth) (void)gaussian_nd_values(*g);
  return g;
}

std::vector<double> linear_value(const double* a, std::size_t rows, std::size_t cols,
                                 const double* b, const std::vector<double>& v) {
  if (v.size() != cols)
    throw error(fmt::format("linear_step(A, x, b): a value of x has {} elements, A has {} columns",
                            v.size(), cols));
  std::vector<double> out(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    double acc = 0.0;
    for (std::size_t c = 0; c < cols; ++c) acc += a[r * cols + c] * v[c];
    out[r] = b ? acc + b[r] : acc;
  }
  return out;
}

std::vector<double> add_values(const std::vector<double>& a, const std::vector<double>& b,
                               bool subtract) {
  if (a.size() != b.size())
    throw error(fmt::format("prob<vector<double>> {} needs vectors of one size ({} and {})",
                            subtract ? "-" : "+", a.size(), b.size()));
  std::vector<double> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = subtract ? a[i] - b[i] : a[i] + b[i];
  return out;
}

const std::vector<std::vector<double>>& gaussian_nd_values(const gaussian_nd& g) {
  std::call_once(g.once, [&g] { compute(g); });
  return g.samples;
}
std::size_t gaussian_nd_size(const gaussian_nd& g) {
  return g.n;
}
std::vector<double> gaussian_nd_mean(const gaussian_nd& g) {
  return {g.mean(), g.mean() + g.d};
}
std::vector<double> gaussian_nd_covariance(const gaussian_nd& g) {
  return {g.cov(), g.cov() + g.d * g.d};
}
bool gaussian_nd_has_density(const gaussian_nd& g) {
  return g.has_density;
}

prob<std::vector<double>> gaussian_nd_restored(const std::vector<double>& mean,
                                               const std::vector<double>& cov,
                                               std::vector<std::vector<double>> samples,
                                               bool with_density) {
  const std::size_t d = mean.size();
  if (d == 0 || cov.size() != d * d || samples.empty())
    throw error("a snapshot's Gaussian prob<vector<double>> is malformed");
  auto g = std::make_shared<gaussian_nd>();
  g->d = d;
  g->n = samples.size();
  g->k = gaussian_nd::kind::draw;
  g->par.resize(d + 2 * d * d);
  std::copy(mean.begin(), mean.end(), g->mean());
  std::copy(cov.begin(), cov.end(), g->cov());
  // The factor from the covariance as every node computes it: the same density, bit for bit.
  g->has_density = factor_of(g->cov(), d, g->extra(), &g->log_norm, false) && with_density;
  g->samples = std::move(samples);
  std::call_once(g->once, [] {}); // the samples are there: nothing left to compute
  g->ready = true;
  return nd_prob(std::move(g));
}

prob<std::vector<double>> normal_nd(const std::vector<double>& mean, std::vector<double> cov) {
  const std::size_t n = sample_count();
  gaussian_nd_ptr g = fresh_nd(mean.data(), cov.data(), mean.size(), n, true);
  if (parametric_enabled()) return nd_prob(std::move(g));
  // Eager: the same samples now; the node is only the density.
  std::vector<std::vector<double>> out;
  draw_samples(*g, out);
  density_ptr<std::vector<double>> dens;
  if (g->has_density) dens = density_ptr<std::vector<double>>(g, g.get());
  return prob<std::vector<double>>::from_samples(std::move(out), {}, std::move(dens));
}

} // namespace detail

matrix::matrix(std::size_t r, std::size_t c, std::vector<double> values)
    : rows(r), cols(c), data(std::move(values)) {
  if (data.size() != rows * cols)
    throw error(fmt::format("matrix({}, {}, values): {} values, not {}", rows, cols, data.size(),
                            rows * cols));
  for (double v : data)
    if (!std::isfinite(v)) throw error(fmt::format("matrix: the entry {} is not finite", v));
}

matrix::matrix(std::initializer_list<std::initializer_list<double>> list) {
  rows = list.size();
  cols = rows ? list.begin()->size() : 0;
  data.reserve(rows * cols);
  std::size_t i = 0;
  for (const auto& row : list) {
    if (row.size() != cols)
      throw error(fmt::format("matrix: row {} has {} entries, row 0 has {}", i, row.size(), cols));
    for (double v : row) {
      if (!std::isfinite(v)) throw error(fmt::format("matrix: the entry {} is not finite", v));
      data.push_back(v);
    }
    ++i;
  }
}

matrix matrix::identity(std::size_t n) {
  std::vector<double> v(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) v[i * n + i] = 1.0;
  return matrix(n, n, std::move(v));
}

std::vector<std::vector<double>> covariance(const prob<std::vector<double>>& x) {
  if (const auto& g = x.gaussian_form()) {
    const std::size_t d = g->d;
    std::vector<std::vector<double>> c(d);
    for (std::size_t i = 0; i < d; ++i) c[i].assign(g->cov() + i * d, g->cov() + (i + 1) * d);
    return c;
  }
  const std::vector<double> m = x.expectation_vector();
  const std::size_t d = m.size();
  std::vector<std::vector<double>> c(d, std::vector<double>(d, 0.0));
  const auto& v = x.values();
  for (std::size_t k = 0; k < v.size(); ++k) {
    const double w = x.weight(k);
    for (std::size_t i = 0; i < d; ++i)
      for (std::size_t j = 0; j < d; ++j) c[i][j] += w * (v[k][i] - m[i]) * (v[k][j] - m[j]);
  }
  return c;
}

} // namespace ces
