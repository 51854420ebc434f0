// The ROS conversions (ros/src/convert.hpp): units, the sonar ring's order, odometry through an
// integrated pose, images to 20 x 15 grey, and the errors for messages that cannot be read.
#include "convert.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace ces;
using namespace ces::rosconv;

TEST_CASE("the sonar ring goes through a LaserScan unchanged, sonar k at -15k degrees") {
  std::array<double, sonar_count> cm{};
  for (std::size_t k = 0; k < sonar_count; ++k) cm[k] = 50.0 + 10.0 * static_cast<double>(k);
  const auto ranges = sonar_to_scan_ranges(cm);
  // index j looks at +15j degrees (counter-clockwise): sonar 23 (at -345 = +15 degrees) is j = 1
  CHECK(ranges[0] == Approx(0.5));
  CHECK(ranges[1] == Approx(2.8));
  std::array<double, sonar_count> back{};
  scan_to_sonar({0, sonar_spacing, 0.08, 8.0}, ranges, back, "/sonar");
  for (std::size_t k = 0; k < sonar_count; ++k) CHECK(back[k] == Approx(cm[k]).epsilon(1e-6));
  // the same ring published clockwise from sonar 0 reads the same
  std::vector<float> cw(sonar_count);
  for (std::size_t k = 0; k < sonar_count; ++k) cw[k] = static_cast<float>(cm[k] / 100);
  scan_to_sonar({0, -sonar_spacing, 0.08, 8.0}, cw, back, "/sonar");
  for (std::size_t k = 0; k < sonar_count; ++k) CHECK(back[k] == Approx(cm[k]).epsilon(1e-6));
}

TEST_CASE("no echo reads as the maximum range, too close as the minimum") {
  std::vector<float> r(sonar_count, 1.0f);
  r[0] = std::numeric_limits<float>::infinity();
  r[1] = std::numeric_limits<float>::quiet_NaN();
  r[2] = 0.01f;
  r[3] = 9.5f;
  std::array<double, sonar_count> out{};
  scan_to_sonar({0, sonar_spacing, 0.08, 8.0}, r, out, "/sonar");
  CHECK(out[0] == 800.0);
  CHECK(out[23] == 800.0); // index 1 is sonar 23
  CHECK(out[22] == Approx(8.0));
  CHECK(out[21] == 800.0);
}

TEST_CASE("a scan of the wrong size or spacing is refused, naming the topic") {
  std::array<double, sonar_count> out{};
  std::vector<float> short_scan(23, 1.0f);
  CHECK_THROWS_WITH(scan_to_sonar({0, sonar_spacing, 0.08, 8.0}, short_scan, out, "/b21/sonar"),
                    Catch::Contains("/b21/sonar has 23 ranges; the ring has 24"));
  std::vector<float> ok(sonar_count, 1.0f);
  CHECK_THROWS_WITH(scan_to_sonar({0, 0.01, 0.08, 8.0}, ok, out, "/sonar"),
                    Catch::Contains("angle_increment 0.01"));
  CHECK_THROWS_WITH(scan_to_sonar({0, sonar_spacing, 8.0, 1.0}, ok, out, "/sonar"),
                    Catch::Contains("range_min 8 and range_max 1"));
}

TEST_CASE("odometry readings go through an integrated pose unchanged") {
  std::mt19937_64 e(7);
  std::uniform_real_distribution<double> rot(-0.3, 0.3), tr(-0.25, 0.25);
  planar_pose p{1.0, -2.0, 3.0};
  for (int i = 0; i < 10000; ++i) {
    const double r = rot(e), t = tr(e);
    const planar_pose q = integrate_odometry(p, r, t);
    // through the quaternion of nav_msgs/Odometry, as the backend reads it
    const quaternion qq = quaternion_of_yaw(q.theta);
    const planar_pose read{q.x, q.y, yaw_of(qq.x, qq.y, qq.z, qq.w)};
    const odometry_increment d = odometry_between(p, read);
    REQUIRE(d.rotation == Approx(r).margin(1e-12));
    REQUIRE(d.transl == Approx(t).margin(1e-12));
    p = read;
  }
}

TEST_CASE("images of any size and encoding become the 20 x 15 grey image") {
  std::array<double, image_pixels> out{};
  // 64FC1 at 20 x 15: the same values
  std::vector<double> px(image_pixels);
  for (std::size_t i = 0; i < image_pixels; ++i) px[i] = static_cast<double>(i) / image_pixels;
  std::vector<std::uint8_t> bytes(px.size() * 8);
  std::memcpy(bytes.data(), px.data(), bytes.size());
  image_to_grey(20, 15, "64FC1", 160, false, bytes, out, "/image");
  for (std::size_t i = 0; i < image_pixels; ++i) CHECK(out[i] == px[i]);
  // rgb8 at 40 x 30, a red left half and a white right half: averaged 2 x 2 blocks
  std::vector<std::uint8_t> rgb(40 * 30 * 3);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      std::uint8_t* p = &rgb[(y * 40 + x) * 3];
      p[0] = 255, p[1] = x < 20 ? 0 : 255, p[2] = x < 20 ? 0 : 255;
    }
  image_to_grey(40, 30, "rgb8", 120, false, rgb, out, "/image");
  CHECK(out[0] == Approx(0.299));
  CHECK(out[19] == Approx(1.0));
  CHECK(out[14 * 20 + 9] == Approx(0.299));
  // bgr8 reads the channels the other way round
  image_to_grey(40, 30, "bgr8", 120, false, rgb, out, "/image");
  CHECK(out[0] == Approx(0.114));
}

TEST_CASE("an image that cannot be read is refused, naming the topic and why") {
  std::array<double, image_pixels> out{};
  std::vector<std::uint8_t> d(640 * 480 * 2);
  CHECK_THROWS_WITH(image_to_grey(640, 480, "yuv422", 1280, false, d, out, "/cam"),
                    Catch::Contains("/cam has encoding 'yuv422'"));
  CHECK_THROWS_WITH(image_to_grey(10, 10, "mono8", 10, false, d, out, "/cam"),
                    Catch::Contains("10 x 10; at least 20 x 15"));
  CHECK_THROWS_WITH(
      image_to_grey(640, 480, "mono8", 640, false, std::span(d).first(100), out, "/cam"),
      Catch::Contains("step 640 and 100 bytes"));
}

TEST_CASE("a program's file name becomes a valid ROS node name") {
  CHECK(ros_node_name("ces_spin") == "ces_spin");
  CHECK(ros_node_name("mail-robot.v2") == "mail_robot_v2");
  CHECK(ros_node_name("2robots") == "ces_2robots");
}
