// Odometry: the alpha motion model's statistics and the robot's systematic errors.
#include "support.hpp"

#include <vector>

using namespace sim_test;

namespace {
constexpr double pi = 3.14159265358979323846;
const char* big_room = "[[[-50,-50],[50,-50],[50,50],[-50,50],[-50,-50]]]";

struct moments {
  double n = 0, sum = 0, sum2 = 0;
  void add(double x) {
    ++n;
    sum += x;
    sum2 += x * x;
  }
  double mean() const { return sum / n; }
  double var() const { return sum2 / n - mean() * mean(); }
};
} // namespace

TEST_CASE("odometry: straight driving, translation scale, noise and heading drift") {
  ces::simulator sim(world_with_walls(big_room), quiet_options());
  const auto& O = sim.get_world().odometry;
  const auto bias = sim.bias();
  sim.set_velocity(40, 0);
  sim.advance(2.0);
  (void)sim.get_odometry();
  const int n = 3000;
  moments ratio, residual, rotation;
  double trans_true = 0;
  for (int i = 0; i < n; ++i) {
    if (i % 100 == 0) sim.set_pose({0, 0, pi / 2}); // stay in the room; a whole interval follows
    const ces::pose2 before = sim.true_pose();
    const ces::odometry_reading r = sim.get_odometry(); // waits for the next reading (0.5 s)
    const ces::pose2 after = sim.true_pose();
    trans_true = std::hypot(after.x - before.x, after.y - before.y);
    REQUIRE(trans_true == Approx(0.2).margin(1e-9));
    ratio.add(r.transl / 100 / trans_true);
    residual.add(r.transl / 100 - trans_true * bias.trans_scale);
    rotation.add(r.rotation);
  }
  const double s_trans = std::sqrt(O.alpha3) * trans_true;   // per reading, m
  const double s_rot = std::sqrt(2 * O.alpha2) * trans_true; // rot1 and rot2, rad
  CHECK(ratio.mean() == Approx(bias.trans_scale).margin(5 * std::sqrt(O.alpha3) / std::sqrt(n)));
  CHECK(std::sqrt(residual.var()) == Approx(s_trans).epsilon(5 * std::sqrt(0.5 / n)));
  CHECK(rotation.mean() == Approx(bias.drift_per_m * trans_true).margin(5 * s_rot / std::sqrt(n)));
  CHECK(std::sqrt(rotation.var()) == Approx(s_rot).epsilon(5 * std::sqrt(0.5 / n)));
  // The systematic error is real: a translation scale visibly off 1 and a heading drift.
  CHECK(std::fabs(bias.trans_scale - 1) >= 0.5 * O.trans_bias);
  CHECK(std::fabs(bias.drift_per_m) >= 0.5 * O.drift);
}

TEST_CASE("odometry: rotation in place, rotation scale and noise") {
  ces::simulator sim(world_with_walls(big_room), quiet_options());
  const auto& O = sim.get_world().odometry;
  const auto bias = sim.bias();
  sim.set_velocity(0, 0.5);
  sim.advance(2.0);
  (void)sim.get_odometry();
  const int n = 3000;
  moments ratio, transl;
  for (int i = 0; i < n; ++i) {
    const ces::odometry_reading r = sim.get_odometry();
    ratio.add(r.rotation / 0.25); // 0.5 rad/s for 0.5 s
    transl.add(r.transl);
  }
  const double s_rel = std::sqrt(O.alpha1); // relative rotation noise per reading
  CHECK(ratio.mean() == Approx(bias.rot_scale).margin(5 * s_rel / std::sqrt(n)));
  CHECK(std::sqrt(ratio.var()) == Approx(s_rel).epsilon(5 * std::sqrt(0.5 / n)));
  // Rotation makes translation noise (alpha4) around a zero translation.
  const double s_tr = std::sqrt(O.alpha4 * 0.25 * 0.25) * 100; // cm
  CHECK(transl.mean() == Approx(0).margin(5 * s_tr / std::sqrt(n)));
  CHECK(std::sqrt(transl.var()) == Approx(s_tr).epsilon(5 * std::sqrt(0.5 / n)));
  CHECK(std::fabs(bias.rot_scale - 1) >= 0.5 * O.rot_bias);
}

TEST_CASE(
    "odometry: a still robot reads no motion and GETODOM sums the readings since the last call") {
  ces::simulator sim(world_with_walls(big_room), quiet_options());
  sim.set_pose({0, 0, 0});
  for (int i = 0; i < 5; ++i) {
    const auto r = sim.get_odometry();
    CHECK(r.rotation == 0);
    CHECK(r.transl == 0);
  }
  sim.set_velocity(40, 0);
  sim.advance(10.0); // 20 readings arrive meanwhile
  const double t0 = sim.time();
  const auto r = sim.get_odometry();
  CHECK(sim.time() == t0); // unread readings: no waiting
  const auto bias = sim.bias();
  const double true_dist = sim.true_pose().x;
  CHECK(r.transl / 100 == Approx(true_dist * bias.trans_scale).margin(0.05 * true_dist));
}

TEST_CASE("odometry: different seeds give different robots") {
  ces::sim_options a = quiet_options(), b = quiet_options();
  a.seed = 1;
  b.seed = 2;
  ces::simulator sa(world_with_walls(big_room), a), sb(world_with_walls(big_room), b);
  CHECK(sa.bias().trans_scale != sb.bias().trans_scale);
  CHECK(sa.bias().drift_per_m != sb.bias().drift_per_m);
}
