// The robot interface with the runtime's prob<> values, as Table 1 uses them.
#include <ces/ces.hpp>
#include <ces/robot.hpp>

#include "support.hpp"
#include "table1_teacher.hpp"

#include <vector>

using namespace sim_test;
using ces::prob;

TEST_CASE("interface: Table 1's robot calls with prob<> values") {
  ces::seed(4);
  const std::size_t samples = ces::config().samples;
  ces::config().samples = 200;
  ces::sim_options o = quiet_options(60);
  ces::set_robot(std::make_unique<ces::simulator>(ces::default_world(), o));
  prob<double> x, y, theta, probTransl, transVel, rotVel;
  x = XHOME;
  y = YHOME;
  theta = M_PI / 2;
  double scan[24], yTargetPlain = 0;
  struct {
    double rotation, transl;
  } odometryData;
  prob<double> yTarget;
  transVel = MAXTRANSVEL;
  rotVel = 0.0;
  int cycles = 0;
  bind_table1_targets();
  ces::bind_target("yTargetPlain", ces::target_channel::y);
  try {
    for (;;) {
      GETSONAR(scan);
      GETODOM(&odometryData);
      probTransl = prob<double>(odometryData.transl) +
                   ces::NORMAL1D(0.0, 0.1 * std::fabs(odometryData.transl));
      y = y + probTransl * sin(theta);
      SETVEL(transVel, rotVel); // prob<double> converts to its expectation
      GETTARGET(&yTarget);      // a prob<> target: the point mass at the truth
      GETTARGET(&yTargetPlain);
      std::vector<double> values, weights;
      for (const auto& [v, p] : ces::support(y)) {
        values.push_back(v);
        weights.push_back(p);
      }
      ces::record_train(values, weights, yTargetPlain);
      CHECK(double(yTarget) == yTargetPlain);
      ++cycles;
      if (scan[0] < 15.0 || scan[23] < 15.0) transVel = 0.0;
    }
  } catch (const ces::time_up&) {
  }
  ces::simulator* sim = ces::current_simulator();
  REQUIRE(sim);
  CHECK(cycles == 121);
  // Dead reckoning along the corridor for a minute: y's estimate follows the truth within the
  // odometry's few per cent.
  const double true_y = sim->true_pose().y * 100;
  CHECK(std::fabs(double(y) - true_y) < 0.06 * (true_y - YHOME) + 10);
  CHECK(sim->stats().n_y == 121);
  ces::unbind_target("yTargetPlain");
  ces::set_robot(nullptr);
  ces::config().samples = samples;
}
