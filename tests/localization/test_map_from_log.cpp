// map_from_log: a synthetic robot in a rectangular room gets its walls where they are, long
// returns clear only so far, no-return beams clear nothing; the short real log's poses are free.
#include <ces/error.hpp>
#include <ces/localization.hpp>

#include <cmath>
#include <set>

#include "support.hpp"

using Catch::Matchers::Contains;
using ces::occupancy_grid;

namespace {

// The room's walls: x = +-wall_x, y = +-wall_y (inside cells, not on cell lines, at 5 cm).
constexpr double wall_x = 4.02, wall_y = 3.02;

// A full-circle scan of 720 beams at `pose`, each ending on the room's walls.
ces::log_scan room_scan(const ces::pose2d& pose) {
  ces::log_scan s;
  s.reference = pose;
  s.scan.angle_min = -M_PI;
  s.scan.angle_increment = 2 * M_PI / 720;
  s.scan.max_range = 80;
  for (std::size_t i = 0; i < 720; ++i) {
    double a = pose.theta + s.scan.angle(i), dx = std::cos(a), dy = std::sin(a);
    double tx = dx > 0 ? (wall_x - pose.x) / dx : dx < 0 ? (-wall_x - pose.x) / dx : 1e9;
    double ty = dy > 0 ? (wall_y - pose.y) / dy : dy < 0 ? (-wall_y - pose.y) / dy : 1e9;
    s.scan.ranges.push_back(std::min(tx, ty));
  }
  return s;
}

ces::carmen_log room_log() {
  ces::carmen_log log;
  log.path = "room";
  for (ces::pose2d p : {ces::pose2d{0, 0, 0}, ces::pose2d{1.5, 1, 0.7}, ces::pose2d{-2, -1, 2.5},
                        ces::pose2d{2.5, -1.5, -2}, ces::pose2d{-1, 1.8, -0.5}})
    log.scans.push_back(room_scan(p));
  return log;
}

} // namespace

TEST_CASE("map_from_log: the walls of a rectangular room are where they are", "[map_from_log]") {
  const auto map = ces::map_from_log(room_log(), 0.05);
  CHECK(map.resolution == 0.05);
  CHECK(map.origin.theta == 0.0);
  // The extent: the walls plus a margin of 2 to 3 cells.
  CHECK(map.origin.x <= -wall_x - 0.1);
  CHECK(map.origin.x >= -wall_x - 0.15 - 1e-9);
  CHECK(map.origin.y <= -wall_y - 0.1);
  CHECK(map.origin.x + double(map.width) * 0.05 >= wall_x + 0.1);
  CHECK(map.origin.x + double(map.width) * 0.05 <= wall_x + 0.2);

  // The cells the walls pass through.
  std::set<std::size_t> wall;
  auto add = [&](double x, double y) {
    std::size_t ix = 0, iy = 0;
    REQUIRE(map.cell_of(x, y, ix, iy));
    wall.insert(iy * map.width + ix);
  };
  for (double t = -1; t <= 1; t += 0.001) {
    add(t * wall_x, wall_y), add(t * wall_x, -wall_y);
    add(wall_x, t * wall_y), add(-wall_x, t * wall_y);
  }
  std::size_t occupied_walls = 0, interior = 0, interior_free = 0;
  for (std::size_t iy = 0; iy < map.height; ++iy)
    for (std::size_t ix = 0; ix < map.width; ++ix) {
      const std::size_t i = iy * map.width + ix;
      const auto c = map.centre(ix, iy);
      const bool is_wall = wall.count(i) > 0;
      INFO("cell " << ix << "," << iy << " at " << c.x << "," << c.y);
      if (map.is_occupied(ix, iy)) REQUIRE(is_wall); // every obstacle lies on a wall
      occupied_walls += is_wall && map.is_occupied(ix, iy);
      if (std::abs(c.x) > wall_x + 0.05 || std::abs(c.y) > wall_y + 0.05) {
        REQUIRE(map.at(ix, iy) == occupancy_grid::unknown); // beyond the walls: never seen
      } else if (std::abs(c.x) < wall_x - 0.1 && std::abs(c.y) < wall_y - 0.1) {
        ++interior;
        interior_free += map.is_free(ix, iy);
      }
    }
  CHECK(occupied_walls >= wall.size() * 95 / 100);
  CHECK(interior_free >= interior * 99 / 100);
}

TEST_CASE("map_from_log: long returns clear 25 m and mark nothing, no-returns clear nothing",
          "[map_from_log]") {
  ces::carmen_log log;
  log.path = "long";
  ces::log_scan s;
  s.scan.angle_min = 0;
  s.scan.angle_increment = M_PI / 2;
  s.scan.max_range = 80;
  s.scan.ranges = {30.02, 10.02, 80}; // +x beyond the clearing range, +y a wall, -x no return
  log.scans.push_back(s);
  const auto map = ces::map_from_log(log, 0.1);
  auto value = [&](double x, double y) {
    std::size_t ix = 0, iy = 0;
    REQUIRE(map.cell_of(x, y, ix, iy));
    return map.at(ix, iy);
  };
  CHECK(value(10.0, 0.01) == occupancy_grid::free);
  CHECK(value(24.85, 0.01) == occupancy_grid::free);
  std::size_t ix = 0, iy = 0;
  CHECK_FALSE(map.cell_of(25.0 + 0.1 * double(ces::map_margin_cells) + 0.15, 0.01, ix, iy));
  CHECK(value(0.01, 5.01) == occupancy_grid::free);
  CHECK(value(0.01, 10.01) == occupancy_grid::occupied);
  CHECK(value(0.05, 0.05) == occupancy_grid::free);     // the robot's own cell
  CHECK(value(-0.05, 0.01) == occupancy_grid::unknown); // behind it
  CHECK(map.origin.x >= -0.3 - 1e-9);                   // the no-return beam adds no extent
  CHECK(value(-0.15, 0.01) == occupancy_grid::unknown);
  std::size_t occupied = 0;
  for (auto c : map.cells) occupied += c == occupancy_grid::occupied;
  CHECK(occupied == 1);
}

TEST_CASE("map_from_log: a cell hit by few of the beams passing it stays free", "[map_from_log]") {
  // Four scans from the same pose: one ends in the cell at x = 2.05, three pass through it.
  ces::carmen_log log;
  for (double r : {2.05, 3.05, 3.05, 3.05}) {
    ces::log_scan s;
    s.scan.max_range = 80;
    s.scan.ranges = {r};
    log.scans.push_back(s);
  }
  auto map = ces::map_from_log(log, 0.1);
  std::size_t ix = 0, iy = 0;
  REQUIRE(map.cell_of(2.05, 0.01, ix, iy));
  CHECK(map.is_free(ix, iy)); // 1 / (1 + 3) = 0.25, not above map_occupied_ratio
  log.scans.pop_back();
  map = ces::map_from_log(log, 0.1);
  REQUIRE(map.cell_of(2.05, 0.01, ix, iy));
  CHECK(map.is_occupied(ix, iy)); // 1 / (1 + 2) > 0.25
}

TEST_CASE("map_from_log refuses bad input", "[map_from_log][errors]") {
  CHECK_THROWS_WITH(ces::map_from_log(room_log(), 0.0),
                    Contains("room:0: map_from_log: expected a resolution > 0 metres, found 0"));
  CHECK_THROWS_WITH(ces::map_from_log(room_log(), -1.0), Contains("found -1"));
  ces::carmen_log empty;
  empty.path = "empty.log";
  CHECK_THROWS_WITH(ces::map_from_log(empty),
                    Contains("empty.log:0: map_from_log: expected laser scans, found none"));
}

TEST_CASE("map_from_log of the short real log: the robot's poses are free",
          "[map_from_log][data]") {
  auto log = ces::read_carmen_log(CES_LOCALIZATION_DATA "/short/intel-first150.log.gz");
  auto map = ces::map_from_log(log);
  std::size_t free = 0;
  for (const auto& s : log.scans) {
    std::size_t ix = 0, iy = 0;
    REQUIRE(map.cell_of(s.reference.x, s.reference.y, ix, iy));
    free += map.is_free(ix, iy);
  }
  CHECK(free == log.scans.size());
}
