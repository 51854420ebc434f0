// Sonar geometry: known poses in known rooms give the ray-cast ranges.
#include "support.hpp"

using namespace sim_test;

namespace {
constexpr double pi = 3.14159265358979323846;
const char* square_room = "[[[0,0],[4,0],[4,4],[0,4],[0,0]]]";
const char* long_corridor = "[[[0,-1],[0,40]],[[2,-1],[2,40]],[[0,-1],[2,-1]],[[0,40],[2,40]]]";
} // namespace

TEST_CASE("sonar geometry: ranges in a square room, by hand") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({2, 2, pi / 2}); // the centre, facing +y
  const auto z = sim.expected_ranges();
  const double ring = 0.26;
  // Sonars 0, 6, 12, 18 look straight at the four walls: 2 m from the centre, less the ring.
  CHECK(z[0] == Approx(2 - ring).margin(1e-9));
  CHECK(z[6] == Approx(2 - ring).margin(1e-9));
  CHECK(z[12] == Approx(2 - ring).margin(1e-9));
  CHECK(z[18] == Approx(2 - ring).margin(1e-9));
  // Sonar 1 looks at 75 degrees; its cone's edge ray (+15 degrees) strikes the wall y = 4 at
  // normal incidence from the transducer at (2 + ring cos 75, 2 + ring sin 75).
  CHECK(z[1] == Approx(2 - ring * std::sin(75 * pi / 180)).margin(1e-9));
  // Sonar 2 at 60 degrees: the nearest ray to normal is 15 degrees off it.
  CHECK(z[2] ==
        Approx((2 - ring * std::sin(60 * pi / 180)) / std::cos(15 * pi / 180)).margin(1e-9));
  // Sonar 3 at 45 degrees: the walls are at 45 degrees incidence (specular), but the central
  // ray meets the corner (4, 4), a corner reflector.
  CHECK(z[3] == Approx((2 - ring * std::cos(45 * pi / 180)) * std::sqrt(2.0)).margin(1e-9));
  // Symmetry: sonar 21 (at 135 degrees) sees the corner (0, 4) the same way.
  CHECK(z[21] == Approx(z[3]).margin(1e-9));
  CHECK(z[23] == Approx(z[1]).margin(1e-9));
}

TEST_CASE("sonar geometry: sonar k looks at the robot-relative angle -15k degrees") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  // Near the wall x = 4, facing +y: sonar 6 (-90 degrees, to the right) sees it at 0.5 m.
  sim.set_pose({3.5, 2, pi / 2});
  auto z = sim.expected_ranges();
  CHECK(z[6] == Approx(0.5 - 0.26).margin(1e-9));
  CHECK(z[18] == Approx(3.5 - 0.26).margin(1e-9));
  // Table 1's convention: sonar int(theta / pi * 12) looks along +x. With theta = pi / 4,
  // that is sonar 3.
  sim.set_pose({3.5, 2, pi / 4});
  z = sim.expected_ranges();
  CHECK(z[3] == Approx(0.5 - 0.26).margin(1e-9));
  CHECK(z[15] == Approx(3.5 - 0.26).margin(1e-9));
}

TEST_CASE("sonar geometry: a wall at grazing incidence reads maximum range (specular)") {
  ces::simulator sim(world_with_walls(long_corridor), quiet_options());
  sim.set_pose({1, 10, pi / 2});
  const auto z = sim.expected_ranges();
  const double max = sim.get_world().sonar.max_range;
  CHECK(z[6] == Approx(1 - 0.26).margin(1e-9)); // the side walls, head on
  CHECK(z[18] == Approx(1 - 0.26).margin(1e-9));
  CHECK(z[0] == max); // the end wall is 30 m away: beyond range
  CHECK(z[3] == max); // 45 degrees: the whole cone strikes the walls at 30..60 degrees
  CHECK(z[2] == max); // 60 degrees: the nearest ray is still 45 degrees off normal
  CHECK(z[4] ==
        Approx((1 - 0.26 * std::cos(30 * pi / 180)) / std::cos(15 * pi / 180)).margin(1e-9));
  CHECK(z[12] == max); // the end wall behind is 11 m away: beyond range
}

TEST_CASE("sonar geometry: the inner corner of a door recess returns an echo") {
  // The same corridor with and without a 15 cm recess in the right wall at y in [10, 11].
  const char* recess = "[[[0,-1],[0,40]],[[2,-1],[2,10],[2.15,10],[2.15,11],[2,11],[2,40]],"
                       "[[0,-1],[2,-1]],[[0,40],[2,40]]]";
  ces::simulator flat(world_with_walls(long_corridor), quiet_options());
  ces::simulator door(world_with_walls(recess), quiet_options());
  // Sonar 3 (45 degrees to the right of +y) aimed at the recess' far inner corner.
  const double ring = 0.26, c = std::cos(45 * pi / 180);
  const double y0 = 10.98 - (2.15 - 1 - ring * c) - ring * c;
  flat.set_pose({1, y0, pi / 2});
  door.set_pose({1, y0, pi / 2});
  CHECK(flat.expected_ranges()[3] == flat.get_world().sonar.max_range);
  const double d = door.expected_ranges()[3];
  CHECK(d == Approx((2.15 - 1 - ring * c) * std::sqrt(2.0)).margin(0.03));
}

TEST_CASE("sonar geometry: a person is seen as a short reading") {
  ces::simulator sim(world_with_walls(long_corridor), quiet_options());
  sim.set_pose({1, 10, pi / 2});
  sim.people().push_back({1.0, 11.5, 0.0, 0.22, false, 0, 1.0});
  const auto z = sim.expected_ranges();
  CHECK(z[0] == Approx(1.5 - 0.26 - 0.22).margin(1e-9));
  // A person within a sonar's cone but off its axis is still seen (the nearest echo wins).
  CHECK(z[1] < 1.5);
  CHECK(z[23] < 1.5);
}

TEST_CASE("sonar geometry: the readings obey the minimum and maximum range") {
  ces::simulator sim(world_with_walls(square_room), quiet_options());
  sim.set_pose({0.3, 2, pi}); // 4 cm from the wall x = 0 (transducer to wall)
  const auto z = sim.expected_ranges();
  CHECK(z[0] == sim.get_world().sonar.min_range);
  for (double r : z) {
    CHECK(r >= sim.get_world().sonar.min_range);
    CHECK(r <= sim.get_world().sonar.max_range);
  }
}

TEST_CASE("sonar geometry: the built-in corridor's width shows along it") {
  ces::simulator sim(ces::default_world(), quiet_options());
  const double widths[][2] = {{7.5, 2.4}, {16.0, 3.0}, {28.0, 2.2}};
  for (const auto& [y, width] : widths) {
    sim.set_pose({1.1, y, pi / 2});
    const auto z = sim.expected_ranges();
    // The two side sonars measure the width (less the robot's ring).
    CHECK(z[6] + z[18] + 2 * 0.26 == Approx(width).margin(1e-6));
  }
}
