// The Gaussian form of prob<double> (design in include/ces/gaussian.hpp).
//
// A gaussian node holds the exact mean and variance and the recipe of its N samples: a draw (a
// reserved block of the random stream, as NORMAL1D's eager bulk draw reserves it), an affine map
// of another node, or the sum or difference of two nodes paired by a cyclic offset (the offset
// type-I's joint-draw engine would have drawn, drawn when the operation is written). The samples
// are computed once, on the first values(), by the same arithmetic, in the same order per sample,
// as the eager operations: so they are bit-identical to what the program computed before the
// parametric form existed. Invariants: a node's parameters are finite with variance > 0; a node
// is immutable except for its sample cache, filled under std::call_once (so a prob may be read
// from several threads); once filled, the node drops its children (recipes do not pile up).
// Recipes are at most max_depth deep: a deeper one has its operand's samples computed first, so
// computing samples never recurses far and costs at most max_depth * N per materialisation.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/gaussian.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>

#include "core/draws.hpp"

namespace ces {
namespace detail {

// A node is also the log density of N(mean, variance), which the nodes that keep a density
// (NORMAL1D's, multiply's) hand out through an aliasing pointer: one allocation for both.
struct gaussian final : log_density<double> {
  enum class kind : unsigned char { draw, affine, sum, difference };
  double mean = 0.0;
  double variance = 0.0;
  double log_norm = 0.0; // -log(2 pi variance) / 2
  std::size_t n = 0;
  int depth = 0; // recipe steps below this node whose samples are not yet computed
  kind k = kind::draw;
  // draw: N(draw_mean, draw_sd^2) from the reserved words
  bulk_stream stream;
  double draw_mean = 0.0, draw_sd = 0.0;
  // affine: op(a, c); sum / difference: a[k] +- b[(k + offset) mod n]
  affine_op op = affine_op::none;
  double c = 0.0;
  std::size_t offset = 0;
  mutable gaussian_ptr a, b;
  mutable std::once_flag once;
  mutable std::atomic<bool> ready{false};
  mutable std::vector<double> samples;

  // library.cpp's NORMAL1D density, the same expression (so the same bits).
  double operator()(const double& v) const override {
    return log_norm - 0.5 * (v - mean) * (v - mean) / variance;
  }
  void evaluate(const double* v, std::size_t count, double* out) const override {
    for (std::size_t i = 0; i < count; ++i)
      out[i] = log_norm - 0.5 * (v[i] - mean) * (v[i] - mean) / variance;
  }
};

namespace {

constexpr int max_depth = 64;

// The sample-wise arithmetic of ops.hpp's map for each affine operation.
double apply(affine_op op, double v, double c) {
  switch (op) {
  case affine_op::add:
    return v + c;
  case affine_op::sub:
    return v - c;
  case affine_op::rsub:
    return c - v;
  case affine_op::mul:
    return v * c;
  case affine_op::div:
    return v / c;
  case affine_op::neg:
    return -v;
  case affine_op::pos:
  case affine_op::none:
    break;
  }
  return v;
}

void compute(const gaussian& g) {
  std::vector<double> out(g.n);
  switch (g.k) {
  case gaussian::kind::draw:
    draw_normal_on(g.stream, out.data(), g.n, g.draw_mean, g.draw_sd);
    break;
  case gaussian::kind::affine: {
    const auto& in = gaussian_values(*g.a);
    for (std::size_t i = 0; i < g.n; ++i) out[i] = apply(g.op, in[i], g.c);
    break;
  }
  case gaussian::kind::sum:
  case gaussian::kind::difference: {
    // ops.hpp's combine: out[k] = x[k] o y[(k + off) mod n], in its two straight loops.
    const auto& x = gaussian_values(*g.a);
    const auto& y = gaussian_values(*g.b);
    const std::size_t first = g.n - g.offset;
    const bool add = g.k == gaussian::kind::sum;
    for (std::size_t k = 0; k < first; ++k)
      out[k] = add ? x[k] + y[k + g.offset] : x[k] - y[k + g.offset];
    for (std::size_t k = first; k < g.n; ++k)
      out[k] = add ? x[k] + y[k - first] : x[k] - y[k - first];
    break;
  }
  }
  g.samples = std::move(out);
  g.a.reset();
  g.b.reset();
  g.ready.store(true, std::memory_order_release);
}

int pending_depth(const gaussian_ptr& g) {
  return g->ready.load(std::memory_order_acquire) ? 0 : g->depth;
}

// The operand of a new recipe step, its samples computed first when the recipe grows too deep.
gaussian_ptr operand(const gaussian_ptr& g) {
  if (pending_depth(g) >= max_depth) (void)gaussian_values(*g);
  return g;
}

bool valid(double mean, double variance) {
  return std::isfinite(mean) && std::isfinite(variance) && variance > 0.0;
}

// The Gaussian prob of a node that keeps its density.
prob<double> with_density(gaussian_ptr g) {
  density_ptr<double> d(g, static_cast<const log_density<double>*>(g.get()));
  return prob<double>::from_gaussian(std::move(g), std::move(d));
}

// A fresh draw of N samples of N(mean, variance), its stream reserved now.
gaussian_ptr fresh(double mean, double variance, std::size_t n) {
  auto g = std::make_shared<gaussian>();
  g->mean = mean;
  g->variance = variance;
  g->log_norm = -0.5 * std::log(2.0 * M_PI * variance);
  g->n = n;
  g->k = gaussian::kind::draw;
  g->draw_mean = mean;
  g->draw_sd = std::sqrt(variance);
  g->stream = reserve_normal(n);
  return g;
}

bool is_point(const prob<double>& p) {
  return p.is_exact() && p.size() == 1 && !p.scores();
}

} // namespace

const std::vector<double>& gaussian_values(const gaussian& g) {
  std::call_once(g.once, [&g] { compute(g); });
  return g.samples;
}
std::size_t gaussian_size(const gaussian& g) {
  return g.n;
}
double gaussian_mean(const gaussian& g) {
  return g.mean;
}
double gaussian_variance(const gaussian& g) {
  return g.variance;
}

prob<double> gaussian_restored(double mean, double variance, std::vector<double> samples) {
  auto g = std::make_shared<gaussian>();
  g->mean = mean;
  g->variance = variance;
  g->log_norm = -0.5 * std::log(2.0 * M_PI * variance);
  g->n = samples.size();
  g->k = gaussian::kind::draw;
  g->draw_mean = mean;
  g->draw_sd = std::sqrt(variance);
  g->samples = std::move(samples);
  std::call_once(g->once, [] {}); // the samples are there: nothing left to compute
  g->ready = true;
  return prob<double>::from_gaussian(std::move(g));
}

bool parametric_enabled() {
  // CES_PARAMETRIC is the process's environment: read once.
  static const bool env_off = [] {
    const char* v = std::getenv("CES_PARAMETRIC");
    return v && std::strcmp(v, "0") == 0;
  }();
  return config().parametric && !env_off;
}

prob<double> normal_parametric(double mean, double variance) {
  const std::size_t n = sample_count();
  return with_density(fresh(mean, variance, n));
}

std::optional<prob<double>> gaussian_map(const prob<double>& x, affine_op op, double c) {
  const gaussian_ptr& g = x.gaussian_form();
  if (!g || op == affine_op::none) return std::nullopt;
  double m = g->mean, v = g->variance;
  switch (op) {
  case affine_op::add:
    m = m + c;
    break;
  case affine_op::sub:
    m = m - c;
    break;
  case affine_op::rsub:
    m = c - m;
    break;
  case affine_op::mul:
    m = m * c, v = v * c * c;
    break;
  case affine_op::div:
    m = m / c, v = v / (c * c);
    break;
  case affine_op::neg:
    m = -m;
    break;
  case affine_op::pos:
  case affine_op::none:
    break;
  }
  // x * 0 is the point mass, x / 0 infinite: the samples say so as before.
  if (!std::isfinite(c) || !valid(m, v)) return std::nullopt;
  auto r = std::make_shared<gaussian>();
  r->mean = m;
  r->variance = v;
  r->n = g->n;
  r->k = gaussian::kind::affine;
  r->op = op;
  r->c = c;
  r->a = operand(g);
  r->depth = pending_depth(r->a) + 1;
  return prob<double>::from_gaussian(std::move(r)); // a map drops the density, as on samples
}

std::optional<prob<double>> gaussian_combine(const prob<double>& x, const prob<double>& y,
                                             const char* op) {
  const gaussian_ptr& gx = x.gaussian_form();
  const gaussian_ptr& gy = y.gaussian_form();
  if (gx && gy) {
    if (op[1] != 0 || (op[0] != '+' && op[0] != '-')) return std::nullopt;
    // The joint-draw engine pairs two sampled sources linearly when both have N = sample_count()
    // samples: x at offset 0, y at 1 + uniform_index(N - 1) (engine.cpp's plan_samples).
    const std::size_t n = sample_count();
    if (gx->n != n || gy->n != n || n < 2) return std::nullopt;
    const double m = op[0] == '+' ? gx->mean + gy->mean : gx->mean - gy->mean;
    const double v = gx->variance + gy->variance;
    if (!valid(m, v)) return std::nullopt;
    auto r = std::make_shared<gaussian>();
    r->offset = static_cast<std::size_t>(1 + uniform_index(n - 1));
    r->mean = m;
    r->variance = v;
    r->n = n;
    r->k = op[0] == '+' ? gaussian::kind::sum : gaussian::kind::difference;
    r->a = operand(gx);
    r->b = operand(gy);
    r->depth = std::max(pending_depth(r->a), pending_depth(r->b)) + 1;
    return prob<double>::from_gaussian(std::move(r));
  }
  // A point mass with a Gaussian: the engine reads the point's one value (no draw), so this is
  // the map `c op y` or `x op c`.
  if (gx && is_point(y)) return gaussian_map(x, affine_of(op, true), y.values()[0]);
  if (gy && is_point(x)) return gaussian_map(y, affine_of(op, false), x.values()[0]);
  return std::nullopt;
}

std::optional<prob<double>> gaussian_multiply(const prob<double>& x, const prob<double>& y) {
  const gaussian_ptr& gx = x.gaussian_form();
  const gaussian_ptr& gy = y.gaussian_form();
  if (!gx || !gy) return std::nullopt;
  const double s = gx->variance + gy->variance;
  const double v = gx->variance * gy->variance / s;
  const double m = (gx->mean * gy->variance + gy->mean * gx->variance) / s;
  if (!valid(m, v)) return std::nullopt;
  return with_density(fresh(m, v, gx->n));
}

std::optional<prob<double>> gaussian_update(const prob<double>& x, const normal_likelihood& f,
                                            double* log_evidence) {
  const gaussian_ptr& g = x.gaussian_form();
  if (!g) return std::nullopt;
  // Innovation s = h^2 P + r, gain K = P h / s.
  const double s = f.h * f.h * g->variance + f.r;
  const double gain = g->variance * f.h / s;
  const double innovation = f.z - f.h * g->mean;
  const double m = g->mean + gain * innovation;
  const double v = (1.0 - gain * f.h) * g->variance;
  if (!valid(m, v)) return std::nullopt;
  if (log_evidence)
    *log_evidence = -0.5 * std::log(2.0 * M_PI * s) - 0.5 * innovation * innovation / s;
  return with_density(fresh(m, v, g->n));
}

} // namespace detail

const char* form_name(prob_form f) {
  switch (f) {
  case prob_form::exact:
    return "exact";
  case prob_form::sampled:
    return "sampled";
  case prob_form::gaussian:
    return "gaussian";
  case prob_form::mixture:
    return "mixture";
  }
  return "?";
}

normal_likelihood::normal_likelihood(double z_, double r_, double h_) : z(z_), r(r_), h(h_) {
  if (!std::isfinite(z) || !std::isfinite(h))
    throw error("normal_likelihood(z, r, h): z and h must be finite numbers");
  if (!(std::isfinite(r) && r > 0.0))
    throw error("normal_likelihood(z, r, h): the variance r must be a finite number > 0");
}

double normal_likelihood::operator()(double v) const {
  const double d = z - h * v;
  return std::exp(-0.5 * d * d / r) / std::sqrt(2.0 * M_PI * r);
}

} // namespace ces
