// Conversions between ROS messages' conventions (SI units, REP 103 frames) and the robot
// interface's (centimetres, sonar k at -15k degrees), shared by the ROS backend and
// ces_sim_node. Plain functions on plain values: no ROS type here, so they are tested alone.
#pragma once

#include <ces/error.hpp>
#include <ces/robot.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ces::rosconv {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double sonar_spacing = 2 * pi / sonar_count; // 15 degrees

inline double wrap_pi(double a) {
  a = std::remainder(a, 2 * pi);
  return a;
}
inline double wrap_2pi(double a) {
  a = std::fmod(a, 2 * pi);
  if (a < 0) a += 2 * pi;
  return a >= 2 * pi ? 0.0 : a;
}

// ---- The sonar ring as a sensor_msgs/LaserScan ----
//
// ces_sim_node publishes the ring counter-clockwise (REP 103): angle_min = 0, angle_increment =
// +15 degrees, so the scan's index j looks at +15j degrees and holds sonar (24 - j) % 24. The
// backend reads any 24-range scan whose increment is +-15 degrees, whatever angle_min, by each
// range's own angle.
inline std::array<float, sonar_count>
sonar_to_scan_ranges(std::span<const double, sonar_count> cm) {
  std::array<float, sonar_count> r{};
  for (std::size_t j = 0; j < sonar_count; ++j)
    r[j] = static_cast<float>(cm[(sonar_count - j) % sonar_count] / 100.0);
  return r;
}

struct scan_layout {
  double angle_min = 0, angle_increment = 0;
  double range_min = 0, range_max = 0; // m
};

// The 24 readings in centimetres, sonar k at the robot-relative angle -15k degrees. A range
// that is not a number, infinite or beyond range_max reads as range_max (no echo); one below
// range_min as range_min. Throws ces::error saying what is wrong with the layout, naming
// `topic`.
inline void scan_to_sonar(const scan_layout& s, std::span<const float> ranges,
                          std::span<double, sonar_count> out_cm, std::string_view topic) {
  if (ranges.size() != sonar_count)
    throw error(fmt::format("the sonar scan on {} has {} ranges; the ring has {} sonars (a "
                            "sensor_msgs/LaserScan, 15 degrees apart; docs/ros.md)",
                            topic, ranges.size(), sonar_count));
  if (!(std::fabs(std::fabs(s.angle_increment) - sonar_spacing) < 0.01))
    throw error(fmt::format("the sonar scan on {} has angle_increment {} rad; the ring's sonars "
                            "are 15 degrees ({:.4f} rad) apart",
                            topic, s.angle_increment, sonar_spacing));
  if (!(s.range_max > 0) || !(s.range_min >= 0) || !(s.range_min < s.range_max))
    throw error(fmt::format("the sonar scan on {} has range_min {} and range_max {} m", topic,
                            s.range_min, s.range_max));
  for (std::size_t j = 0; j < sonar_count; ++j) {
    const double angle = s.angle_min + static_cast<double>(j) * s.angle_increment;
    // sonar k looks at -15k degrees: k = -angle / 15 degrees (mod 24)
    const long k = std::lround(-angle / sonar_spacing);
    const std::size_t idx = static_cast<std::size_t>(((k % 24) + 24) % 24);
    double m = ranges[j];
    if (!std::isfinite(m) || m > s.range_max) m = s.range_max;
    if (m < s.range_min) m = s.range_min;
    out_cm[idx] = m * 100.0;
  }
}

// ---- Odometry: increments <-> an integrated pose (nav_msgs/Odometry on `odom`) ----
//
// ces_sim_node integrates each reading (rotation, transl) along the chord of its arc: the
// position moves transl along the mid heading theta + rotation / 2, then theta += rotation. The
// backend inverts that between two poses, so a reading goes through ROS unchanged (to rounding).
struct planar_pose {
  double x = 0, y = 0, theta = 0; // m, m, rad
};

inline planar_pose integrate_odometry(planar_pose p, double rotation_rad, double transl_m) {
  const double mid = p.theta + rotation_rad / 2;
  p.x += transl_m * std::cos(mid);
  p.y += transl_m * std::sin(mid);
  p.theta = wrap_pi(p.theta + rotation_rad);
  return p;
}

struct odometry_increment {
  double rotation = 0; // rad
  double transl = 0;   // m, negative when the chord points backwards
};

inline odometry_increment odometry_between(const planar_pose& a, const planar_pose& b) {
  odometry_increment d;
  d.rotation = wrap_pi(b.theta - a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  const double mid = a.theta + d.rotation / 2;
  d.transl = dx * std::cos(mid) + dy * std::sin(mid) >= 0 ? len : -len;
  return d;
}

// Yaw of a unit quaternion (x, y, z, w) about z, and the quaternion of a yaw.
inline double yaw_of(double qx, double qy, double qz, double qw) {
  return std::atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz));
}
struct quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};
inline quaternion quaternion_of_yaw(double yaw) {
  return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
}

// ---- Camera images (sensor_msgs/Image) -> the program's 20 x 15 grey image ----
//
// Encodings read: mono8, mono16, 32FC1, 64FC1 (values in [0, 1]), rgb8, bgr8, rgba8, bgra8
// (grey = 0.299 R + 0.587 G + 0.114 B). Any size at least 20 x 15: each output pixel is the mean
// of the source pixels whose centres fall in its cell. Throws ces::error naming `topic`.
inline void image_to_grey(std::uint32_t width, std::uint32_t height, std::string_view encoding,
                          std::uint32_t step, bool big_endian, std::span<const std::uint8_t> data,
                          std::span<double, image_pixels> out, std::string_view topic) {
  int channels = 0, bytes = 0;
  bool is_float = false;
  if (encoding == "mono8")
    channels = 1, bytes = 1;
  else if (encoding == "mono16")
    channels = 1, bytes = 2;
  else if (encoding == "32FC1")
    channels = 1, bytes = 4, is_float = true;
  else if (encoding == "64FC1")
    channels = 1, bytes = 8, is_float = true;
  else if (encoding == "rgb8" || encoding == "bgr8")
    channels = 3, bytes = 1;
  else if (encoding == "rgba8" || encoding == "bgra8")
    channels = 4, bytes = 1;
  else
    throw error(fmt::format("the image on {} has encoding '{}'; readable: mono8, mono16, 32FC1, "
                            "64FC1, rgb8, bgr8, rgba8, bgra8",
                            topic, encoding));
  if (width < image_width || height < image_height)
    throw error(fmt::format("the image on {} is {} x {}; at least {} x {} is needed", topic, width,
                            height, image_width, image_height));
  const std::size_t row_bytes = static_cast<std::size_t>(width) * channels * bytes;
  if (step < row_bytes || data.size() < static_cast<std::size_t>(step) * height)
    throw error(fmt::format("the image on {} has step {} and {} bytes for {} x {} {}", topic, step,
                            data.size(), width, height, encoding));
  if (big_endian && bytes > 1)
    throw error(fmt::format("the image on {} is big-endian; little-endian is read", topic));
  const bool bgr = encoding[0] == 'b' && channels >= 3;
  auto value = [&](std::size_t off) -> double {
    const std::uint8_t* p = data.data() + off;
    if (bytes == 1) return p[0] / 255.0;
    if (bytes == 2) {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v / 65535.0;
    }
    if (bytes == 4 && is_float) {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    double v;
    std::memcpy(&v, p, 8);
    return v;
  };
  auto grey = [&](std::uint32_t x, std::uint32_t y) {
    const std::size_t off =
        static_cast<std::size_t>(y) * step + static_cast<std::size_t>(x) * channels * bytes;
    if (channels == 1) return value(off);
    const double c0 = value(off), c1 = value(off + 1), c2 = value(off + 2);
    const double r = bgr ? c2 : c0, b = bgr ? c0 : c2;
    return 0.299 * r + 0.587 * c1 + 0.114 * b;
  };
  std::array<double, image_pixels> sum{};
  std::array<int, image_pixels> count{};
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::size_t oy =
        std::min<std::size_t>(image_height - 1, (2 * y + 1) * image_height / (2 * height));
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::size_t ox =
          std::min<std::size_t>(image_width - 1, (2 * x + 1) * image_width / (2 * width));
      sum[oy * image_width + ox] += grey(x, y);
      ++count[oy * image_width + ox];
    }
  }
  for (std::size_t i = 0; i < image_pixels; ++i) {
    const double v = count[i] ? sum[i] / count[i] : 0.0;
    out[i] = std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
  }
}

// A ROS name from a program's file name: letters, digits and '_', not starting with a digit.
inline std::string ros_node_name(std::string_view program) {
  std::string n;
  for (char c : program) n += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  if (n.empty() || std::isdigit(static_cast<unsigned char>(n[0]))) n = "ces_" + n;
  return n;
}

} // namespace ces::rosconv
