// One localisation scenario, filtered twice: in CES (prob<>, type-I operations, multiply) and with
// Orocos BFL's bootstrap particle filter (the peer a robot programmer would otherwise reach for).
// bench/pf_peer.cpp times one update of each; tests/peer/pf_agreement.cpp checks that both
// reach the same posterior.
//
// Design: both filters run the same model with the same N and the same resampling rule, so the
// only differences are the tools:
//   * 1-D: x' = x + u + N(0, q), z = x + N(0, r); prior N(m0, v0).
//   * 2-D pose (x, y, theta): theta' = theta + omega + N(0, q_theta),
//     x' = x + v cos(theta') + N(0, q_xy), y' = y + v sin(theta') + N(0, q_xy);
//     z = pose + N(0, diag(r_xy, r_xy, r_theta)) (a full pose fix, e.g. from scan matching);
//     prior N(0, diag(p_xy, p_xy, p_theta)). The motion couples theta with x and y, so the
//     state is one joint sample per particle on both sides (prob<vector<double>> in CES).
//   * one update = predict (motion with noise) + weight by the likelihood + resample when the
//     effective sample size 1 / sum(w^2) drops below N / 2 (CES: config().resample_ess; BFL:
//     BootstrapFilter's dynamic resampling threshold).
// Randomness: CES draws from its one engine (ces::seed); BFL draws from its own process-wide
// Boost mt19937 (BFL::rnorm, BFL::runif), which it seeds once with a fixed seed and does not
// let a caller reseed, so a BFL run is reproducible from the start of the process.
// The scenario's truth and measurements come from their own std::mt19937_64 (seeded apart from
// both filters).
#pragma once

#include <ces/ces.hpp>

#include <filter/bootstrapfilter.h>
#include <model/measurementmodel.h>
#include <model/systemmodel.h>
#include <pdf/conditionalpdf.h>
#include <pdf/mcpdf.h>
#include <wrappers/rng/rng.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace ces::pf {

// ---------------------------------------------------------------------------------------------
// Scenarios.

struct scenario1d {
  double u = 0.5;                           // control: displacement per step
  double q = 0.01, r = 0.1;                 // motion and measurement noise variances
  double prior_mean = 0.0, prior_var = 0.1; // the filters' prior
  std::vector<double> truth, z;             // truth[k] after step k's motion; z[k] its reading
};

inline scenario1d make_scenario1d(std::size_t steps, std::uint64_t seed) {
  scenario1d s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  double x = s.prior_mean + std::sqrt(s.prior_var) * g(rng);
  for (std::size_t k = 0; k < steps; ++k) {
    x += s.u + std::sqrt(s.q) * g(rng);
    s.truth.push_back(x);
    s.z.push_back(x + std::sqrt(s.r) * g(rng));
  }
  return s;
}

using pose = std::array<double, 3>; // x, y, theta

struct scenario2d {
  double v = 0.5, omega = 0.1;            // control: forward step and turn per step
  double q_xy = 0.0025, q_theta = 0.0025; // motion noise variances
  double r_xy = 0.09, r_theta = 0.04;     // measurement noise variances
  double p_xy = 0.02, p_theta = 0.01;     // prior variances (mean 0)
  std::vector<pose> truth, z;
};

inline scenario2d make_scenario2d(std::size_t steps, std::uint64_t seed) {
  scenario2d s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  pose p{std::sqrt(s.p_xy) * g(rng), std::sqrt(s.p_xy) * g(rng), std::sqrt(s.p_theta) * g(rng)};
  for (std::size_t k = 0; k < steps; ++k) {
    p[2] += s.omega + std::sqrt(s.q_theta) * g(rng);
    p[0] += s.v * std::cos(p[2]) + std::sqrt(s.q_xy) * g(rng);
    p[1] += s.v * std::sin(p[2]) + std::sqrt(s.q_xy) * g(rng);
    s.truth.push_back(p);
    const double sxy = std::sqrt(s.r_xy), st = std::sqrt(s.r_theta);
    s.z.push_back({p[0] + sxy * g(rng), p[1] + sxy * g(rng), p[2] + st * g(rng)});
  }
  return s;
}

// Weighted mean and standard deviation of one coordinate of a particle set.
struct moments {
  double mean = 0.0, sd = 0.0;
};

template <class Value, class Weight>
moments weighted_moments(std::size_t n, Value value, Weight weight) {
  double sw = 0.0, m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sw += weight(i);
    m += weight(i) * value(i);
  }
  m /= sw;
  double v = 0.0;
  for (std::size_t i = 0; i < n; ++i) v += weight(i) * (value(i) - m) * (value(i) - m);
  return {m, std::sqrt(v / sw)};
}

// Sets config().samples for one filter's work and restores it after.
class scoped_samples {
public:
  explicit scoped_samples(std::size_t n) : old_(config().samples) { config().samples = n; }
  ~scoped_samples() { config().samples = old_; }
  scoped_samples(const scoped_samples&) = delete;
  scoped_samples& operator=(const scoped_samples&) = delete;

private:
  std::size_t old_;
};

// ---------------------------------------------------------------------------------------------
// CES.

// The 1-D filter as a CES program writes it:
//   x = x + NORMAL1D(u, q);  x = multiply(x, NORMAL1D(z, r));
// multiply reweights x's samples by the likelihood's exact density and resamples when the
// effective sample size falls below config().resample_ess (1/2) of N.
class ces_filter1d {
public:
  ces_filter1d(const scenario1d& s, std::size_t n) : s_(s), n_(n) {
    scoped_samples samples(n_);
    x_ = NORMAL1D(s_.prior_mean, s_.prior_var);
  }
  void update(double z) {
    scoped_samples samples(n_);
    x_ = x_ + NORMAL1D(s_.u, s_.q);
    x_ = multiply(x_, NORMAL1D(z, s_.r));
  }
  moments posterior() const {
    return weighted_moments(
        x_.size(), [&](std::size_t i) { return x_.values()[i]; },
        [&](std::size_t i) { return x_.weight(i); });
  }
  const prob<double>& state() const { return x_; }

private:
  const scenario1d& s_;
  std::size_t n_;
  prob<double> x_;
};

// The 2-D pose filter: the motion is a problock over the pose with the three noises as inputs
// (each a library normal, paired with the particles by the joint-draw engine), the measurement
// update a multiply by the pose fix's normal density.
class ces_filter2d {
public:
  ces_filter2d(const scenario2d& s, std::size_t n) : s_(s), n_(n) {
    scoped_samples samples(n_);
    pose_ = NORMALND({0.0, 0.0, 0.0},
                     {{s_.p_xy, 0.0, 0.0}, {0.0, s_.p_xy, 0.0}, {0.0, 0.0, s_.p_theta}});
  }
  void update(const pose& z) {
    scoped_samples samples(n_);
    const prob<double> noise_x = NORMAL1D(0.0, s_.q_xy), noise_y = NORMAL1D(0.0, s_.q_xy);
    const prob<double> noise_theta = NORMAL1D(s_.omega, s_.q_theta);
    const double v = s_.v;
    problock(inputs(noise_x, noise_y, noise_theta), outputs(pose_),
             [v](double& nx, double& ny, double& turn, std::vector<double>& p) {
               p[2] += turn;
               p[0] += v * std::cos(p[2]) + nx;
               p[1] += v * std::sin(p[2]) + ny;
             });
    pose_ = multiply(pose_,
                     NORMALND({z[0], z[1], z[2]},
                              {{s_.r_xy, 0.0, 0.0}, {0.0, s_.r_xy, 0.0}, {0.0, 0.0, s_.r_theta}}));
  }
  moments posterior(std::size_t d) const {
    return weighted_moments(
        pose_.size(), [&](std::size_t i) { return pose_.values()[i][d]; },
        [&](std::size_t i) { return pose_.weight(i); });
  }

  const prob<std::vector<double>>& state() const { return pose_; }

private:
  const scenario2d& s_;
  std::size_t n_;
  prob<std::vector<double>> pose_;
};

// ---------------------------------------------------------------------------------------------
// Orocos BFL: a custom system pdf and measurement pdf (ConditionalPdf subclasses, as BFL's own
// nonlinear particle filter example writes them) in a SystemModel and a MeasurementModel,
// filtered by BFL::BootstrapFilter with dynamic resampling at N / 2 effective samples (BFL
// implements multinomial resampling only: MULTINOMIAL_RS). The 1-D state is a double
// (MCPdf<double>), the pose BFL's ColumnVector (1-based indices).

namespace bfl_models {

inline double normal_density(double d, double var) {
  return std::exp(-0.5 * d * d / var) / std::sqrt(2.0 * M_PI * var);
}

// P(x_k | x_{k-1}, u): conditional arguments 0 = x_{k-1}, 1 = u.
class motion1d final : public BFL::ConditionalPdf<double, double> {
public:
  explicit motion1d(double q) : BFL::ConditionalPdf<double, double>(1, 2), sd_(std::sqrt(q)) {}
  bool SampleFrom(BFL::Sample<double>& one, int, void*) const override {
    one.ValueSet(ConditionalArgumentGet(0) + ConditionalArgumentGet(1) + BFL::rnorm(0.0, sd_));
    return true;
  }

private:
  double sd_;
};

// P(z | x): conditional argument 0 = x.
class reading1d final : public BFL::ConditionalPdf<double, double> {
public:
  explicit reading1d(double r) : BFL::ConditionalPdf<double, double>(1, 1), r_(r) {}
  BFL::Probability ProbabilityGet(const double& z) const override {
    return normal_density(z - ConditionalArgumentGet(0), r_);
  }

private:
  double r_;
};

// P(pose_k | pose_{k-1}, u), u = (v, omega, unused): conditional arguments 0 = pose, 1 = u.
class motion2d final
    : public BFL::ConditionalPdf<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector> {
public:
  motion2d(double q_xy, double q_theta)
      : BFL::ConditionalPdf<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector>(3, 2),
        sd_xy_(std::sqrt(q_xy)), sd_theta_(std::sqrt(q_theta)) {}
  bool SampleFrom(BFL::Sample<MatrixWrapper::ColumnVector>& one, int, void*) const override {
    const MatrixWrapper::ColumnVector& p = ConditionalArgumentGet(0);
    const MatrixWrapper::ColumnVector& u = ConditionalArgumentGet(1);
    MatrixWrapper::ColumnVector next(3);
    next(3) = p(3) + u(2) + BFL::rnorm(0.0, sd_theta_);
    next(1) = p(1) + u(1) * std::cos(next(3)) + BFL::rnorm(0.0, sd_xy_);
    next(2) = p(2) + u(1) * std::sin(next(3)) + BFL::rnorm(0.0, sd_xy_);
    one.ValueSet(next);
    return true;
  }

private:
  double sd_xy_, sd_theta_;
};

// P(z | pose): conditional argument 0 = pose.
class reading2d final
    : public BFL::ConditionalPdf<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector> {
public:
  reading2d(double r_xy, double r_theta)
      : BFL::ConditionalPdf<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector>(3, 1),
        r_xy_(r_xy), r_theta_(r_theta) {}
  BFL::Probability ProbabilityGet(const MatrixWrapper::ColumnVector& z) const override {
    const MatrixWrapper::ColumnVector& p = ConditionalArgumentGet(0);
    return normal_density(z(1) - p(1), r_xy_) * normal_density(z(2) - p(2), r_xy_) *
           normal_density(z(3) - p(3), r_theta_);
  }

private:
  double r_xy_, r_theta_;
};

} // namespace bfl_models

class bfl_filter1d {
public:
  bfl_filter1d(const scenario1d& s, std::size_t n)
      : s_(s), motion_pdf_(s.q), reading_pdf_(s.r), motion_(&motion_pdf_), reading_(&reading_pdf_),
        prior_(static_cast<unsigned>(n), 1) {
    std::vector<BFL::Sample<double>> samples(n);
    for (auto& e : samples) e.ValueSet(BFL::rnorm(s.prior_mean, std::sqrt(s.prior_var)));
    prior_.ListOfSamplesSet(samples);
    filter_ = std::make_unique<BFL::BootstrapFilter<double, double>>(&prior_, 0, 0.5 * double(n),
                                                                     MULTINOMIAL_RS);
  }
  void update(double z) { filter_->Update(&motion_, s_.u, &reading_, z); }
  moments posterior() const {
    const auto& los = filter_->PostGet()->ListOfSamplesGet();
    return weighted_moments(
        los.size(), [&](std::size_t i) { return los[i].ValueGet(); },
        [&](std::size_t i) { return los[i].WeightGet(); });
  }

private:
  const scenario1d& s_;
  bfl_models::motion1d motion_pdf_;
  bfl_models::reading1d reading_pdf_;
  BFL::SystemModel<double> motion_;
  BFL::MeasurementModel<double, double> reading_;
  BFL::MCPdf<double> prior_;
  std::unique_ptr<BFL::BootstrapFilter<double, double>> filter_;
};

class bfl_filter2d {
public:
  bfl_filter2d(const scenario2d& s, std::size_t n)
      : motion_pdf_(s.q_xy, s.q_theta), reading_pdf_(s.r_xy, s.r_theta), motion_(&motion_pdf_),
        reading_(&reading_pdf_), prior_(static_cast<unsigned>(n), 3), u_(3), z_(3) {
    u_(1) = s.v;
    u_(2) = s.omega;
    u_(3) = 0.0;
    std::vector<BFL::Sample<MatrixWrapper::ColumnVector>> samples(
        n, BFL::Sample<MatrixWrapper::ColumnVector>(3));
    for (auto& e : samples) {
      MatrixWrapper::ColumnVector p(3);
      p(1) = BFL::rnorm(0.0, std::sqrt(s.p_xy));
      p(2) = BFL::rnorm(0.0, std::sqrt(s.p_xy));
      p(3) = BFL::rnorm(0.0, std::sqrt(s.p_theta));
      e.ValueSet(p);
    }
    prior_.ListOfSamplesSet(samples);
    filter_ = std::make_unique<
        BFL::BootstrapFilter<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector>>(
        &prior_, 0, 0.5 * double(n), MULTINOMIAL_RS);
  }
  void update(const pose& z) {
    z_(1) = z[0];
    z_(2) = z[1];
    z_(3) = z[2];
    filter_->Update(&motion_, u_, &reading_, z_);
  }
  moments posterior(std::size_t d) const {
    const auto& los = filter_->PostGet()->ListOfSamplesGet();
    return weighted_moments(
        los.size(), [&](std::size_t i) { return los[i].ValueGet()(unsigned(d + 1)); },
        [&](std::size_t i) { return los[i].WeightGet(); });
  }

private:
  bfl_models::motion2d motion_pdf_;
  bfl_models::reading2d reading_pdf_;
  BFL::SystemModel<MatrixWrapper::ColumnVector> motion_;
  BFL::MeasurementModel<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector> reading_;
  BFL::MCPdf<MatrixWrapper::ColumnVector> prior_;
  MatrixWrapper::ColumnVector u_, z_;
  std::unique_ptr<BFL::BootstrapFilter<MatrixWrapper::ColumnVector, MatrixWrapper::ColumnVector>>
      filter_;
};

} // namespace ces::pf
