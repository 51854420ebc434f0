// Poses (pose.hpp): wrapping, the circular mean and covariance of prob<pose2d>, and the odometry
// motion model's moments against their closed forms (5 standard errors at the sample size).
#include <ces/ces.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "support.hpp"

using namespace ces;

TEST_CASE("wrap_angle maps an angle into the half-open interval from -pi to pi") {
  CHECK(wrap_angle(0.5) == 0.5);
  CHECK(wrap_angle(std::numbers::pi) == std::numbers::pi);
  CHECK(wrap_angle(-std::numbers::pi) == Approx(std::numbers::pi));
  CHECK(wrap_angle(3.0 * std::numbers::pi / 2.0) == Approx(-std::numbers::pi / 2.0));
  CHECK(wrap_angle(-7.0) == Approx(-7.0 + 2.0 * std::numbers::pi));
}

TEST_CASE("the mean heading of a cloud across +-pi is its circular mean") {
  const double a = std::numbers::pi - 0.1;
  const prob<pose2d> p = prob<pose2d>::from_atoms({{1.0, 2.0, a}, {3.0, 4.0, -a}}, {0.5, 0.5});
  const pose2d m = mean(p);
  CHECK(m.x == 2.0);
  CHECK(m.y == 3.0);
  CHECK(std::abs(wrap_angle(m.theta - std::numbers::pi)) < 1e-12);
  const auto c = covariance(p);
  CHECK(c[0][0] == 1.0);
  CHECK(c[0][1] == 1.0);
  CHECK(c[2][2] == Approx(0.01).epsilon(1e-9)); // deviations of +-0.1 from pi, not of +-(pi-0.1)
}

TEST_CASE("motion_between and apply_motion invert each other") {
  const pose2d from{1.0, -2.0, 0.3}, to{2.5, -1.0, -2.8};
  const pose2d back = apply_motion(from, motion_between(from, to));
  CHECK(back.x == Approx(to.x).epsilon(1e-12));
  CHECK(back.y == Approx(to.y).epsilon(1e-12));
  CHECK(std::abs(wrap_angle(back.theta - to.theta)) < 1e-12);
}

TEST_CASE("without noise the motion model moves every pose exactly, and exact stays exact") {
  const prob<pose2d> p =
      prob<pose2d>::from_atoms({{0, 0, 0}, {1, 1, std::numbers::pi / 2}}, {0.3, 0.7});
  const prob<pose2d> q = sample_motion_model_odometry(p, {0, 0, 0}, {1, 0, 0}, {0, 0, 0, 0});
  REQUIRE(q.is_exact());
  REQUIRE(q.size() == 2);
  CHECK(mass(q, pose2d{1, 0, 0}) == 0.3);
  const auto s = support(q);
  bool moved_up = false;
  for (const auto& [v, w] : s)
    if (std::abs(v.x - 1.0) < 1e-12 && std::abs(v.y - 2.0) < 1e-12) moved_up = w == 0.7;
  CHECK(moved_up);
}

TEST_CASE("the odometry motion model has Probabilistic Robotics' moments") {
  // A straight metre from the origin: rot1 = rot2 = 0, trans = 1, so the rotations have variance
  // a2 and the translation a3; theta' = rot1' + rot2' has variance 2 a2, and
  // E[x'] = E[trans'] E[cos rot1'] = exp(-a2 / 2).
  const std::size_t n = 40000;
  ces_test::sampling s(n, 31337);
  const std::array<double, 4> alpha{0.1, 0.2, 0.3, 0.4};
  const prob<pose2d> q =
      sample_motion_model_odometry(prob<pose2d>(pose2d{}), {0, 0, 0}, {1, 0, 0}, alpha);
  REQUIRE(q.size() == n);
  double mx = 0, my = 0, mt = 0, vt = 0, vx = 0;
  for (const pose2d& p : q.values()) {
    mx += p.x;
    my += p.y;
    mt += p.theta;
  }
  mx /= n;
  my /= n;
  mt /= n;
  for (const pose2d& p : q.values()) {
    vt += (p.theta - mt) * (p.theta - mt);
    vx += (p.x - mx) * (p.x - mx);
  }
  vt /= n;
  vx /= n;
  const double ex = std::exp(-0.1);
  // Var x' = E[t'^2] E[cos^2 r] - E[x']^2 with E[t'^2] = 1 + a3, E[cos^2 r] = (1 + exp(-2 a2)) / 2.
  const double var_x = 1.3 * (1.0 + std::exp(-0.4)) / 2.0 - ex * ex;
  ces_test::check_within(mx, ex, std::sqrt(var_x / n));
  ces_test::check_within(my, 0.0, std::sqrt(1.3 * (1.0 - std::exp(-0.4)) / 2.0 / n));
  ces_test::check_within(mt, 0.0, std::sqrt(0.4 / n));
  ces_test::check_within(vt, 0.4, 0.4 * std::sqrt(2.0 / n));
  ces_test::check_within(vx, var_x, 2.0 * var_x * std::sqrt(2.0 / n)); // x' is not normal: wider
}

TEST_CASE("a sampled prior keeps its weights through the motion model") {
  ces_test::sampling s(1000, 5);
  std::vector<pose2d> v(1000);
  std::vector<double> w(1000);
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = {double(i), 0.0, 0.0};
    w[i] = double(i + 1);
  }
  double sum = 0;
  for (double x : w) sum += x;
  for (double& x : w) x /= sum;
  const prob<pose2d> p = prob<pose2d>::from_samples(v, w);
  const prob<pose2d> q =
      sample_motion_model_odometry(p, {0, 0, 0}, {0.5, 0, 0}, {0.01, 0.01, 0.01, 0.01});
  REQUIRE(q.weights() == w);
}

TEST_CASE("bad motion-model and uniform-pose parameters are refused") {
  CHECK_THROWS_WITH(
      sample_motion_model_odometry(prob<pose2d>(pose2d{}), {}, {1, 0, 0}, {0, -1, 0, 0}),
      Catch::Contains("alpha2 = -1"));
  CHECK_THROWS_WITH(uniform_poses({}, 0.05), Catch::Contains("no cells"));
}
