// The figures of docs/localization.md and data/README.md (a measurement, not a test): for each
// log given, its record counts and time span, the read time, the map's build time and size, the
// likelihood field's build time and the cost of one particle's weight.
#include <ces/localization.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    auto t0 = std::chrono::steady_clock::now();
    ces::carmen_log log = ces::read_carmen_log(argv[a]);
    double read_s = seconds_since(t0);
    std::size_t ranges = 0, valid = 0;
    for (const auto& s : log.scans) {
      ranges += s.scan.ranges.size();
      for (std::size_t i = 0; i < s.scan.ranges.size(); ++i) valid += s.scan.valid(i);
    }
    fmt::print("{}: {} scans of {} beams, {} ranges ({} real returns, max_range {} m), {} odometry "
               "records, {} params; scans span {:.1f} s (t {:.3f} .. {:.3f}), {} scan and {} "
               "odometry time decreases, {} zero-stamped odometry records\n",
               argv[a], log.scans.size(), log.scans.empty() ? 0 : log.scans[0].scan.ranges.size(),
               ranges, valid, log.scans.empty() ? 0.0 : log.scans[0].scan.max_range,
               log.odometry.size(), log.params.size(),
               log.scans.empty() ? 0.0 : log.scans.back().time - log.scans.front().time,
               log.scans.empty() ? 0.0 : log.scans.front().time,
               log.scans.empty() ? 0.0 : log.scans.back().time, log.scan_time_decreases,
               log.odometry_time_decreases, log.zero_stamped_odometry);
    t0 = std::chrono::steady_clock::now();
    ces::occupancy_grid map = ces::map_from_log(log);
    double map_s = seconds_since(t0);
    std::size_t occupied = 0, free = 0;
    for (auto c : map.cells) occupied += c == 100, free += c == 0;
    t0 = std::chrono::steady_clock::now();
    ces::likelihood_field field(map);
    double field_s = seconds_since(t0);
    auto beams = field.select(log.scans[log.scans.size() / 2].scan);
    ces::pose2d p = log.scans[log.scans.size() / 2].reference;
    const int calls = 200000;
    double sum = 0;
    // CPU time: the machine may be shared, and one call is short enough to be measured alone.
    std::clock_t c0 = std::clock();
    for (int i = 0; i < calls; ++i)
      sum += field.log_likelihood(beams, {p.x + 1e-5 * (i % 100), p.y, p.theta + 1e-4 * (i % 7)});
    double ll_s = double(std::clock() - c0) / CLOCKS_PER_SEC;
    fmt::print(
        "  read {:.3f} s; map {} x {} cells ({:.1f} m x {:.1f} m, {} occupied, {} free) in "
        "{:.3f} s; field {:.3f} s; log_likelihood of {} beams {:.0f} ns CPU (at the reference: "
        "{:.1f}, mean {:.1f})\n",
        read_s, map.width, map.height, map.width * map.resolution, map.height * map.resolution,
        occupied, free, map_s, field_s, beams.x.size(), ll_s / calls * 1e9,
        field.log_likelihood(beams, p), sum / calls);
    // CES_FIGURES_MAPS=DIR: each map written as DIR/mapN.yaml + .pgm (N: the argument).
    if (std::getenv("CES_FIGURES_MAPS")) {
      std::string out = fmt::format("{}/map{}.yaml", std::getenv("CES_FIGURES_MAPS"), a);
      ces::write_map(map, out);
    }
  }
}
