// map_from_log: an occupancy grid from a log's scans at their reference poses.
//
// Two passes over the scans. The first finds the extent: every reference pose and every used
// beam's endpoint (its range capped at map_clearing_range). The second ray-casts each used beam
// with Bresenham's line from the pose's cell to the endpoint's cell, counting a miss in every
// cell before the endpoint and a hit in the endpoint's cell when the beam is a real return that
// was not capped. Counts are per cell (32 bits: a log has far fewer than 2^32 beams). The beams'
// directions are the scan's beam angles rotated by the pose's heading: the angles' sines and
// cosines are computed once per scan layout, the heading's once per scan.
#include <ces/error.hpp>
#include <ces/localization.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace ces {
namespace {

// The unit directions of a scan layout's beams in the laser frame, cached while the layout
// stays the same (in a log it nearly always does).
class beam_directions {
public:
  void update(const laser_scan& s) {
    if (s.angle_min == angle_min_ && s.angle_increment == increment_ &&
        s.ranges.size() == cos_.size())
      return;
    angle_min_ = s.angle_min;
    increment_ = s.angle_increment;
    cos_.resize(s.ranges.size());
    sin_.resize(s.ranges.size());
    for (std::size_t i = 0; i < s.ranges.size(); ++i) {
      cos_[i] = std::cos(s.angle(i));
      sin_[i] = std::sin(s.angle(i));
    }
  }
  double cos(std::size_t i) const { return cos_[i]; }
  double sin(std::size_t i) const { return sin_[i]; }

private:
  double angle_min_ = std::numeric_limits<double>::quiet_NaN(), increment_ = 0.0;
  std::vector<double> cos_, sin_;
};

// Calls f(x, y, hit) for every used beam's endpoint (world metres) and whether it is a hit.
template <typename F>
void for_each_beam(const log_scan& s, beam_directions& dirs, F&& f) {
  dirs.update(s.scan);
  double c = std::cos(s.reference.theta), sn = std::sin(s.reference.theta);
  for (std::size_t i = 0; i < s.scan.ranges.size(); ++i) {
    if (!s.scan.valid(i)) continue;
    double r = s.scan.ranges[i];
    bool hit = r <= map_clearing_range;
    r = std::min(r, map_clearing_range);
    // The beam's direction in the world: the laser-frame direction rotated by the heading.
    double dx = c * dirs.cos(i) - sn * dirs.sin(i);
    double dy = sn * dirs.cos(i) + c * dirs.sin(i);
    f(s.reference.x + r * dx, s.reference.y + r * dy, hit);
  }
}

} // namespace

occupancy_grid map_from_log(const carmen_log& log, double resolution) {
  if (!(resolution > 0) || !std::isfinite(resolution))
    throw error(fmt::format("{}:0: map_from_log: expected a resolution > 0 metres, found {}",
                            log.path, resolution));
  if (log.scans.empty())
    throw error(fmt::format("{}:0: map_from_log: expected laser scans, found none", log.path));

  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  auto extend = [&](double x, double y) {
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  };
  beam_directions dirs;
  for (const log_scan& s : log.scans) {
    if (!std::isfinite(s.reference.x) || !std::isfinite(s.reference.y) ||
        !std::isfinite(s.reference.theta))
      throw error(
          fmt::format("{}:{}: map_from_log: expected a finite reference pose", log.path, s.line));
    extend(s.reference.x, s.reference.y);
    for_each_beam(s, dirs, [&](double x, double y, bool) { extend(x, y); });
  }

  occupancy_grid map;
  map.resolution = resolution;
  double margin = static_cast<double>(map_margin_cells) * resolution;
  map.origin = {std::floor(min_x / resolution) * resolution - margin,
                std::floor(min_y / resolution) * resolution - margin, 0.0};
  double cells_x = std::ceil((max_x - map.origin.x) / resolution) + double(map_margin_cells) + 1;
  double cells_y = std::ceil((max_y - map.origin.y) / resolution) + double(map_margin_cells) + 1;
  constexpr double max_cells = double(std::size_t{1} << 28);
  if (cells_x * cells_y > max_cells)
    throw error(fmt::format("{}:0: map_from_log: expected a map of at most 2^28 cells, found "
                            "{} x {} ({:.0f} m x {:.0f} m at {} m a cell)",
                            log.path, cells_x, cells_y, max_x - min_x, max_y - min_y, resolution));
  map.width = static_cast<std::size_t>(cells_x);
  map.height = static_cast<std::size_t>(cells_y);

  const std::size_t width = map.width;
  std::vector<std::uint32_t> hits(width * map.height), misses(width * map.height);
  const double inv = 1.0 / resolution;
  // Every pose and endpoint is inside the grid by construction; the clamp only guards the last
  // bit of rounding at the far edge.
  auto cell_x = [&](double x) {
    return std::clamp<std::int64_t>(std::int64_t(std::floor((x - map.origin.x) * inv)), 0,
                                    std::int64_t(width) - 1);
  };
  auto cell_y = [&](double y) {
    return std::clamp<std::int64_t>(std::int64_t(std::floor((y - map.origin.y) * inv)), 0,
                                    std::int64_t(map.height) - 1);
  };

  for (const log_scan& s : log.scans) {
    const std::int64_t x0 = cell_x(s.reference.x), y0 = cell_y(s.reference.y);
    for_each_beam(s, dirs, [&](double ex, double ey, bool hit) {
      const std::int64_t x1 = cell_x(ex), y1 = cell_y(ey);
      // Bresenham from (x0, y0) to (x1, y1), the endpoint excluded: err tracks
      // dx * (y - y_line) - dy * (x - x_line), scaled by 2.
      const std::int64_t dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
      const std::int64_t step_x = x0 < x1 ? 1 : -1, step_y = y0 < y1 ? 1 : -1;
      const std::int64_t step_index_y = step_y * std::int64_t(width);
      std::int64_t err = dx + dy;
      std::int64_t index = y0 * std::int64_t(width) + x0;
      const std::int64_t end = y1 * std::int64_t(width) + x1;
      while (index != end) {
        ++misses[std::size_t(index)];
        const std::int64_t e2 = 2 * err;
        if (e2 >= dy) {
          err += dy;
          index += step_x;
        }
        if (e2 <= dx) {
          err += dx;
          index += step_index_y;
        }
      }
      if (hit) ++hits[std::size_t(end)];
    });
  }

  map.cells.assign(width * map.height, occupancy_grid::unknown);
  for (std::size_t i = 0; i < map.cells.size(); ++i) {
    const double h = hits[i], total = double(hits[i]) + double(misses[i]);
    if (hits[i] > 0 && h > map_occupied_ratio * total)
      map.cells[i] = occupancy_grid::occupied;
    else if (misses[i] > 0)
      map.cells[i] = occupancy_grid::free;
  }
  return map;
}

} // namespace ces
