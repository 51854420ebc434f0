// The Gaussian form against samples and against hand-written filters (docs/performance.md,
// "Parametric form"): one 1-D Kalman filter step (predict x' = a x + w, update by a reading z) on
//   * kalman1d_parametric:        prob<double> in the Gaussian form (NORMAL1D, affine, multiply);
//   * kalman1d_sampled:           the same program with config().parametric = false, N = 1000;
//   * kalman1d_handwritten:       the closed-form filter on two doubles, as a user writes it;
//   * kalman1d_handwritten_eigen: the same filter on Eigen 1x1 matrices (F, H, Q, R, P), as a
//                                 user of a matrix library writes it;
//   * kalman1d_handwritten_eigen_dynamic: the same on Eigen::MatrixXd (1x1 at run time), as a
//                                 filter written once for any state dimension is (its
//                                 temporaries are heap-allocated).
// and one step of a 2-D constant-velocity tracker (state x, y, vx, vy; predict x' = A x + w,
// update by a position reading z = H x + e) on
//   * tracker2d_parametric: prob<vector<double>> in the Gaussian form (A * x + w, multiply by a
//                            normal_likelihood_nd);
//   * tracker2d_sampled:    the same program with config().parametric = false, N = 1000;
//   * tracker2d_eigen:      the Kalman filter hand-written with Eigen's fixed-size 4 x 4 matrices.
// Every case reads its readings from one table made before the timed loop, so the figures
// compare the filters, not the reading's sin and cos. Run: build/bench/ces_bench_gaussian (the
// state carried across iterations; --benchmark_repetitions=N for the spread).
#include <ces/ces.hpp>

#include <Eigen/Dense>
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

constexpr double a = 0.95, q = 0.04, r = 0.25;

// The readings, one table for every case (a power of two long: the index wraps by a mask).
constexpr std::size_t reading_count = 4096;
const std::vector<double>& readings() {
  static const std::vector<double> z = [] {
    std::vector<double> v(reading_count);
    for (std::size_t k = 0; k < v.size(); ++k)
      v[k] = std::sin(0.1 * double(k)) + 0.3 * std::cos(1.7 * double(k));
    return v;
  }();
  return z;
}

void kalman_program(benchmark::State& state, bool parametric) {
  const std::vector<double>& z = readings();
  ces::config().samples = 1000;
  ces::config().parametric = parametric;
  ces::seed(1);
  ces::prob<double> x = ces::NORMAL1D(0.0, 1.0);
  std::size_t k = 0;
  for (auto _ : state) {
    x = a * x + ces::NORMAL1D(0.0, q);
    x = ces::multiply(x, ces::NORMAL1D(z[k++ & (reading_count - 1)], r));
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
  const std::vector<double>& z = readings();
  double m = 0.0, P = 1.0;
  std::size_t k = 0;
  for (auto _ : state) {
    const double mp = a * m, Pp = a * a * P + q;
    const double K = Pp / (Pp + r);
    m = mp + K * (z[k++ & (reading_count - 1)] - mp);
    P = (1.0 - K) * Pp;
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(P);
  }
}

void kalman1d_handwritten_eigen(benchmark::State& state) {
  using mat = Eigen::Matrix<double, 1, 1>;
  const std::vector<double>& z = readings();
  const mat F = mat::Constant(a), H = mat::Identity(), Q = mat::Constant(q), R = mat::Constant(r);
  mat x = mat::Zero(), P = mat::Identity();
  std::size_t k = 0;
  for (auto _ : state) {
    x = F * x;
    P = F * P * F.transpose() + Q;
    const mat S = H * P * H.transpose() + R;
    const mat K = P * H.transpose() * S.inverse();
    x = x + K * (mat::Constant(z[k++ & (reading_count - 1)]) - H * x);
    P = (mat::Identity() - K * H) * P;
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}

void kalman1d_handwritten_eigen_dynamic(benchmark::State& state) {
  using mat = Eigen::MatrixXd;
  const std::vector<double>& z = readings();
  const mat F = mat::Constant(1, 1, a), H = mat::Identity(1, 1), Q = mat::Constant(1, 1, q),
            R = mat::Constant(1, 1, r), I = mat::Identity(1, 1);
  mat x = mat::Zero(1, 1), P = mat::Identity(1, 1);
  std::size_t k = 0;
  for (auto _ : state) {
    x = F * x;
    P = F * P * F.transpose() + Q;
    const mat S = H * P * H.transpose() + R;
    const mat K = P * H.transpose() * S.inverse();
    x = x + K * (mat::Constant(1, 1, z[k++ & (reading_count - 1)]) - H * x);
    P = (I - K * H) * P;
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(P.data());
    benchmark::ClobberMemory();
  }
}

constexpr double dt = 0.1, qa = 0.5;
constexpr double q11 = qa * dt * dt * dt / 3, q12 = qa * dt * dt / 2, q22 = qa * dt;

void tracker_program(benchmark::State& state, bool parametric) {
  const std::vector<double>& z = readings();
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
    const double z0 = z[k & (reading_count - 1)], z1 = z[(k + 1000) & (reading_count - 1)];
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
  const std::vector<double>& z = readings();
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
    const Eigen::Vector2d y(z[k & (reading_count - 1)], z[(k + 1000) & (reading_count - 1)]);
    ++k;
    m = a * m;
    p = a * p * a.transpose() + q;
    const m24 hp = h * p;
    const Eigen::Matrix2d s = hp * h.transpose() + r;
    const Eigen::LLT<Eigen::Matrix2d> llt(s);
    const m24 gain_t = llt.solve(hp); // K^T
    m += gain_t.transpose() * (y - h * m);
    p -= gain_t.transpose() * hp;
    benchmark::DoNotOptimize(m.data());
    benchmark::DoNotOptimize(p.data());
  }
}

} // namespace

BENCHMARK(kalman1d_parametric);
BENCHMARK(kalman1d_sampled);
BENCHMARK(kalman1d_handwritten);
BENCHMARK(kalman1d_handwritten_eigen);
BENCHMARK(kalman1d_handwritten_eigen_dynamic);
BENCHMARK(tracker2d_parametric);
BENCHMARK(tracker2d_sampled);
BENCHMARK(tracker2d_eigen);
BENCHMARK_MAIN();
