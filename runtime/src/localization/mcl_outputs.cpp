// What a localization run on a log leaves (include/ces/mcl_run.hpp): report.json, the estimate
// beside the reference at every step (trajectory.csv) and a picture of both paths and the final
// particles on the map (mcl.png, libpng), each written atomically, the report last so that its
// presence says the outputs are complete.
#include <ces/atomic_file.hpp>
#include <ces/error.hpp>
#include <ces/mcl_run.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace ces {

std::string mcl_report_json(const mcl_report& r) {
  nlohmann::ordered_json j;
  j["log"] = r.log;
  j["mode"] = r.mode;
  j["filter"] = r.filter;
  j["seed"] = r.seed;
  j["particles"] = r.particles;
  j["scans"] = r.scans;
  j["position_rmse_m"] = r.position_rmse_m;
  j["heading_rmse_deg"] = r.heading_rmse_deg;
  j["max_error_m"] = r.max_error_m;
  j["lost_fraction"] = r.lost_fraction;
  j["converged_after_s"] =
      r.converged_after_s ? nlohmann::ordered_json(*r.converged_after_s) : nlohmann::ordered_json();
  j["converged_at_fraction"] = r.converged_at_fraction
                                   ? nlohmann::ordered_json(*r.converged_at_fraction)
                                   : nlohmann::ordered_json();
  if (r.mode == "kidnapped")
    j["recovered_after_s"] = r.recovered_after_s ? nlohmann::ordered_json(*r.recovered_after_s)
                                                 : nlohmann::ordered_json();
  j["updates_per_s"] = r.updates_per_s;
  j["update_seconds"] = r.update_seconds;
  j["odom_noise"] = {r.alphas[0], r.alphas[1], r.alphas[2], r.alphas[3]};
  return j.dump(2) + "\n";
}

namespace {

// An RGB picture of the map with paths and particles on it, written as PNG (libpng).
class map_picture {
public:
  explicit map_picture(const occupancy_grid& map) : map_(map) {
    const std::size_t longest = std::max<std::size_t>(1, std::max(map.width, map.height));
    scale_ = longest > 1600 ? 1600.0 / static_cast<double>(longest) : 1.0;
    w_ =
        std::max<std::size_t>(1, static_cast<std::size_t>(static_cast<double>(map.width) * scale_));
    h_ = std::max<std::size_t>(1,
                               static_cast<std::size_t>(static_cast<double>(map.height) * scale_));
    rgb_.assign(w_ * h_ * 3, 0);
    for (std::size_t py = 0; py < h_; ++py)
      for (std::size_t px = 0; px < w_; ++px) {
        const auto cx =
            std::min(map.width - 1, static_cast<std::size_t>(static_cast<double>(px) / scale_));
        const auto cy = std::min(
            map.height - 1, static_cast<std::size_t>(static_cast<double>(h_ - 1 - py) / scale_));
        const std::int8_t c = map.cells[cy * map.width + cx];
        const unsigned char g = c < 0 ? 205 : c >= 50 ? 0 : 254;
        unsigned char* p = &rgb_[(py * w_ + px) * 3];
        p[0] = p[1] = p[2] = g;
      }
  }
  void dot(double x, double y, std::array<unsigned char, 3> colour, int radius) {
    const auto [px, py] = pixel(x, y);
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) put(px + dx, py + dy, colour);
  }
  void line(const pose2d& a, const pose2d& b, std::array<unsigned char, 3> colour) {
    auto [x0, y0] = pixel(a.x, a.y);
    const auto [x1, y1] = pixel(b.x, b.y);
    const long dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const long sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    long e = dx + dy;
    for (int guard = 0; guard < 100000; ++guard) {
      put(x0, y0, colour);
      if (x0 == x1 && y0 == y1) break;
      const long e2 = 2 * e;
      if (e2 >= dy) {
        e += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        e += dx;
        y0 += sy;
      }
    }
  }
  std::string png() const {
    std::string out;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
      png_destroy_write_struct(&png, &info);
      throw error("cannot make a PNG picture (libpng)");
    }
    if (setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      throw error("cannot make a PNG picture (libpng)");
    }
    png_set_write_fn(
        png, &out,
        [](png_structp p, png_bytep data, png_size_t len) {
          static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), len);
        },
        nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(w_), static_cast<png_uint_32>(h_), 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (std::size_t y = 0; y < h_; ++y)
      png_write_row(png, const_cast<png_bytep>(&rgb_[y * w_ * 3]));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return out;
  }

private:
  std::pair<long, long> pixel(double x, double y) const {
    const double cx = (x - map_.origin.x) / map_.resolution * scale_;
    const double cy = (y - map_.origin.y) / map_.resolution * scale_;
    return {static_cast<long>(std::floor(cx)),
            static_cast<long>(h_) - 1 - static_cast<long>(std::floor(cy))};
  }
  void put(long x, long y, std::array<unsigned char, 3> c) {
    if (x < 0 || y < 0 || x >= static_cast<long>(w_) || y >= static_cast<long>(h_)) return;
    unsigned char* p = &rgb_[(static_cast<std::size_t>(y) * w_ + static_cast<std::size_t>(x)) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  const occupancy_grid& map_;
  double scale_ = 1.0;
  std::size_t w_ = 1, h_ = 1;
  std::vector<unsigned char> rgb_;
};

} // namespace

void write_mcl_outputs(const std::string& dir, const mcl_plan& plan, const occupancy_grid& map,
                       const mcl_scorer& scorer, const mcl_report& report,
                       const std::vector<pose2d>& final_particles) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw error(fmt::format("cannot create the output directory '{}': {}", dir, ec.message()));
  const auto& est = scorer.estimates();
  std::string csv = "step,scan,time_s,ref_x,ref_y,ref_theta,est_x,est_y,est_theta,odom_x,odom_y,"
                    "odom_theta,error_m,kidnapped\n";
  for (std::size_t i = 0; i < est.size(); ++i) {
    const mcl_step& s = plan.steps[i];
    csv += fmt::format(
        "{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},"
        "{:.6f},{}\n",
        i, s.scan, s.time, s.reference.x, s.reference.y, s.reference.theta, est[i].x, est[i].y,
        est[i].theta, s.odometry.x, s.odometry.y, s.odometry.theta,
        std::hypot(est[i].x - s.reference.x, est[i].y - s.reference.y), s.kidnapped ? 1 : 0);
  }
  map_picture pic(map);
  for (std::size_t i = 1; i < est.size(); ++i) {
    if (!plan.steps[i].kidnapped)
      pic.line(plan.steps[i - 1].reference, plan.steps[i].reference, {0, 160, 0});
  }
  for (std::size_t i = 1; i < est.size(); ++i) pic.line(est[i - 1], est[i], {220, 0, 0});
  for (const pose2d& p : final_particles) pic.dot(p.x, p.y, {0, 70, 255}, 0);
  if (!est.empty()) pic.dot(est.back().x, est.back().y, {220, 0, 0}, 3);
  const std::string png = pic.png();
  const auto path = [&](const char* name) { return (std::filesystem::path(dir) / name).string(); };
  detail::atomic_write_file(path("trajectory.csv"),
                            fmt::format("cannot write '{}'", path("trajectory.csv")), "file", csv);
  detail::atomic_write_file(path("mcl.png"), fmt::format("cannot write '{}'", path("mcl.png")),
                            "file", png);
  // The report last: its presence says the run's outputs are complete.
  detail::atomic_write_file(path("report.json"),
                            fmt::format("cannot write '{}'", path("report.json")), "file",
                            mcl_report_json(report));
}

} // namespace ces
