// The Gaussian form against samples and against a hand-written filter (docs/performance.md,
// "Parametric form"): one 1-D Kalman filter step (predict x' = a x + w, update by a reading z) on
//   * kalman1d_parametric: prob<double> in the Gaussian form (NORMAL1D, affine, multiply);
//   * kalman1d_sampled:    the same program with config().parametric = false, N = 1000;
//   * kalman1d_handwritten: the closed-form filter on two doubles;
// and one step of a 2-D constant-velocity tracker (state x, y, vx, vy; predict x' = A x + w,
// update by a position reading z = H x + e) on
//   * tracker2d_parametric: prob<vector<double>> in the Gaussian form (A * x + w, multiply by a
//                            normal_likelihood_nd);
//   * tracker2d_sampled:    the same program with config().parametric = false, N = 1000;
//   * tracker2d_eigen:      the Kalman filter hand-written with Eigen's fixed-size 4 x 4 matrices.
// Run: build/bench/ces_bench_gaussian (one repetition each, the state carried across iterations).
#include <ces/ces.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include <cmath>

namespace {

constexpr double a = 0.95, q = 0.04, r = 0.25;

double reading(std::size_t k) {
  return std::sin(0.1 * double(k)) + 0.3 * std::cos(1.7 * double(k));
}

void kalman_program(benchmark::State& state, bool parametric) {
  ces::config().samples = 1000;
  ces::config().parametric = parametric;
  ces::seed(1);
  ces::prob<double> x = ces::NORMAL1D(0.0, 1.0);
  std::size_t k = 0;
  for (auto _ : state) {
    x = a * x + ces::NORMAL1D(0.0, q);
    x = ces::multiply(x, ces::NORMAL1D(reading(k++), r));
    benchmark::DoNotOptimize(ces::mean(x));
  }
  ces::config().parametric = true;
  state.counters["form_gaussian"] = ces::is_gaussian(x) ? 1 : 0;
}

void kalman1d_parametric(benchmark::State& state) {
  kalman_program(state, true);
}
void kalman1d_sampled(benchmark::State& state) {
  kalman_program(state, false);
}

void kalman1d_handwritten(benchmark::State& state) {
  double m = 0.0, P = 1.0;
  std::size_t k = 0;
  for (auto _ : state) {
    const double z = reading(k++);
    const double mp = a * m, Pp = a * a * P + q;
    const double K = Pp / (Pp + r);
    m = mp + K * (z - mp);
    P = (1.0 - K) * Pp;
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(P);
  }
}

constexpr double dt = 0.1, qa = 0.5;
constexpr double q11 = qa * dt * dt * dt / 3, q12 = qa * dt * dt / 2, q22 = qa * dt;

void tracker_program(benchmark::State& state, bool parametric) {
  ces::config().samples = 1000;
  ces::config().parametric = parametric;
  ces::seed(1);
  const ces::matrix a = {{1, 0, dt, 0}, {0, 1, 0, dt}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  const ces::matrix h = {{1, 0, 0, 0}, {0, 1, 0, 0}};
  const ces::matrix r = {{0.04, 0.01}, {0.01, 0.09}};
  const std::vector<std::vector<double>> q = {
      {q11, 0, q12, 0}, {0, q11, 0, q12}, {q12, 0, q22, 0}, {0, q12, 0, q22}};
  const std::vector<double> zero(4, 0.0);
  ces::prob<std::vector<double>> x =
      ces::NORMALND(zero, {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}});
  const ces::prob<std::vector<double>> w = ces::NORMALND(zero, q);
  std::size_t k = 0;
  for (auto _ : state) {
    const double z0 = reading(k), z1 = reading(k + 1000);
    ++k;
    x = a * x + w;
    x = ces::multiply(x, ces::normal_likelihood_nd({z0, z1}, h, r));
    benchmark::DoNotOptimize(ces::mean(x));
  }
  ces::config().parametric = true;
  state.counters["form_gaussian"] = ces::is_gaussian(x) ? 1 : 0;
}

void tracker2d_parametric(benchmark::State& state) {
  tracker_program(state, true);
}
void tracker2d_sampled(benchmark::State& state) {
  tracker_program(state, false);
}

void tracker2d_eigen(benchmark::State& state) {
  using m4 = Eigen::Matrix4d;
  using m24 = Eigen::Matrix<double, 2, 4>;
  m4 a, q, p = m4::Identity();
  a << 1, 0, dt, 0, 0, 1, 0, dt, 0, 0, 1, 0, 0, 0, 0, 1;
  q << q11, 0, q12, 0, 0, q11, 0, q12, q12, 0, q22, 0, 0, q12, 0, q22;
  m24 h;
  h << 1, 0, 0, 0, 0, 1, 0, 0;
  Eigen::Matrix2d r;
  r << 0.04, 0.01, 0.01, 0.09;
  Eigen::Vector4d m = Eigen::Vector4d::Zero();
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Vector2d z(reading(k), reading(k + 1000));
    ++k;
    m = a * m;
    p = a * p * a.transpose() + q;
    const m24 hp = h * p;
    const Eigen::Matrix2d s = hp * h.transpose() + r;
    const Eigen::LLT<Eigen::Matrix2d> llt(s);
    const m24 gain_t = llt.solve(hp); // K^T
    m += gain_t.transpose() * (z - h * m);
    p -= gain_t.transpose() * hp;
    benchmark::DoNotOptimize(m.data());
    benchmark::DoNotOptimize(p.data());
  }
}

} // namespace

BENCHMARK(kalman1d_parametric);
BENCHMARK(kalman1d_sampled);
BENCHMARK(kalman1d_handwritten);
BENCHMARK(tracker2d_parametric);
BENCHMARK(tracker2d_sampled);
BENCHMARK(tracker2d_eigen);
BENCHMARK_MAIN();
