// A localization run on a laser log: its plan, its scores and its outputs (design in
// include/ces/mcl_run.hpp; the scores' definitions in docs/localization.md, "Scores").
//
// The plan's noise comes from its own generator (SplitMix64 words, Box-Muller normals), seeded by
// the run's seed alone: the CES program and the peer harness given the same log, mode, alphas and
// seed get the same noisy odometry bit for bit, whatever either draws from the CES engine.
#include <ces/error.hpp>
#include <ces/mcl_run.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <png.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>

#include <ces/atomic_file.hpp>

namespace ces {
namespace {

// SplitMix64 (Steele, Lea and Flood): a small generator whose output is fixed by its seed.
class plan_random {
public:
  explicit plan_random(std::uint64_t seed) : state_(seed ^ 0x6d636c2d706c616eULL) {}
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(next() >> 11) + 1.0) * 0x1.0p-53; // (0, 1]
    const double u2 = static_cast<double>(next() >> 11) * 0x1.0p-53;         // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

private:
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// The reference motion between two poses with the motion model's noise (pose.hpp's model).
odometry_motion noisy_motion(const pose2d& from, const pose2d& to, const odometry_alphas& a,
                             plan_random& rng) {
  odometry_motion m = motion_between(from, to);
  const odometry_motion sd = motion_noise_sd(m, a);
  const double z1 = rng.normal(), z2 = rng.normal(), z3 = rng.normal();
  m.rot1 += sd.rot1 * z1;
  m.trans += sd.trans * z2;
  m.rot2 += sd.rot2 * z3;
  return m;
}

constexpr double lost_distance_m = 0.5;
constexpr std::size_t convergence_scans = 10;

// The first step i >= from whose error and the next convergence_scans - 1 errors are all within
// lost_distance_m, stopping before `to`; `to` when there is none.
std::size_t first_converged(const std::vector<double>& err, std::size_t from, std::size_t to) {
  std::size_t run = 0;
  for (std::size_t i = from; i < to; ++i) {
    run = err[i] <= lost_distance_m ? run + 1 : 0;
    if (run == convergence_scans) return i + 1 - convergence_scans;
  }
  return to;
}

std::string log_file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

} // namespace

mcl_mode parse_mcl_mode(std::string_view name) {
  if (name == "tracking") return mcl_mode::tracking;
  if (name == "global") return mcl_mode::global;
  if (name == "kidnapped") return mcl_mode::kidnapped;
  throw error(fmt::format("unknown localization mode '{}' (tracking, global or kidnapped)", name));
}

std::string_view mcl_mode_name(mcl_mode mode) {
  switch (mode) {
  case mcl_mode::tracking:
    return "tracking";
  case mcl_mode::global:
    return "global";
  case mcl_mode::kidnapped:
    return "kidnapped";
  }
  return "tracking";
}

odometry_alphas parse_odometry_alphas(std::string_view text) {
  odometry_alphas a{};
  std::size_t k = 0, start = 0;
  const std::string s(text);
  while (true) {
    const std::size_t comma = s.find(',', start);
    const std::string part = s.substr(start, comma == std::string::npos ? comma : comma - start);
    if (k == 4) throw error(fmt::format("odometry noise '{}': more than four numbers", text));
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !(v >= 0.0) || !std::isfinite(v))
      throw error(fmt::format("odometry noise '{}': '{}' is not a number >= 0 (expected "
                              "A1,A2,A3,A4)",
                              text, part));
    a[k++] = v;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (k != 4)
    throw error(fmt::format("odometry noise '{}': expected four numbers A1,A2,A3,A4", text));
  return a;
}

mcl_plan plan_mcl_run(const carmen_log& log, mcl_mode mode, const odometry_alphas& alphas,
                      std::uint64_t seed) {
  const std::size_t n = log.scans.size();
  if (n < 2)
    throw error(
        fmt::format("{}: {} laser scans; a localization run needs at least 2", log.path, n));
  mcl_plan plan;
  plan.mode = mode;
  plan.alphas = alphas;
  plan.seed = seed;
  plan.start = log.scans.front().reference;
  // Kidnapped: at 40% of the log the robot is carried, unannounced, to the first scan from 60% on
  // that lies at least 5 m away (the log's part between is not played).
  std::size_t carry_from = n, carry_to = n;
  if (mode == mcl_mode::kidnapped) {
    carry_from = n * 2 / 5;
    const pose2d& here = log.scans[carry_from - 1].reference;
    for (std::size_t j = n * 3 / 5; j < n && carry_to == n; ++j)
      if (std::hypot(log.scans[j].reference.x - here.x, log.scans[j].reference.y - here.y) >= 5.0)
        carry_to = j;
    for (std::size_t j = carry_from; j < n * 3 / 5 && carry_to == n; ++j)
      if (std::hypot(log.scans[j].reference.x - here.x, log.scans[j].reference.y - here.y) >= 5.0)
        carry_to = j;
    if (carry_to == n || carry_to + convergence_scans >= n)
      throw error(fmt::format("{}: no scan after 40% of the log lies 5 m from the robot there; "
                              "the log is too small for the kidnapped mode",
                              log.path));
  }
  plan_random rng(seed);
  pose2d odom = plan.start;
  for (std::size_t i = 0; i < n; ++i) {
    if (i == carry_from) {
      i = carry_to;
      plan.kidnap_step = plan.steps.size();
      plan.steps.push_back({i, log.scans[i].time, odom, log.scans[i].reference, true});
      continue;
    }
    if (!plan.steps.empty()) {
      const pose2d& prev = log.scans[plan.steps.back().scan].reference;
      odom = apply_motion(odom, noisy_motion(prev, log.scans[i].reference, alphas, rng));
    }
    plan.steps.push_back({i, log.scans[i].time, odom, log.scans[i].reference, false});
  }
  return plan;
}

mcl_scorer::mcl_scorer(const mcl_plan& plan) : plan_(&plan) {
  estimates_.reserve(plan.steps.size());
}

void mcl_scorer::add(const pose2d& estimate) {
  if (estimates_.size() == plan_->steps.size())
    throw error("mcl_scorer: more estimates than the plan has steps");
  estimates_.push_back(estimate);
}

mcl_report mcl_scorer::finish(std::string log_name, std::string filter, std::size_t particles,
                              double update_seconds) const {
  const auto& steps = plan_->steps;
  const std::size_t n = estimates_.size();
  mcl_report r;
  r.log = log_file_name(log_name);
  r.mode = std::string(mcl_mode_name(plan_->mode));
  r.filter = std::move(filter);
  r.seed = plan_->seed;
  r.particles = particles;
  r.scans = n;
  r.alphas = plan_->alphas;
  r.update_seconds = update_seconds;
  r.updates_per_s = update_seconds > 0.0 ? static_cast<double>(n) / update_seconds : 0.0;
  std::vector<double> err(n), herr(n);
  for (std::size_t i = 0; i < n; ++i) {
    err[i] =
        std::hypot(estimates_[i].x - steps[i].reference.x, estimates_[i].y - steps[i].reference.y);
    herr[i] = std::abs(wrap_angle(estimates_[i].theta - steps[i].reference.theta));
  }
  const bool kidnapped = plan_->mode == mcl_mode::kidnapped && plan_->kidnap_step < n;
  const std::size_t before_carry = kidnapped ? plan_->kidnap_step : n;
  const std::size_t c = first_converged(err, 0, before_carry);
  // Scored: from convergence to the carry, and from recovery on. Never converged: every step.
  std::vector<char> scored(n, 0);
  if (c < before_carry) {
    r.converged_after_s = steps[c].time;
    r.converged_at_fraction = static_cast<double>(c) / static_cast<double>(n);
    for (std::size_t i = c; i < before_carry; ++i) scored[i] = 1;
  } else {
    std::fill(scored.begin(), scored.begin() + static_cast<std::ptrdiff_t>(before_carry), 1);
  }
  if (kidnapped) {
    const std::size_t rec = first_converged(err, plan_->kidnap_step, n);
    if (rec < n) r.recovered_after_s = steps[rec].time - steps[plan_->kidnap_step].time;
    for (std::size_t i = rec < n ? rec : plan_->kidnap_step; i < n; ++i) scored[i] = 1;
  }
  double se = 0.0, she = 0.0;
  std::size_t count = 0, lost = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!scored[i]) continue;
    ++count;
    se += err[i] * err[i];
    she += herr[i] * herr[i];
    r.max_error_m = std::max(r.max_error_m, err[i]);
    if (err[i] > lost_distance_m) ++lost;
  }
  if (count > 0) {
    r.position_rmse_m = std::sqrt(se / static_cast<double>(count));
    r.heading_rmse_deg = std::sqrt(she / static_cast<double>(count)) * 180.0 / std::numbers::pi;
    r.lost_fraction = static_cast<double>(lost) / static_cast<double>(count);
  }
  return r;
}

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

progress_line::progress_line(std::string what, std::size_t total)
    : what_(std::move(what)), total_(total), terminal_(isatty(STDERR_FILENO) == 1) {}

void progress_line::update(std::size_t done, std::string_view detail) {
  if (!terminal_) return;
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (done < total_ && last_ >= 0.0 && now - last_ < 0.1) return;
  last_ = now;
  const double pct =
      total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
  std::fprintf(stderr, "\r%s: %zu/%zu (%.0f%%) %.*s\033[K", what_.c_str(), done, total_, pct,
               static_cast<int>(detail.size()), detail.data());
  std::fflush(stderr);
}

void progress_line::finish() {
  if (terminal_) std::fprintf(stderr, "\n");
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
