// The Gaussian form of prob<double> (design in include/ces/gaussian.hpp).
//
// A gaussian node holds the exact mean and variance and the recipe of its N samples: a draw (a
// reserved block of the random stream, as NORMAL1D's eager bulk draw reserves it), an affine map
// of another node, or the sum or difference of two nodes paired by a cyclic offset (the offset
// type-I's joint-draw engine would have drawn, drawn when the operation is written). The samples
// are computed once, on the first values(), by the same arithmetic, in the same order per sample,
// as the eager operations: so they are bit-identical to what the program computed before the
// parametric form existed. Invariants: a node's parameters are finite with variance > 0; a node
// is immutable except for its sample cache and its density, each made once under std::call_once
// (so a prob may be read from several threads); once its samples are there, the node drops its
// children (recipes do not pile up). Recipes are at most max_depth deep: a deeper one has its
// operand's samples computed first, so computing samples never recurses far and costs at most
// max_depth * N per materialisation.
//
// Cost: a closed-form operation makes one node, in one allocation that usually comes from the
// thread's cache of freed nodes (no malloc), with an intrusive atomic count (gaussian_ptr, in
// prob.hpp). A release that sees the count at 1 frees the node without an atomic
// read-modify-write (it holds the only reference, so no other thread can be copying it), and a
// process with one thread updates counts with plain loads and stores. The
// density of a node that keeps one (NORMAL1D's, multiply's) is made only when something asks for
// it (multiply of samples by the Gaussian, truncation), and so is its log(2 pi v).
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/gaussian.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>

#include "core/draws.hpp"
#include "kernels/block_cache.hpp"

#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 32))
#include <sys/single_threaded.h>
#define CES_HAVE_SINGLE_THREADED 1
#endif

namespace ces {
namespace detail {

struct gaussian {
  enum class kind : unsigned char { draw, affine, sum, difference };
  mutable std::atomic<std::uint32_t> refs{1};
  kind k = kind::draw;
  affine_op op = affine_op::none; // affine: op(a, c)
  bool has_density = false;       // a library draw or a product: its density is N(mean, variance)
  int depth = 0;                  // recipe steps below this node whose samples are not yet computed
  double mean = 0.0;
  double variance = 0.0;
  std::size_t n = 0;
  bulk_stream stream; // draw: N(mean, variance) from the reserved words
  double c = 0.0;
  std::size_t offset = 0; // sum / difference: a[k] +- b[(k + offset) mod n]
  mutable gaussian_ptr a, b;
  mutable std::atomic<bool> ready{false};
  mutable std::once_flag once;
  mutable std::vector<double> samples;
  mutable std::once_flag density_once;
  mutable density_ptr<double> density;
};

namespace {

constexpr int max_depth = 64;

// library.cpp's NORMAL1D density, the same expressions (so the same bits).
struct normal_density final : log_density<double> {
  double mean, variance, log_norm;
  normal_density(double m, double v)
      : mean(m), variance(v), log_norm(-0.5 * std::log(2.0 * M_PI * v)) {}
  double operator()(const double& v) const override {
    return log_norm - 0.5 * (v - mean) * (v - mean) / variance;
  }
  void evaluate(const double* v, std::size_t count, double* out) const override {
    for (std::size_t i = 0; i < count; ++i)
      out[i] = log_norm - 0.5 * (v[i] - mean) * (v[i] - mean) / variance;
  }
};

const density_ptr<double> no_density;

// The nodes' blocks: a thread's freed nodes are its next ones (kernels/block_cache.hpp).
using node_blocks = block_cache<sizeof(gaussian)>;

// A new node (count 1), owned by the returned pointer.
gaussian_ptr make_node(gaussian*& out) {
  out = new (node_blocks::take()) gaussian;
  return gaussian_ptr(out);
}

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
    // NORMAL1D's eager draw had sd = sqrt(variance): the same value.
    draw_normal_on(g.stream, out.data(), g.n, g.mean, std::sqrt(g.variance));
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

int pending_depth(const gaussian& g) {
  return g.ready.load(std::memory_order_acquire) ? 0 : g.depth;
}

// The operand of a new recipe step, its samples computed first when the recipe grows too deep.
const gaussian_ptr& operand(const gaussian_ptr& g) {
  if (pending_depth(*g) >= max_depth) (void)gaussian_values(*g);
  return g;
}

bool valid(double mean, double variance) {
  return std::isfinite(mean) && std::isfinite(variance) && variance > 0.0;
}

// A fresh draw of N samples of N(mean, variance) that keeps its density, its stream reserved now.
gaussian_ptr fresh(double mean, double variance, std::size_t n) {
  const bulk_stream s = reserve_normal(n); // first: a CES_ISA error leaves nothing behind
  gaussian* g;
  gaussian_ptr p = make_node(g);
  g->mean = mean;
  g->variance = variance;
  g->n = n;
  g->k = gaussian::kind::draw;
  g->has_density = true;
  g->stream = s;
  return p;
}

bool is_point(const prob<double>& p) {
  return p.is_exact() && p.size() == 1 && !p.scores();
}

} // namespace

// Whether the process has only one thread (glibc's flag, which libstdc++'s shared_ptr reads too):
// then the counts need no atomic read-modify-write. It turns false for good at the first
// pthread_create, which orders everything before it.
namespace {
bool single_threaded() {
#ifdef CES_HAVE_SINGLE_THREADED
  return __libc_single_threaded;
#else
  return false;
#endif
}
} // namespace

void gaussian_retain(const gaussian& g) noexcept {
  if (single_threaded())
    g.refs.store(g.refs.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  else
    g.refs.fetch_add(1, std::memory_order_relaxed);
}

void gaussian_release(const gaussian& g) noexcept {
  // A count of 1 is this reference alone: nobody else can copy it now, so no atomic update is
  // needed. The acquire load (or the acq_rel decrement) orders the other owners' reads before the
  // destruction.
  const std::uint32_t count = g.refs.load(std::memory_order_acquire);
  bool last = count == 1;
  if (!last && single_threaded())
    g.refs.store(count - 1, std::memory_order_relaxed);
  else if (!last)
    last = g.refs.fetch_sub(1, std::memory_order_acq_rel) == 1;
  if (last) {
    auto* node = const_cast<gaussian*>(&g);
    node->~gaussian(); // releases its children (recipes are at most max_depth deep)
    node_blocks::give(node);
  }
}

const std::vector<double>& gaussian_values(const gaussian& g) {
  if (!g.ready.load(std::memory_order_acquire)) std::call_once(g.once, [&g] { compute(g); });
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
const density_ptr<double>& gaussian_density(const gaussian& g) {
  if (!g.has_density) return no_density;
  std::call_once(g.density_once,
                 [&g] { g.density = std::make_shared<const normal_density>(g.mean, g.variance); });
  return g.density;
}

prob<double> gaussian_restored(double mean, double variance, std::vector<double> samples) {
  gaussian* g;
  gaussian_ptr p = make_node(g);
  g->mean = mean;
  g->variance = variance;
  g->n = samples.size();
  g->k = gaussian::kind::draw;
  g->samples = std::move(samples);
  std::call_once(g->once, [] {}); // the samples are there: nothing left to compute
  g->ready.store(true, std::memory_order_release);
  return prob<double>::from_gaussian(std::move(p));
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
  return prob<double>::from_gaussian(fresh(mean, variance, sample_count()));
}

gaussian_ptr gaussian_map(const prob<double>& x, affine_op op, double c) {
  const gaussian_ptr& g = x.gaussian_form();
  if (!g || op == affine_op::none) return {};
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
  if (!std::isfinite(c) || !valid(m, v)) return {};
  gaussian* r;
  gaussian_ptr p = make_node(r);
  r->mean = m;
  r->variance = v;
  r->n = g->n;
  r->k = gaussian::kind::affine;
  r->op = op;
  r->c = c;
  r->a = operand(g);
  r->depth = pending_depth(*r->a) + 1;
  return p; // a map drops the density, as on samples
}

gaussian_ptr gaussian_combine(const prob<double>& x, const prob<double>& y, const char* op) {
  const gaussian_ptr& gx = x.gaussian_form();
  const gaussian_ptr& gy = y.gaussian_form();
  if (gx && gy) {
    if (op[1] != 0 || (op[0] != '+' && op[0] != '-')) return {};
    // The joint-draw engine pairs two sampled sources linearly when both have N = sample_count()
    // samples: x at offset 0, y at 1 + uniform_index(N - 1) (engine.cpp's plan_samples).
    const std::size_t n = sample_count();
    if (gx->n != n || gy->n != n || n < 2) return {};
    const double m = op[0] == '+' ? gx->mean + gy->mean : gx->mean - gy->mean;
    const double v = gx->variance + gy->variance;
    if (!valid(m, v)) return {};
    const auto offset = static_cast<std::size_t>(1 + uniform_index(n - 1));
    gaussian* r;
    gaussian_ptr p = make_node(r);
    r->offset = offset;
    r->mean = m;
    r->variance = v;
    r->n = n;
    r->k = op[0] == '+' ? gaussian::kind::sum : gaussian::kind::difference;
    r->a = operand(gx);
    r->b = operand(gy);
    r->depth = std::max(pending_depth(*r->a), pending_depth(*r->b)) + 1;
    return p;
  }
  // A point mass with a Gaussian: the engine reads the point's one value (no draw), so this is
  // the map `c op y` or `x op c`.
  if (gx && is_point(y)) return gaussian_map(x, affine_of(op, true), y.values()[0]);
  if (gy && is_point(x)) return gaussian_map(y, affine_of(op, false), x.values()[0]);
  return {};
}

gaussian_ptr gaussian_multiply(const prob<double>& x, const prob<double>& y) {
  const gaussian_ptr& gx = x.gaussian_form();
  const gaussian_ptr& gy = y.gaussian_form();
  if (!gx || !gy) return {};
  const double s = gx->variance + gy->variance;
  const double v = gx->variance * gy->variance / s;
  const double m = (gx->mean * gy->variance + gy->mean * gx->variance) / s;
  if (!valid(m, v)) return {};
  return fresh(m, v, gx->n);
}

gaussian_ptr gaussian_update(const prob<double>& x, const normal_likelihood& f,
                             double* log_evidence) {
  const gaussian_ptr& g = x.gaussian_form();
  if (!g) return {};
  // Innovation s = h^2 P + r, gain K = P h / s.
  const double s = f.h * f.h * g->variance + f.r;
  const double gain = g->variance * f.h / s;
  const double innovation = f.z - f.h * g->mean;
  const double m = g->mean + gain * innovation;
  const double v = (1.0 - gain * f.h) * g->variance;
  if (!valid(m, v)) return {};
  if (log_evidence)
    *log_evidence = -0.5 * std::log(2.0 * M_PI * s) - 0.5 * innovation * innovation / s;
  return fresh(m, v, g->n);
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
