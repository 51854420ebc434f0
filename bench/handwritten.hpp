// Hand-written helpers of the benchmarks' baselines (ces_bench.cpp, mail_loop.cpp): what a
// robotics programmer writes without CES — a tanh MLP with input standardisation, an Adam step,
// Silverman's bandwidth, a binned Gaussian kernel density and systematic resampling — plus the
// scoped sample count both files' CES cases set. Plain std::vector, <random> and libm.
#pragma once

#include <ces/config.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace ces::handwritten {

// Sets ces::config().samples for a benchmark's scope, and the sampled representation
// (config().parametric off): these cases measure the runtime's sampled path, as the baselines
// sample; bench/gaussian_bench.cpp measures the Gaussian form.
struct sample_count {
  explicit sample_count(std::size_t n)
      : old(ces::config().samples), old_parametric(ces::config().parametric) {
    ces::config().samples = n;
    ces::config().parametric = false;
  }
  ~sample_count() {
    ces::config().samples = old;
    ces::config().parametric = old_parametric;
  }
  std::size_t old;
  bool old_parametric;
};

// The range of v and Silverman's rule-of-thumb bandwidth (1.06 sd n^-1/5, at least `floor`):
// what both hand-written density baselines start from.
struct sample_spread {
  double lo, hi, h;
};
inline sample_spread silverman_spread(const std::vector<double>& v, double floor) {
  const std::size_t n = v.size();
  double mean = 0.0, sq = 0.0, lo = v[0], hi = v[0];
  for (double e : v) {
    mean += e;
    sq += e * e;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  mean /= double(n);
  const double sd = std::sqrt(std::max(sq / double(n) - mean * mean, 0.0));
  return {lo, hi, std::max(1.06 * sd * std::pow(double(n), -0.2), floor)};
}

// A hand-written tanh MLP (the layout of docs/learning.md's twoLayerNeuronet: W1 H x I row-major,
// b1, W2 O x H, b2; Glorot-uniform weights, zero biases) with per-input standardisation and a
// hand-written Adam step (beta1 0.9, beta2 0.999, eps 1e-8, gradient norm clipped at 10, rate
// 0.01, the runtime's defaults).
struct mlp {
  std::size_t I, H, O;
  std::vector<double> W1, b1, W2, b2;
  // Input standardisation: running mean and M2 (Welford), as the shipped kinds keep them.
  std::vector<double> mean, m2, inv_sd;
  double total = 0.0;
  // Scratch.
  std::vector<double> xs, h, out;
  mlp(std::size_t i, std::size_t hh, std::size_t o, std::uint64_t seed)
      : I(i), H(hh), O(o), W1(hh * i), b1(hh), W2(o * hh), b2(o), mean(i, 0.0), m2(i, 0.0),
        inv_sd(i, 1.0), xs(i), h(hh), out(o) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double a1 = std::sqrt(6.0 / double(I + H)), a2 = std::sqrt(6.0 / double(H + O));
    for (auto& w : W1) w = a1 * u(rng);
    for (auto& w : W2) w = a2 * u(rng);
  }
  // Given parameters in the flat layout above (W1, b1, W2, b2), statistics empty (mean 0, sd 1).
  mlp(std::size_t i, std::size_t hh, std::size_t o, std::span<const double> p)
      : I(i), H(hh), O(o), W1(p.begin(), p.begin() + long(hh * i)),
        b1(p.begin() + long(hh * i), p.begin() + long(hh * i + hh)),
        W2(p.begin() + long(hh * i + hh), p.begin() + long(hh * i + hh + o * hh)),
        b2(p.begin() + long(hh * i + hh + o * hh), p.end()), mean(i, 0.0), m2(i, 0.0),
        inv_sd(i, 1.0), xs(i), h(hh), out(o) {}
  // Training mode: fold one input into the running statistics (weight 1), refresh 1/sd.
  void observe(const double* in) {
    total += 1.0;
    for (std::size_t i = 0; i < I; ++i) {
      const double d = in[i] - mean[i];
      mean[i] += d / total;
      m2[i] += d * (in[i] - mean[i]);
      const double var = m2[i] / total;
      inv_sd[i] = var > 0.0 ? 1.0 / std::sqrt(var) : 1.0;
    }
  }
  // Raw outputs (logits) into `out`; standardised input into xs, hidden activations into h.
  void forward(const double* in) {
    for (std::size_t i = 0; i < I; ++i) xs[i] = (in[i] - mean[i]) * inv_sd[i];
    for (std::size_t j = 0; j < H; ++j) {
      double a = b1[j];
      const double* w = &W1[j * I];
      for (std::size_t i = 0; i < I; ++i) a += w[i] * xs[i];
      h[j] = std::tanh(a);
    }
    for (std::size_t k = 0; k < O; ++k) {
      double a = b2[k];
      const double* w = &W2[k * H];
      for (std::size_t j = 0; j < H; ++j) a += w[j] * h[j];
      out[k] = a;
    }
  }
  // Softmax of `out` in place.
  void softmax() {
    const double mx = *std::max_element(out.begin(), out.end());
    double sum = 0.0;
    for (auto& v : out) sum += (v = std::exp(v - mx));
    for (auto& v : out) v /= sum;
  }
};

struct adam {
  std::vector<double> m, v;
  double b1t = 1.0, b2t = 1.0;
  explicit adam(std::size_t n) : m(n, 0.0), v(n, 0.0) {}
  void step(std::vector<double>& theta, std::vector<double>& g, double rate = 0.01) {
    double n2 = 0.0;
    for (double x : g) n2 += x * x;
    const double norm = std::sqrt(n2), scale = norm > 10.0 ? 10.0 / norm : 1.0;
    b1t *= 0.9;
    b2t *= 0.999;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double gi = g[i] * scale;
      m[i] = 0.9 * m[i] + 0.1 * gi;
      v[i] = 0.999 * v[i] + 0.001 * gi * gi;
      theta[i] -= rate * (m[i] / (1.0 - b1t)) / (std::sqrt(v[i] / (1.0 - b2t)) + 1e-8);
    }
  }
};

// A binned Gaussian kernel density of equally weighted samples: Silverman's bandwidth h (at
// least `floor`), the samples linearly binned onto a grid over [min - 4h, max + 4h] and
// convolved with the kernel cut at 4h, evaluated by linear interpolation between grid points
// (0 off the grid). The grid's spacing is h/4, or, with `points` > 0, that many points over the
// range (numpy_peer.py's 512). The same algorithm class as the runtime's kde1d, without its IQR
// term, its wider kernel (7h) and its exact evaluation in the far tails.
struct binned_kde {
  double lo = 0.0, dx = 1.0;
  std::vector<double> grid, dens, kern;
  void build(const std::vector<double>& s, double floor, std::size_t points = 0) {
    auto [mn, mx, h] = silverman_spread(s, floor);
    lo = mn - 4.0 * h;
    std::size_t m;
    long half;
    if (points == 0) {
      dx = h / 4.0;
      m = std::size_t((mx - mn + 8.0 * h) / dx) + 2;
      half = 16; // 4h at spacing h/4
    } else {
      m = points;
      dx = (mx + 4.0 * h - lo) / double(m - 1);
      half = long(std::ceil(4.0 * h / dx));
    }
    grid.assign(m, 0.0);
    for (double e : s) {
      const double p = (e - lo) / dx;
      const std::size_t b = std::min(std::size_t(p), m - 2);
      const double r = p - double(b);
      grid[b] += 1.0 - r;
      grid[b + 1] += r;
    }
    kern.resize(std::size_t(2 * half + 1));
    const double norm = 1.0 / (std::sqrt(2.0 * M_PI) * h * double(s.size()));
    for (long k = -half; k <= half; ++k) {
      const double d = points == 0 ? double(k) / 4.0 : double(k) * dx / h;
      kern[std::size_t(k + half)] = norm * std::exp(-0.5 * d * d);
    }
    dens.assign(m, 0.0);
    for (long i = 0; i < long(m); ++i) {
      double a = 0.0;
      const long k0 = std::max(-half, i - long(m) + 1), k1 = std::min(half, i);
      for (long k = k0; k <= k1; ++k) a += grid[std::size_t(i - k)] * kern[std::size_t(k + half)];
      dens[std::size_t(i)] = a;
    }
  }
  double operator()(double x) const {
    const double p = (x - lo) / dx;
    if (!(p >= 0.0 && p < double(dens.size() - 1))) return 0.0;
    const std::size_t b = std::size_t(p);
    const double r = p - double(b);
    return (1.0 - r) * dens[b] + r * dens[b + 1];
  }
};

// Systematic resampling: out[k] = v[j], j the sample whose cumulative weight covers
// (k + u) / n of the total (u uniform in [0, 1)). Weights need not be normalised.
inline void resample_systematic(const std::vector<double>& v, const std::vector<double>& w,
                                double u, std::vector<double>& out) {
  const std::size_t n = v.size();
  double sum = 0.0;
  for (double e : w) sum += e;
  out.resize(n);
  const double step = sum / double(n);
  double pos = step * u, cum = w[0];
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k, pos += step) {
    while (pos >= cum && j + 1 < n) cum += w[++j];
    out[k] = v[j];
  }
}

} // namespace ces::handwritten
