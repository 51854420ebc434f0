// A localization run's plan and scores (mcl_run.hpp): the noise-free plan is the reference's own
// motion, the kidnapped plan carries the robot at least 5 m with no odometry for it, a plan is a
// function of its seed, and the scores follow their definitions on hand-made estimates.
#include <ces/mcl_run.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace ces;

namespace {

// A log of n scans along a square path of 4 m sides, a scan every 0.25 m, one second apart.
carmen_log square_log(std::size_t n) {
  carmen_log log;
  log.path = "square.log";
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 0.25 * double(i);
    const int side = int(std::fmod(s, 16.0) / 4.0);
    const double along = std::fmod(s, 4.0);
    const double xs[4] = {along, 4.0, 4.0 - along, 0.0}, ys[4] = {0.0, along, 4.0, 4.0 - along};
    log_scan sc;
    sc.time = double(i);
    sc.reference = {xs[side], ys[side], side * std::numbers::pi / 2};
    sc.scan.ranges.assign(3, 1.0);
    sc.scan.max_range = 10.0;
    log.scans.push_back(sc);
  }
  return log;
}

double distance(const pose2d& a, const pose2d& b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

} // namespace

TEST_CASE("the noise-free plan's odometry moves exactly as the reference") {
  const carmen_log log = square_log(120);
  const mcl_plan plan = plan_mcl_run(log, mcl_mode::tracking, {0, 0, 0, 0}, 3);
  REQUIRE(plan.steps.size() == log.scans.size());
  for (const mcl_step& s : plan.steps) {
    CHECK(distance(s.odometry, s.reference) < 1e-9);
    CHECK(std::abs(wrap_angle(s.odometry.theta - s.reference.theta)) < 1e-9);
  }
}

TEST_CASE("the same seed gives the same noisy plan, another seed another") {
  const carmen_log log = square_log(80);
  const odometry_alphas a = default_odometry_alphas;
  const mcl_plan p1 = plan_mcl_run(log, mcl_mode::tracking, a, 7);
  const mcl_plan p2 = plan_mcl_run(log, mcl_mode::tracking, a, 7);
  const mcl_plan p3 = plan_mcl_run(log, mcl_mode::tracking, a, 8);
  bool differs = false;
  for (std::size_t i = 0; i < p1.steps.size(); ++i) {
    CHECK(p1.steps[i].odometry == p2.steps[i].odometry);
    differs = differs || !(p1.steps[i].odometry == p3.steps[i].odometry);
  }
  CHECK(differs);
}

TEST_CASE("the kidnapped plan carries the robot 5 m or more with no odometry for it") {
  const carmen_log log = square_log(200);
  const mcl_plan plan = plan_mcl_run(log, mcl_mode::kidnapped, {0, 0, 0, 0}, 1);
  REQUIRE(plan.kidnap_step > 0);
  const mcl_step& before = plan.steps[plan.kidnap_step - 1];
  const mcl_step& after = plan.steps[plan.kidnap_step];
  CHECK(after.kidnapped);
  CHECK(before.scan + 1 == 200 * 2 / 5);
  CHECK(after.scan >= 200 * 3 / 5);
  CHECK(distance(before.reference, after.reference) >= 5.0);
  CHECK(after.odometry == before.odometry);
  std::size_t carried = 0;
  for (const mcl_step& s : plan.steps) carried += s.kidnapped;
  CHECK(carried == 1);
}

TEST_CASE("scores: convergence, RMSE after it, the lost share and the recovery") {
  const carmen_log log = square_log(400);
  const mcl_plan plan = plan_mcl_run(log, mcl_mode::kidnapped, {0, 0, 0, 0}, 1);
  mcl_scorer scorer(plan);
  // 5 steps 2 m off, then 0.1 m off until the carry; 20 steps 3 m off after it, then 0.2 m off
  // with one step 0.7 m off (lost) in the middle.
  const std::size_t n = plan.steps.size(), k = plan.kidnap_step;
  for (std::size_t i = 0; i < n; ++i) {
    const pose2d& r = plan.steps[i].reference;
    double off = i < 5 ? 2.0 : i < k ? 0.1 : i < k + 20 ? 3.0 : 0.2;
    if (i == k + 40) off = 0.7;
    scorer.add({r.x + off, r.y, r.theta});
  }
  const mcl_report rep = scorer.finish("dir/square.log", "test", 10, 2.0);
  CHECK(rep.log == "square.log");
  REQUIRE(rep.converged_after_s.has_value());
  CHECK(*rep.converged_after_s == plan.steps[5].time);
  CHECK(*rep.converged_at_fraction == Approx(5.0 / double(n)));
  REQUIRE(rep.recovered_after_s.has_value());
  CHECK(*rep.recovered_after_s == plan.steps[k + 20].time - plan.steps[k].time);
  const double scored = double(k - 5) + double(n - k - 20);
  const double se = double(k - 5) * 0.01 + double(n - k - 21) * 0.04 + 0.49;
  CHECK(rep.position_rmse_m == Approx(std::sqrt(se / scored)).epsilon(1e-12));
  CHECK(rep.max_error_m == Approx(0.7));
  CHECK(rep.lost_fraction == Approx(1.0 / scored));
  CHECK(rep.updates_per_s == Approx(double(n) / 2.0));
}

TEST_CASE("bad plan inputs are refused") {
  CHECK_THROWS_WITH(plan_mcl_run(square_log(1), mcl_mode::tracking, {0, 0, 0, 0}, 1),
                    Catch::Contains("at least 2"));
  CHECK_THROWS_WITH(parse_mcl_mode("sideways"), Catch::Contains("unknown localization mode"));
  CHECK_THROWS_WITH(parse_odometry_alphas("0.1,0.2,x,0"), Catch::Contains("'x' is not a number"));
  CHECK_THROWS_WITH(parse_odometry_alphas("0.1,0.2"), Catch::Contains("four numbers"));
  CHECK_THROWS_WITH(parse_odometry_alphas("0.1,0.2,-1,0"), Catch::Contains("'-1'"));
  CHECK(parse_odometry_alphas("0,0.5,1e-3,2") == odometry_alphas{0, 0.5, 1e-3, 2});
}
