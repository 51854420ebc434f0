// Collisions: counted once per contact, they stop the robot; people keep out of its way.
#include "support.hpp"

using namespace sim_test;

namespace {
constexpr double pi = 3.14159265358979323846;
const char* square_room = "[[[0,0],[4,0],[4,4],[0,4],[0,0]]]";
} // namespace

TEST_CASE("collisions: driving into a wall is one collision and stops the robot") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({2, 2, pi / 2}); // 1.74 m from the wall y = 4
  sim.set_velocity(40, 0);
  sim.advance(10);
  CHECK(sim.stats().collisions == 1);
  CHECK(sim.true_velocity().x == 0);
  CHECK(sim.clearance() >= 0);
  CHECK(sim.clearance() < 0.005);
  CHECK(sim.true_pose().y == Approx(4 - 0.26).margin(0.005));
  // Pushing on in contact is the same collision.
  sim.set_velocity(40, 0);
  sim.advance(3);
  CHECK(sim.stats().collisions == 1);
  // Backing off and driving in again is a second one.
  sim.set_velocity(-20, 0);
  sim.advance(2);
  CHECK(sim.clearance() > 0.2);
  CHECK(sim.stats().collisions == 1);
  sim.set_velocity(40, 0);
  sim.advance(5);
  CHECK(sim.stats().collisions == 2);
}

TEST_CASE("collisions: a round robot turning against a wall does not collide") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({2, 4 - 0.27, 0}); // 1 cm from the wall
  sim.set_velocity(0, 0.5);
  sim.advance(30);
  CHECK(sim.stats().collisions == 0);
}

TEST_CASE("collisions: driving into a person who stands still") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({2, 1, pi / 2});
  sim.people().push_back({2.0, 2.5, 0.0, 0.22, false, 0, 2.0});
  sim.set_velocity(40, 0);
  sim.advance(10);
  CHECK(sim.stats().collisions == 1);
  CHECK(sim.true_pose().y == Approx(2.5 - 0.22 - 0.26).margin(0.005));
}

TEST_CASE("collisions: a person who does not look and walks into the robot counts too") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({2, 2, 0});
  sim.people().push_back({2.0, 0.3, 1.0, 0.22, false, 0, 2.0});
  sim.advance(3);
  CHECK(sim.stats().collisions == 1);
}

namespace {
// Teleports the robot where nobody stands (a teleport onto a person would be a collision).
void move_robot(ces::simulator& sim, ces::pose2 p) {
  for (;;) {
    bool free = true;
    for (const auto& q : sim.people()) free = free && std::hypot(q.x - p.x, q.y - p.y) > 1.5;
    if (free) break;
    sim.advance(0.5);
  }
  sim.set_pose(p);
}
} // namespace

TEST_CASE("collisions: people walking the corridor step round a robot that stands still") {
  ces::sim_options o = quiet_options();
  o.people = true;
  ces::simulator sim(ces::default_world(), o);
  const double xs[] = {1.1, 0.6, 1.6};
  const double ys[] = {2.0, 8.0, 16.0, 28.0, 34.0};
  for (double x : xs)
    for (double y : ys) {
      move_robot(sim, {x, y, pi / 2});
      sim.advance(600);
    }
  CHECK(sim.stats().people_entered > 100);
  CHECK(sim.stats().collisions == 0);
}

TEST_CASE("collisions: people show in the sonar as short readings") {
  ces::sim_options o = quiet_options();
  o.people = true;
  ces::simulator sim(ces::default_world(), o);
  move_robot(sim, {1.1, 16, pi / 2});
  const auto& S = sim.get_world().sonar;
  int ahead = 0, matched = 0;
  std::array<double, 24> s;
  for (int i = 0; i < 8000; ++i) {
    sim.get_sonar(s);
    bool person_ahead = false;
    for (const auto& p : sim.people())
      person_ahead =
          person_ahead || (std::fabs(p.x - 1.1) < 0.15 && p.y - 16 > 1.0 && p.y - 16 < 7.0);
    if (!person_ahead) continue;
    ++ahead;
    const double z = sim.expected_ranges()[0];
    REQUIRE(z < 7.0); // the ray cast sees the person
    const double sigma = S.sigma_hit_const + S.sigma_hit_prop * z;
    matched += std::fabs(s[0] / 100 - z) < 4 * sigma;
  }
  CHECK(ahead > 30);
  CHECK(matched >= 0.85 * ahead);
}

TEST_CASE(
    "collisions: a person held up beside a standing robot gives up, turns back and walks on") {
  // The robot stands 0.32 m ahead of them along their way and 0.5 m across, with the edge of
  // the people's band (x = 1.9 m) keeping them from stepping further aside: too close to pass
  // yet, so they wait; after give_up seconds they turn back, and the robot is then behind them,
  // so they walk away instead of waiting again.
  ces::simulator sim(ces::default_world(), quiet_options());
  move_robot(sim, {1.4, 15.25, pi / 2});
  sim.people().push_back({1.9, 15.57, -1.2, 0.22, true, 0, 1.9});
  sim.advance(30);
  REQUIRE(sim.people().size() <= 1);
  if (!sim.people().empty()) CHECK(std::fabs(sim.people()[0].y - 15.57) > 5.0);
  CHECK(sim.stats().collisions == 0);
}
