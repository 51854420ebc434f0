// World files: the built-in corridor equals the installed file; bad files are refused clearly.
#include "support.hpp"

using namespace sim_test;

TEST_CASE("world: the built-in corridor is the world file's text") {
  const ces::world file = ces::load_world(CES_SIM_TEST_WORLD);
  const ces::world& built_in = ces::default_world();
  REQUIRE(file.walls.size() == built_in.walls.size());
  for (std::size_t i = 0; i < file.walls.size(); ++i) {
    REQUIRE(file.walls[i].size() == built_in.walls[i].size());
    for (std::size_t j = 0; j < file.walls[i].size(); ++j) {
      CHECK(file.walls[i][j].x == built_in.walls[i][j].x);
      CHECK(file.walls[i][j].y == built_in.walls[i][j].y);
    }
  }
  CHECK(read_text(CES_SIM_TEST_WORLD) == std::string(ces::default_world_json()));
}

TEST_CASE("world: the built-in corridor's size and features") {
  const ces::world& w = ces::default_world();
  double ymin = 1e9, ymax = -1e9;
  for (const auto& line : w.walls)
    for (const auto& p : line) {
      ymin = std::min(ymin, p.y);
      ymax = std::max(ymax, p.y);
    }
  CHECK(ymax - ymin >= 20); // tens of metres long
  CHECK(w.robot.radius * 2 == Approx(0.52));
  CHECK(w.sonar.max_range * 100 > 300 * 2);   // Table 1's "no wall" test at 300 cm stays meaningful
  CHECK(w.timing.scan_period == Approx(0.5)); // about 2 Hz, as the paper's trace
}

TEST_CASE("world: unknown keys, missing keys and bad values are refused with their names") {
  const std::string base =
      R"("walls": [[[0,0],[1,0]]], "home": {"x":0,"y":0,"theta":0}, "a": [0,1], "b": [0,2])";
  CHECK_NOTHROW(ces::parse_world("{" + base + "}"));
  CHECK_THROWS_WITH(ces::parse_world("{" + base + R"(, "colour": 3})"),
                    Catch::Contains("'colour' is not a known key"));
  CHECK_THROWS_WITH(ces::parse_world("{" + base + R"(, "sonar": {"rayz": 3}})"),
                    Catch::Contains("'sonar.rayz' is not a known key"));
  CHECK_THROWS_WITH(ces::parse_world(R"({"walls": [[[0,0],[1,0]]], "a": [0,1], "b": [0,2]})"),
                    Catch::Contains("'home' is missing"));
  CHECK_THROWS_WITH(ces::parse_world("{" + base + R"(, "sonar": {"z_max": 2}})"),
                    Catch::Contains("'sonar.z_max' is 2, must be in [0, 1]"));
  CHECK_THROWS_WITH(
      ces::parse_world("{" + base + R"(, "timing": {"tick": 0.05, "scan_period": 0.52}})"),
      Catch::Contains("whole multiple"));
  CHECK_THROWS_WITH(ces::parse_world("{\"walls\": [[[0,0]]]}"), Catch::Contains("walls[0]"));
  CHECK_THROWS_WITH(ces::parse_world("{ nope"), Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(ces::load_world("/nonexistent/world.json"),
                    Catch::Contains("/nonexistent/world.json"));
}

TEST_CASE("world: another world runs through the same interface") {
  ces::world w = world_with_walls("[[[0,0],[3,0],[3,10],[0,10],[0,0]]]");
  ces::simulator sim(w, quiet_options(5));
  CHECK(sim.constants().xhome == Approx(100));
  CHECK(sim.constants().yb == Approx(900));
  std::array<double, 24> s;
  sim.get_sonar(s);
  CHECK(s[6] == Approx(200 - 26).margin(10)); // the right wall, 2 m away from the centre
}
