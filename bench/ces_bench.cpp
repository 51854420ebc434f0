// Benchmarks: each CES case beside the hand-written C++ a robotics programmer would write for
// the same work (std::vector and <random>), in the same binary and run. Name pairs
// <case>_ces / <case>_baseline; scripts/bench-ratios.py prints the ratios.
#include <ces/ces.hpp>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <random>
#include <vector>

namespace {

constexpr std::size_t million = 1000000;

struct sample_count {
  explicit sample_count(std::size_t n) : old(ces::config().samples) { ces::config().samples = n; }
  ~sample_count() { ces::config().samples = old; }
  std::size_t old;
};

// ---- z = x + y on N = 10^6 samples (the operation alone; operands drawn beforehand) ----
void sum_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
  const ces::prob<double> y = ces::NORMAL1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> z = x + y;
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void sum_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(million), y(million);
  for (auto& v : x) v = u(rng);
  for (auto& v : y) v = g(rng);
  for (auto _ : state) {
    std::vector<double> z(million);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] + y[i];
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- the same with the draws: x = UNIFORM1D, y = NORMAL1D, z = x + y ----
// CES draws in bulk from its counter-based engine (Box-Muller on SLEEF's vector log and sincospi,
// chunked over threads: docs/runtime.md, "Random draws"); the baseline is plain <random>.
void draw_and_sum_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  for (auto _ : state) {
    ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
    ces::prob<double> y = ces::NORMAL1D(0.0, 1.0);
    ces::prob<double> z = x + y;
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void draw_and_sum_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  for (auto _ : state) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<double> x(million), y(million), z(million);
    for (auto& v : x) v = u(rng);
    for (auto& v : y) v = g(rng);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] + y[i];
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- a problock with a branch on N = 10^6 samples ----
//   problock (x; y) { if (x > 0.5) y = 2 * x; else y = -x; }
void problock_branch_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::UNIFORM1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> y;
    ces::problock(ces::inputs(x), ces::outputs(y), [&](double& x, double& y) {
      if (x > 0.5)
        y = 2.0 * x;
      else
        y = -x;
    });
    benchmark::DoNotOptimize(y.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void problock_branch_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(million);
  for (auto& v : x) v = u(rng);
  for (auto _ : state) {
    std::vector<double> y(million);
    for (std::size_t i = 0; i < million; ++i) {
      if (x[i] > 0.5)
        y[i] = 2.0 * x[i];
      else
        y[i] = -x[i];
    }
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- x * cos(theta) on N = 10^6 ----
// CES's cos of a prob<double> is SLEEF's vector cos over the samples (vector_math.hpp); the
// baseline is the scalar libm loop.
void cos_product_ces(benchmark::State& state) {
  sample_count n(million);
  ces::seed(1);
  const ces::prob<double> x = ces::NORMAL1D(1.0, 0.1);
  const ces::prob<double> theta = ces::UNIFORM1D(0.0, M_PI);
  for (auto _ : state) {
    ces::prob<double> z = x * cos(theta);
    benchmark::DoNotOptimize(z.values().data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}
void cos_product_baseline(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(1.0, std::sqrt(0.1));
  std::uniform_real_distribution<double> u(0.0, M_PI);
  std::vector<double> x(million), theta(million);
  for (auto& v : x) v = g(rng);
  for (auto& v : theta) v = u(rng);
  for (auto _ : state) {
    std::vector<double> z(million);
    for (std::size_t i = 0; i < million; ++i) z[i] = x[i] * std::cos(theta[i]);
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * million);
}

// ---- multiply: a particle filter's measurement update (likelihood with a density) ----
// CES: posterior = multiply(prior, NORMAL1D(z, r)); by hand: weights = pdf, normalise,
// systematic resampling when the effective sample size drops below N/2.
void multiply_density_ces(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  sample_count n(count);
  ces::seed(1);
  const ces::prob<double> prior = ces::NORMAL1D(0.0, 1.0);
  const ces::prob<double> likelihood = ces::NORMAL1D(0.7, 0.3);
  for (auto _ : state) {
    ces::prob<double> post = ces::multiply(prior, likelihood);
    benchmark::DoNotOptimize(post.values().data());
  }
  state.SetComplexityN(state.range(0));
}
void multiply_density_baseline(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> prior(count);
  for (auto& v : prior) v = g(rng);
  const double mean = 0.7, var = 0.3;
  for (auto _ : state) {
    std::vector<double> w(count);
    double sum = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      const double d = prior[i] - mean;
      sum += (w[i] = std::exp(-0.5 * d * d / var) / std::sqrt(2 * M_PI * var));
    }
    double s2 = 0.0;
    for (auto& v : w) {
      v /= sum;
      s2 += v * v;
    }
    std::vector<double> post(prior);
    if (1.0 / s2 < 0.5 * double(count)) {
      std::uniform_real_distribution<double> u(0.0, 1.0 / double(count));
      double pos = u(rng), cum = w[0];
      std::size_t j = 0;
      for (std::size_t k = 0; k < count; ++k, pos += 1.0 / double(count)) {
        while (pos > cum && j + 1 < count) cum += w[++j];
        post[k] = prior[j];
      }
      std::shuffle(post.begin(), post.end(), rng);
    }
    benchmark::DoNotOptimize(post.data());
  }
  state.SetComplexityN(state.range(0));
}

// ---- multiply of two sampled distributions without densities (kernel density estimate) ----
// Also how multiply grows with N (it must not be quadratic): scripts/bench-ratios.py prints the
// exponent of multiply_kde_ces between 10^3 and 10^5.
void multiply_kde_ces(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  sample_count n(count);
  ces::seed(1);
  const ces::prob<double> prior = ces::NORMAL1D(0.0, 1.0) + 0.0;
  const ces::prob<double> likelihood = ces::NORMAL1D(0.7, 0.3) + 0.0;
  for (auto _ : state) {
    ces::prob<double> post = ces::multiply(prior, likelihood);
    benchmark::DoNotOptimize(post.values().data());
  }
  state.SetComplexityN(state.range(0));
}

// By hand (the same algorithm as bench/numpy_peer.py): a binned Gaussian kernel density of the
// likelihood's samples (Silverman's bandwidth; linear binning onto 512 grid points, convolved
// with the kernel cut at 4 bandwidths), interpolated at the prior's samples; those weights
// normalised, then systematic resampling back to N.
// The range of v and Silverman's rule-of-thumb bandwidth (1.06 sd n^-1/5, at least `floor`):
// what both hand-written density baselines start from.
struct sample_spread {
  double lo, hi, h;
};
sample_spread silverman_spread(const std::vector<double>& v, double floor) {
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

void kde_multiply(const std::vector<double>& x, const std::vector<double>& y,
                  std::vector<double>& out, std::mt19937_64& rng) {
  const std::size_t n = y.size(), M = 512;
  auto [lo, hi, h] = silverman_spread(y, 1e-12);
  lo -= 4 * h;
  hi += 4 * h;
  const double dx = (hi - lo) / double(M - 1);
  std::vector<double> grid(M, 0.0), dens(M, 0.0);
  for (double e : y) {
    const double p = (e - lo) / dx;
    const std::size_t b = std::min(std::size_t(p), M - 2);
    const double r = p - double(b);
    grid[b] += 1.0 - r;
    grid[b + 1] += r;
  }
  const long half = long(std::ceil(4 * h / dx));
  std::vector<double> kern(std::size_t(2 * half + 1));
  for (long k = -half; k <= half; ++k) {
    const double d = double(k) * dx / h;
    kern[std::size_t(k + half)] = std::exp(-0.5 * d * d) / (std::sqrt(2 * M_PI) * h * double(n));
  }
  for (long i = 0; i < long(M); ++i) {
    double a = 0.0;
    const long k0 = std::max(-half, i - long(M) + 1), k1 = std::min(half, i);
    for (long k = k0; k <= k1; ++k) a += grid[std::size_t(i - k)] * kern[std::size_t(k + half)];
    dens[std::size_t(i)] = a;
  }
  std::vector<double> w(x.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double p = (x[i] - lo) / dx;
    double v = 0.0;
    if (p >= 0.0 && p < double(M - 1)) {
      const std::size_t b = std::size_t(p);
      const double r = p - double(b);
      v = (1.0 - r) * dens[b] + r * dens[b + 1];
    }
    sum += (w[i] = v);
  }
  out.resize(x.size());
  const double step = sum / double(x.size());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double pos = step * u(rng), cum = w[0];
  std::size_t j = 0;
  for (std::size_t k = 0; k < x.size(); ++k, pos += step) {
    while (pos > cum && j + 1 < x.size()) cum += w[++j];
    out[k] = x[j];
  }
}
void multiply_kde_baseline(benchmark::State& state) {
  const std::size_t count = std::size_t(state.range(0));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gx(0.0, 1.0), gy(0.7, std::sqrt(0.3));
  std::vector<double> x(count), y(count), post;
  for (auto& v : x) v = gx(rng);
  for (auto& v : y) v = gy(rng);
  for (auto _ : state) {
    kde_multiply(x, y, post, rng);
    benchmark::DoNotOptimize(post.data());
  }
  state.SetComplexityN(state.range(0));
}

// ---- truncate on N = 10^5 samples with a density ----
void truncate_ces(benchmark::State& state) {
  sample_count n(100000);
  ces::seed(1);
  const ces::prob<double> x = ces::NORMAL1D(0.0, 1.0);
  for (auto _ : state) {
    ces::prob<double> t = ces::probtrunc(x, 0.01);
    benchmark::DoNotOptimize(t.values().data());
  }
}
void truncate_baseline(benchmark::State& state) {
  // By hand: drop the 1% of samples with the lowest density, resample back to N.
  const std::size_t count = 100000;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(count);
  for (auto& v : x) v = g(rng);
  for (auto _ : state) {
    std::vector<std::pair<double, std::size_t>> dens(count);
    for (std::size_t i = 0; i < count; ++i) dens[i] = {std::exp(-0.5 * x[i] * x[i]), i};
    std::sort(dens.begin(), dens.end());
    const std::size_t keep_from = count / 100;
    std::vector<double> out(count);
    std::uniform_int_distribution<std::size_t> pick(keep_from, count - 1);
    for (auto& v : out) v = x[dens[pick(rng)].second];
    benchmark::DoNotOptimize(out.data());
  }
}

// ---- learning: one step of Table 1's orientation estimator, eval only vs eval + train ----
// alphaLocal = netSonar.eval(scan) * pi; alpha = multiply(alpha, alphaLocal); alpha.train(t)
template <bool Train>
void orientation_step(benchmark::State& state) {
  sample_count n(1000);
  ces::seed(1);
  ces::set_training(Train);
  ces::fa<std::vector<double>, ces::prob<double>> net(ces::fa_name{"netSonar"},
                                                      ces::twoLayerNeuronet, 5);
  std::vector<double> scan(24);
  for (std::size_t i = 0; i < 24; ++i) scan[i] = 100.0 + 10.0 * double(i % 5);
  ces::prob<double> alpha = ces::UNIFORM1D(0.0, M_PI);
  for (auto _ : state) {
    ces::prob<double> local = net.eval(scan) * M_PI;
    alpha = ces::multiply(alpha, local) + ces::NORMAL1D(0.0, 0.01);
    alpha.truncate(0.01);
    if (Train) alpha.train(1.0);
    benchmark::DoNotOptimize(alpha.values().data());
  }
  ces::set_training(false);
}
void orientation_step_eval_only(benchmark::State& s) { orientation_step<false>(s); }
void orientation_step_train(benchmark::State& s) { orientation_step<true>(s); }

// =============================================================================================
// A hand-written tanh MLP (the layout of docs/learning.md's twoLayerNeuronet: W1 H x I row-major,
// b1, W2 O x H, b2; Glorot-uniform weights, zero biases) with per-input standardisation and a
// hand-written Adam step (beta1 0.9, beta2 0.999, eps 1e-8, gradient norm clipped at 10, rate
// 0.01, the runtime's defaults). Used by the baselines below.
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

// ---- function approximator: the mail robot's gesture net (300 inputs, 5 hidden, 2 classes) ----
// CES: gesture = netLeft.eval(image); gesture.train(label) in training mode. Inputs are
// standardised on both sides (the shipped default): the baseline keeps the same running
// statistics (Welford, updated in training) and evaluates at (x - mean) / sd.
std::vector<std::vector<double>> gesture_images() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> img(2, std::vector<double>(300));
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < 300; ++i)
      img[c][i] = 0.3 * u(rng) + ((i % 20 < 10) == (c == 0) ? 0.5 : 0.0);
  return img;
}

template <bool Train>
void fa_gesture_ces(benchmark::State& state) {
  sample_count n(1000);
  ces::seed(1);
  ces::set_training(Train);
  ces::fa<std::vector<double>, ces::prob<int>> net(ces::fa_name{"netLeft"}, ces::twoLayerNeuronet,
                                                   5);
  const auto img = gesture_images();
  std::size_t k = 0;
  for (auto _ : state) {
    const int label = int(k++ & 1);
    ces::prob<int> g = net.eval(img[std::size_t(label)]);
    if (Train) g.train(label);
    benchmark::DoNotOptimize(&g);
  }
  ces::set_training(false);
}
// By hand: (training: update the input statistics) standardise, forward, softmax; training:
// cross-entropy gradient (p - e_label) backpropagated through W2, tanh, W1, then one Adam step.
template <bool Train>
void fa_gesture_baseline(benchmark::State& state) {
  mlp net(300, 5, 2, 1);
  const std::size_t P = net.W1.size() + net.b1.size() + net.W2.size() + net.b2.size();
  adam opt(P);
  std::vector<double> theta(P), grad(P), dh(net.H);
  const auto img = gesture_images();
  std::size_t k = 0;
  for (auto _ : state) {
    const int label = int(k++ & 1);
    const double* in = img[std::size_t(label)].data();
    if (Train) net.observe(in);
    net.forward(in);
    net.softmax();
    std::vector<double> p = net.out; // the distribution handed back
    benchmark::DoNotOptimize(p.data());
    if (!Train) continue;
    // Gradient of -log p[label] with respect to the logits: p - e_label.
    std::fill(grad.begin(), grad.end(), 0.0);
    double* gW1 = grad.data();
    double* gb1 = gW1 + net.W1.size();
    double* gW2 = gb1 + net.H;
    double* gb2 = gW2 + net.W2.size();
    std::fill(dh.begin(), dh.end(), 0.0);
    for (std::size_t o = 0; o < net.O; ++o) {
      const double d = p[o] - (int(o) == label ? 1.0 : 0.0);
      gb2[o] = d;
      for (std::size_t j = 0; j < net.H; ++j) {
        gW2[o * net.H + j] = d * net.h[j];
        dh[j] += d * net.W2[o * net.H + j];
      }
    }
    for (std::size_t j = 0; j < net.H; ++j) {
      const double da = dh[j] * (1.0 - net.h[j] * net.h[j]);
      gb1[j] = da;
      for (std::size_t i = 0; i < net.I; ++i) gW1[j * net.I + i] = da * net.xs[i];
    }
    // One Adam step over the flat parameter vector (as the runtime keeps it).
    std::copy(net.W1.begin(), net.W1.end(), theta.begin());
    std::copy(net.b1.begin(), net.b1.end(), theta.begin() + long(net.W1.size()));
    std::copy(net.W2.begin(), net.W2.end(), theta.begin() + long(net.W1.size() + net.H));
    std::copy(net.b2.begin(), net.b2.end(), theta.end() - long(net.O));
    opt.step(theta, grad);
    std::copy(theta.begin(), theta.begin() + long(net.W1.size()), net.W1.begin());
    std::copy(theta.begin() + long(net.W1.size()), theta.begin() + long(net.W1.size() + net.H),
              net.b1.begin());
    std::copy(theta.begin() + long(net.W1.size() + net.H), theta.end() - long(net.O),
              net.W2.begin());
    std::copy(theta.end() - long(net.O), theta.end(), net.b2.begin());
  }
}
void fa_eval_train_ces(benchmark::State& s) { fa_gesture_ces<true>(s); }
void fa_eval_train_baseline(benchmark::State& s) { fa_gesture_baseline<true>(s); }
void fa_eval_ces(benchmark::State& s) { fa_gesture_ces<false>(s); }
void fa_eval_baseline(benchmark::State& s) { fa_gesture_baseline<false>(s); }

// ---- one iteration of the mail robot loop of examples/table1.ces (localisation, navigation) ----
// Fixed synthetic sensor data (no simulator); evaluation mode; N = 1000 samples.
constexpr double kXHome = 200.0, kYHome = 500.0, kXGoal = 300.0, kYGoal = 3000.0;
constexpr double kMaxRot = 0.5, kMaxTrans = 30.0, kRotation = 0.02, kTransl = 1.0;
constexpr double kXScale = 400.0, kYScale = 4000.0;

void synthetic_scan(double (&scan)[24]) {
  for (int k = 0; k < 24; ++k) scan[k] = 180.0 + 150.0 * std::sin(0.5 * k + 0.3); // some >= 300
}

// The CES side: the localisation and navigation statements of examples/table1.ces as cesc
// emits them (build/examples/table1.ces-gen/table1.cpp), with the robot's constants and sensors
// replaced by the fixed values above.
struct mail_ces_state {
  ces::fa<std::vector<double>, ces::prob<double>> netSonar{ces::fa_name{"netSonar"},
                                                           ces::twoLayerNeuronet, 5};
  ces::fa<ces::prob<std::vector<double>>, ces::prob<double>> netX{ces::fa_name{"netX"},
                                                                  ces::twoLayerNeuronet, 5};
  ces::fa<ces::prob<std::vector<double>>, ces::prob<double>> netY{ces::fa_name{"netY"},
                                                                  ces::twoLayerNeuronet, 5};
  ces::prob<double> alpha, alphaLocal, probRotation;
  ces::prob<double> thetaLocal, theta, transVel, rotVel;
  ces::prob<double> x, xLocal, y, yLocal, probTransl;
  ces::prob<int> coin = {{0, 0.5}, {1, 0.5}};
  ces::prob<std::vector<double>> newSonar{2};
  double scan[24], scanM[24], t = 0, v = 0;

  mail_ces_state() {
    synthetic_scan(scan);
    reset();
  }
  void reset() {
    alpha = ces::UNIFORM1D(0.0, M_PI);
    theta = ces::UNIFORM1D(0.0, M_PI);
    x = kXHome;
    y = kYHome;
  }
  void step() {
    using namespace ces;
    for (int k = 0; k < 24; ++k) scanM[k] = scan[k] / 100.0;
    alphaLocal = netSonar.eval(scanM) * M_PI;
    alpha = multiply(alpha, alphaLocal);
    probloop(inputs(alphaLocal, coin), outputs(thetaLocal),
             [&](double& alphaLocal, int& coin, double& thetaLocal) {
               if (coin)
                 thetaLocal = alphaLocal;
               else
                 thetaLocal = alphaLocal + M_PI;
             });
    theta = multiply(theta, thetaLocal);
    probloop(inputs(theta), outputs(newSonar), [&](double& theta, std::vector<double>& newSonar) {
      int i = int(theta / M_PI * 12.0);
      int j = (i + 12) % 24;
      if (scan[i] < 300.0) newSonar[0] = scan[i] / 100.0;
      if (scan[j] < 300.0) newSonar[1] = scan[j] / 100.0;
    });
    xLocal = netX.eval(newSonar) * kXScale;
    yLocal = netY.eval(newSonar) * kYScale;
    x = multiply(x, xLocal);
    y = multiply(y, yLocal);

    probRotation = prob<double>(kRotation) + NORMAL1D(0.0, 0.1 * std::fabs(kRotation));
    alpha += probRotation;
    problock(inputs(), outputs(alpha), [&](double& alpha) { if (alpha < 0.0) alpha += M_PI; });
    problock(inputs(), outputs(alpha), [&](double& alpha) { if (alpha >= M_PI) alpha -= M_PI; });
    theta += probRotation;
    problock(inputs(), outputs(theta), [&](double& theta) { if (theta < 0.0) theta += 2.0 * M_PI; });
    problock(inputs(), outputs(theta), [&](double& theta) { if (theta >= 2.0 * M_PI) theta -= 2.0 * M_PI; });
    theta = probtrunc(theta, 0.01);
    probTransl = (prob<double>)kTransl + NORMAL1D(0.0, 0.1 * std::fabs(kTransl));
    x = x + probTransl * cos(theta);
    y = y + probTransl * sin(theta);
    x.truncate(0.01);
    y.truncate(0.01);

    double xGoal = kXGoal, yGoal = kYGoal;
    probloop(inputs(theta, x, y, xGoal, yGoal), outputs(transVel, rotVel),
             [&](double& theta, double& x, double& y, double& xGoal, double& yGoal,
                 double& transVel, double& rotVel) {
               double thetaGoal = atan2(y - yGoal, x - xGoal);
               double thetaDiff = thetaGoal - theta;
               if (thetaDiff < -M_PI) thetaDiff += 2.0 * M_PI;
               if (thetaDiff > M_PI) thetaDiff -= 2.0 * M_PI;
               if (thetaDiff < 0.0)
                 rotVel = kMaxRot;
               else
                 rotVel = -kMaxRot;
               if (fabs(thetaDiff) < 0.75 * M_PI)
                 transVel = 0;
               else
                 transVel = kMaxTrans;
             });
    v = double(rotVel);
    t = double(transVel);
    if (scan[0] < 15.0 || scan[23] < 15.0) t = 0.0;
  }
};

// With fixed odometry and untrained nets the pose drifts (x leaves xLocal's support after a few
// hundred steps and multiply() changes regime), so both sides restart from the initial state
// every 100 iterations and run 20 untimed steps before timing again.
template <class M>
void restart(benchmark::State& state, M& m) {
  state.PauseTiming();
  m.reset();
  for (int k = 0; k < 20; ++k) m.step();
  state.ResumeTiming();
}

void mail_loop_ces(benchmark::State& state) {
  sample_count n(1000);
  ces::seed(1);
  ces::set_training(false);
  mail_ces_state m;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k++ % 100 == 0) restart(state, m);
    m.step();
    benchmark::DoNotOptimize(m.t);
    benchmark::DoNotOptimize(m.v);
  }
}

// The baseline: a hand-written particle filter doing the equivalent work on std::vector, N =
// 1000 particles each for alpha, theta, x, y (equal weights after every resampling).
//  - netSonar: one 24-5-32 forward pass + softmax; N stratified draws over the 32 bins, uniform
//    within one, times pi.
//  - multiply(a, b) of two particle sets: b's density as a histogram with Silverman-width bins
//    (linearly interpolated between bin centres, a small floor so no particle has weight 0), a's
//    particles weighted by it, then systematic resampling back to N.
//  - coin: one fair bit per particle; thetaLocal = alphaLocal or alphaLocal + pi.
//  - newSonar: per particle, the two looked-up ranges (kept from the last iteration if >= 3 m).
//  - xLocal, yLocal: per particle a 2-5-32 forward pass + softmax, one draw from its bins.
//  - odometry: per-particle Gaussian noise added, the wrap-around ifs per particle.
//  - truncate(eps): the histogram density at every particle, the eps share with the lowest
//    density dropped (nth_element), N drawn back uniformly from the rest.
//  - navigation: the rule per particle, then the two means.
struct mail_baseline_state {
  static constexpr std::size_t N = 1000, B = 32;
  mlp netSonar{24, 5, B, 11}, netX{2, 5, B, 12}, netY{2, 5, B, 13};
  std::mt19937_64 rng{1};
  std::uniform_real_distribution<double> u01{0.0, 1.0};
  std::normal_distribution<double> g01{0.0, 1.0};
  std::vector<double> alpha, theta, x, y, alphaLocal, thetaLocal, xLocal, yLocal, sonar0, sonar1;
  std::vector<double> w, tmp, cdf, hist, dens;
  std::vector<std::size_t> order;
  double scan[24], scanM[24], t = 0, v = 0;

  mail_baseline_state()
      : alpha(N), theta(N), x(N, kXHome), y(N, kYHome), alphaLocal(N), thetaLocal(N), xLocal(N),
        yLocal(N), sonar0(N, 0.0), sonar1(N, 0.0), w(N), tmp(N), cdf(B), order(N) {
    synthetic_scan(scan);
    reset();
  }
  void reset() {
    for (auto& a : alpha) a = M_PI * u01(rng);
    for (auto& a : theta) a = M_PI * u01(rng);
    std::fill(x.begin(), x.end(), kXHome);
    std::fill(y.begin(), y.end(), kYHome);
  }
  // Histogram density of `s` (bins of Silverman's width), evaluated at each of `at` into dens.
  void density(const std::vector<double>& s, const std::vector<double>& at) {
    const auto [lo, hi, h] = silverman_spread(s, 1e-9);
    const std::size_t nb = std::min<std::size_t>(std::size_t((hi - lo) / h) + 1, 4096);
    hist.assign(nb, 0.0);
    for (double e : s) hist[std::min(nb - 1, std::size_t((e - lo) / h))] += 1.0;
    const double norm = 1.0 / (double(N) * h), floor = 1e-6 * norm;
    dens.resize(at.size());
    for (std::size_t i = 0; i < at.size(); ++i) {
      const double p = (at[i] - lo) / h - 0.5; // position between bin centres
      const double f = std::floor(p);
      const long b = long(f);
      const double r = p - f;
      const double d0 = (b >= 0 && b < long(nb)) ? hist[std::size_t(b)] : 0.0;
      const double d1 = (b + 1 >= 0 && b + 1 < long(nb)) ? hist[std::size_t(b + 1)] : 0.0;
      dens[i] = ((1.0 - r) * d0 + r * d1) * norm + floor;
    }
  }
  // a := systematic resample of a with weights dens (unnormalised).
  void resample(std::vector<double>& a) {
    double sum = 0.0;
    for (double d : dens) sum += d;
    const double step = sum / double(N);
    double pos = step * u01(rng), cum = dens[0];
    std::size_t j = 0;
    for (std::size_t k = 0; k < N; ++k, pos += step) {
      while (pos > cum && j + 1 < N) cum += dens[++j];
      tmp[k] = a[j];
    }
    a.swap(tmp);
  }
  void multiply(std::vector<double>& a, const std::vector<double>& b) {
    density(b, a);
    resample(a);
  }
  void truncate(std::vector<double>& a, double eps) {
    density(a, a);
    for (std::size_t i = 0; i < N; ++i) order[i] = i;
    const std::size_t drop = std::size_t(eps * double(N));
    std::nth_element(order.begin(), order.begin() + long(drop), order.end(),
                     [&](std::size_t p, std::size_t q) { return dens[p] < dens[q]; });
    std::uniform_int_distribution<std::size_t> pick(drop, N - 1);
    for (auto& e : tmp) e = a[order[pick(rng)]];
    a.swap(tmp);
  }
  // One draw in [0, 1) from the bins of a net's softmax output, given u for the bin.
  double draw_bin(const std::vector<double>& p, double ub) {
    double cum = 0.0;
    std::size_t b = 0;
    for (; b + 1 < B; ++b) {
      cum += p[b];
      if (ub < cum) break;
    }
    return (double(b) + u01(rng)) / double(B);
  }
  void step() {
    for (int k = 0; k < 24; ++k) scanM[k] = scan[k] / 100.0;
    netSonar.forward(scanM);
    netSonar.softmax();
    {
      const double off = u01(rng);
      double cum = netSonar.out[0];
      std::size_t b = 0;
      for (std::size_t k = 0; k < N; ++k) {
        const double pos = (double(k) + off) / double(N);
        while (pos > cum && b + 1 < B) cum += netSonar.out[++b];
        alphaLocal[k] = M_PI * (double(b) + u01(rng)) / double(B);
      }
    }
    multiply(alpha, alphaLocal);
    for (std::size_t i = 0; i < N; ++i)
      thetaLocal[i] = (rng() & 1) ? alphaLocal[i] : alphaLocal[i] + M_PI;
    multiply(theta, thetaLocal);
    double in[2];
    for (std::size_t k = 0; k < N; ++k) {
      int i = int(theta[k] / M_PI * 12.0);
      int j = (i + 12) % 24;
      if (scan[i] < 300.0) sonar0[k] = scan[i] / 100.0;
      if (scan[j] < 300.0) sonar1[k] = scan[j] / 100.0;
      in[0] = sonar0[k];
      in[1] = sonar1[k];
      netX.forward(in);
      netX.softmax();
      xLocal[k] = kXScale * draw_bin(netX.out, u01(rng));
      netY.forward(in);
      netY.softmax();
      yLocal[k] = kYScale * draw_bin(netY.out, u01(rng));
    }
    multiply(x, xLocal);
    multiply(y, yLocal);

    const double sr = std::sqrt(0.1 * std::fabs(kRotation));
    for (std::size_t i = 0; i < N; ++i) {
      const double rot = kRotation + sr * g01(rng);
      alpha[i] += rot;
      if (alpha[i] < 0.0) alpha[i] += M_PI;
      if (alpha[i] >= M_PI) alpha[i] -= M_PI;
      theta[i] += rot;
      if (theta[i] < 0.0) theta[i] += 2.0 * M_PI;
      if (theta[i] >= 2.0 * M_PI) theta[i] -= 2.0 * M_PI;
    }
    truncate(theta, 0.01);
    const double st = std::sqrt(0.1 * std::fabs(kTransl));
    for (std::size_t i = 0; i < N; ++i) {
      const double tr = kTransl + st * g01(rng);
      x[i] += tr * std::cos(theta[i]);
      y[i] += tr * std::sin(theta[i]);
    }
    truncate(x, 0.01);
    truncate(y, 0.01);

    double rv = 0.0, tv = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
      double thetaGoal = std::atan2(y[i] - kYGoal, x[i] - kXGoal);
      double thetaDiff = thetaGoal - theta[i];
      if (thetaDiff < -M_PI) thetaDiff += 2.0 * M_PI;
      if (thetaDiff > M_PI) thetaDiff -= 2.0 * M_PI;
      rv += thetaDiff < 0.0 ? kMaxRot : -kMaxRot;
      tv += std::fabs(thetaDiff) < 0.75 * M_PI ? 0.0 : kMaxTrans;
    }
    v = rv / double(N);
    t = tv / double(N);
    if (scan[0] < 15.0 || scan[23] < 15.0) t = 0.0;
  }
};

void mail_loop_baseline(benchmark::State& state) {
  mail_baseline_state m;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k++ % 100 == 0) restart(state, m);
    m.step();
    benchmark::DoNotOptimize(m.t);
    benchmark::DoNotOptimize(m.v);
  }
}

} // namespace

BENCHMARK(cos_product_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(cos_product_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(multiply_density_ces)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_density_baseline)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_kde_ces)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(multiply_kde_baseline)->RangeMultiplier(10)->Range(1000, 100000)->Unit(benchmark::kMicrosecond);
BENCHMARK(truncate_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(truncate_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(orientation_step_eval_only)->Unit(benchmark::kMicrosecond);
BENCHMARK(orientation_step_train)->Unit(benchmark::kMicrosecond);
BENCHMARK(sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(draw_and_sum_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_ces)->Unit(benchmark::kMillisecond);
BENCHMARK(problock_branch_baseline)->Unit(benchmark::kMillisecond);

BENCHMARK(fa_eval_train_ces)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_train_baseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_ces)->Unit(benchmark::kMicrosecond);
BENCHMARK(fa_eval_baseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(mail_loop_ces)->Unit(benchmark::kMicrosecond);
BENCHMARK(mail_loop_baseline)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
