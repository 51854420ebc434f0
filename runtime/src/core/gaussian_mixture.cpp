// The Gaussian-mixture form of prob<double> (design in include/ces/gaussian_mixture.hpp).
//
// A mixture node holds its components (weights normalised, each > 0; means finite; variances
// finite and > 0), its exact mean and variance, and the random-stream blocks its N samples are
// drawn on: reserved when the node is made (one word per sample picks the component, a normal draw
// gives the offset), drawn under std::call_once when values() is first read. So a mixture's
// samples depend only on the stream position at its creation, like NORMAL1D's. Invariants: a node
// has at least two components and at most the bound config().effective_exact_limit() had when it
// was made; it is immutable but for its sample cache.
#include <ces/config.hpp>
#include <ces/engine.hpp>
#include <ces/gaussian_mixture.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "core/draws.hpp"
#include "kernels/random.hpp"

namespace ces::detail {

// The node is also the mixture's log density, handed out through an aliasing pointer.
struct gaussian_mixture final : log_density<double> {
  std::vector<mixture_component> c;
  std::vector<double> log_scale; // log w_k - log(2 pi v_k) / 2, for the density
  double mean = 0.0;
  double variance = 0.0;
  std::size_t n = 0;
  bulk_stream normals, picks;
  mutable std::once_flag once;
  mutable std::vector<double> samples;

  double operator()(const double& v) const override {
    // log sum_k w_k N(v; m_k, v_k), by the largest term.
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < c.size(); ++k) top = std::max(top, term(k, v));
    if (!std::isfinite(top)) return top;
    double s = 0.0;
    for (std::size_t k = 0; k < c.size(); ++k) s += std::exp(term(k, v) - top);
    return top + std::log(s);
  }
  double term(std::size_t k, double v) const {
    const double d = v - c[k].mean;
    return log_scale[k] - 0.5 * d * d / c[k].variance;
  }
};

namespace {

using components = std::vector<mixture_component>;

bool valid(const mixture_component& k) {
  return std::isfinite(k.mean) && std::isfinite(k.variance) && k.variance > 0.0;
}

// A Gaussian as one component, a mixture as its components; false for any other form.
bool components_of(const prob<double>& x, components& out) {
  if (const gaussian_ptr& g = x.gaussian_form()) {
    out.assign(1, {1.0, gaussian_mean(*g), gaussian_variance(*g)});
    return true;
  }
  if (const mixture_ptr& m = x.mixture_form()) {
    out = m->c;
    return true;
  }
  return false;
}

// The affine map of one component (the rules of gaussian_map); the weight is kept.
mixture_component affine(mixture_component k, affine_op op, double c) {
  switch (op) {
  case affine_op::add:
    k.mean += c;
    break;
  case affine_op::sub:
    k.mean -= c;
    break;
  case affine_op::rsub:
    k.mean = c - k.mean;
    break;
  case affine_op::mul:
    k.mean *= c, k.variance *= c * c;
    break;
  case affine_op::div:
    k.mean /= c, k.variance /= c * c;
    break;
  case affine_op::neg:
    k.mean = -k.mean;
    break;
  case affine_op::pos:
  case affine_op::none:
    break;
  }
  return k;
}

// Keeps at most `bound` components: a systematic resample of `bound` draws by weight, a component
// drawn j times kept once with weight j / bound (exact weights otherwise: nothing is drawn).
void bound_components(components& c, std::size_t bound) {
  if (c.size() <= bound) return;
  std::vector<double> w(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) w[k] = c[k].weight;
  const auto idx = resample_indices(w.data(), c.size(), bound);
  std::vector<std::uint32_t> count(c.size(), 0);
  for (auto i : idx) ++count[i];
  components kept;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (count[k] > 0) {
      kept.push_back(c[k]);
      kept.back().weight = double(count[k]) / double(bound);
    }
  c = std::move(kept);
}

// The prob of components whose weights are given as logarithms (log_w[k], -inf: dropped):
// normalised, bounded, a Gaussian when one is left. Nothing when a component is not a valid
// Gaussian or no weight is left. log_z (optional) receives the log of the weights' sum.
// reweighted: the result of a reading (multiply), bounded to B = effective_exact_limit()
// components; any other result keeps up to growth * B, so that the discrete choices made between
// two readings are all weighed by the next reading before the bound chooses among them.
constexpr std::size_t growth = 16;
std::optional<prob<double>> make(components c, std::vector<double> log_w, double* log_z,
                                 bool reweighted) {
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (!valid(c[k]) || std::isnan(log_w[k])) return std::nullopt;
    top = std::max(top, log_w[k]);
  }
  if (!std::isfinite(top)) return std::nullopt;
  double sum = 0.0;
  std::size_t keep = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double w = std::exp(log_w[k] - top);
    if (!(w > 0.0)) continue;
    c[keep] = c[k];
    c[keep++].weight = w;
    sum += w;
  }
  c.resize(keep);
  for (auto& k : c) k.weight /= sum;
  if (log_z) *log_z = top + std::log(sum);
  const std::size_t bound = config().effective_exact_limit();
  bound_components(c, reweighted ? bound : growth * bound);
  if (c.size() == 1) return normal_parametric(c[0].mean, c[0].variance);

  const std::size_t n = sample_count();
  auto g = std::make_shared<gaussian_mixture>();
  g->log_scale.resize(c.size());
  double m = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    m += c[k].weight * c[k].mean;
    g->log_scale[k] = std::log(c[k].weight) - 0.5 * std::log(2.0 * M_PI * c[k].variance);
  }
  double v = 0.0;
  for (const auto& k : c) v += k.weight * (k.variance + (k.mean - m) * (k.mean - m));
  g->mean = m;
  g->variance = v;
  g->n = n;
  g->c = std::move(c);
  g->normals = reserve_normal(n);
  g->picks = reserve_blocks((n + 3) / 4);
  density_ptr<double> d(g, static_cast<const log_density<double>*>(g.get()));
  return prob<double>::from_mixture(std::move(g), std::move(d));
}

// The same for weights given as they are (> 0).
std::optional<prob<double>> make_weighted(components c) {
  std::vector<double> log_w(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) log_w[k] = std::log(c[k].weight);
  return make(std::move(c), std::move(log_w), nullptr, false);
}

void draw(const gaussian_mixture& g) {
  std::vector<double> cdf(g.c.size());
  double s = 0.0;
  for (std::size_t k = 0; k < g.c.size(); ++k) cdf[k] = s += g.c[k].weight;
  std::vector<std::uint64_t> words(4 * ((g.n + 3) / 4));
  fill_blocks(g.picks.key, g.picks.first_block, words.size() / 4, words.data());
  std::vector<double> out(g.n);
  draw_normal_on(g.normals, out.data(), g.n, 0.0, 1.0);
  for (std::size_t i = 0; i < g.n; ++i) {
    const double u = to_unit_interval(words[i]) * s;
    const std::size_t k = std::min<std::size_t>(
        std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), g.c.size() - 1);
    out[i] = g.c[k].mean + std::sqrt(g.c[k].variance) * out[i];
  }
  g.samples = std::move(out);
}

bool plain_exact(const prob<double>& x) {
  return x.is_exact() && !x.scores();
}

} // namespace

const std::vector<double>& mixture_values(const gaussian_mixture& g) {
  std::call_once(g.once, [&g] { draw(g); });
  return g.samples;
}
std::size_t mixture_size(const gaussian_mixture& g) {
  return g.n;
}
double mixture_mean(const gaussian_mixture& g) {
  return g.mean;
}
double mixture_variance(const gaussian_mixture& g) {
  return g.variance;
}

std::optional<prob<double>> mixture_map(const prob<double>& x, affine_op op, double c) {
  const mixture_ptr& g = x.mixture_form();
  if (!g || op == affine_op::none || !std::isfinite(c)) return std::nullopt;
  components out = g->c;
  for (auto& k : out) k = affine(k, op, c);
  return make_weighted(std::move(out));
}

std::optional<prob<double>> mixture_combine(const prob<double>& x, const prob<double>& y,
                                            const char* op) {
  if (op[0] == 0 || op[1] != 0) return std::nullopt;
  components cx, cy;
  const bool px = components_of(x, cx), py = components_of(y, cy);
  if (px && py) {
    // Two independent parametric operands: every pair of components, summed or differenced.
    if ((op[0] != '+' && op[0] != '-') || !(x.mixture_form() || y.mixture_form()))
      return std::nullopt;
    const double sign = op[0] == '+' ? 1.0 : -1.0;
    components out;
    out.reserve(cx.size() * cy.size());
    for (const auto& a : cx)
      for (const auto& b : cy)
        out.push_back({a.weight * b.weight, a.mean + sign * b.mean, a.variance + b.variance});
    return make_weighted(std::move(out));
  }
  // A parametric operand and an exact one: the affine map for every atom.
  if (px == py) return std::nullopt;
  const prob<double>& exact = px ? y : x;
  if (!plain_exact(exact)) return std::nullopt;
  const components& c = px ? cx : cy;
  if (exact.size() == 1 && c.size() == 1) return std::nullopt; // gaussian_map's case
  const affine_op a = affine_of(op, px);
  if (a == affine_op::none) return std::nullopt;
  components out;
  out.reserve(c.size() * exact.size());
  for (const auto& k : c)
    for (std::size_t j = 0; j < exact.size(); ++j) {
      const double v = exact.values()[j];
      if ((a == affine_op::mul || a == affine_op::div) && v == 0.0) return std::nullopt;
      mixture_component r = affine(k, a, v);
      r.weight = k.weight * exact.weight(j);
      out.push_back(r);
    }
  return make_weighted(std::move(out));
}

std::optional<prob<double>> mixture_multiply(const prob<double>& x, const prob<double>& y) {
  components cx, cy;
  if (!components_of(x, cx) || !components_of(y, cy)) return std::nullopt;
  if (!x.mixture_form() && !y.mixture_form()) return std::nullopt;
  // Pair (i, j): the product of the two Gaussians, weighted w_i w_j N(m_i; m_j, v_i + v_j).
  components out;
  std::vector<double> log_w;
  out.reserve(cx.size() * cy.size());
  log_w.reserve(cx.size() * cy.size());
  for (const auto& a : cx)
    for (const auto& b : cy) {
      const double s = a.variance + b.variance, d = a.mean - b.mean;
      out.push_back(
          {0.0, (a.mean * b.variance + b.mean * a.variance) / s, a.variance * b.variance / s});
      log_w.push_back(std::log(a.weight) + std::log(b.weight) - 0.5 * std::log(2.0 * M_PI * s) -
                      0.5 * d * d / s);
    }
  return make(std::move(out), std::move(log_w), nullptr, true);
}

std::optional<prob<double>> mixture_update(const prob<double>& x, const normal_likelihood& f,
                                           double* log_evidence) {
  const mixture_ptr& g = x.mixture_form();
  if (!g) return std::nullopt;
  components out = g->c;
  std::vector<double> log_w(out.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    // gaussian_update's Kalman step, and the component's evidence N(z; h m, s).
    auto& c = out[k];
    const double s = f.h * f.h * c.variance + f.r;
    const double gain = c.variance * f.h / s;
    const double innovation = f.z - f.h * c.mean;
    log_w[k] =
        std::log(c.weight) - 0.5 * std::log(2.0 * M_PI * s) - 0.5 * innovation * innovation / s;
    c.mean = c.mean + gain * innovation;
    c.variance = (1.0 - gain * f.h) * c.variance;
  }
  return make(std::move(out), std::move(log_w), log_evidence, true);
}

} // namespace ces::detail

namespace ces {

std::vector<mixture_component> mixture_components(const prob<double>& x) {
  std::vector<mixture_component> c;
  if (!detail::components_of(x, c)) c.clear();
  return c;
}

} // namespace ces
