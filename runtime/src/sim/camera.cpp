// The camera: 20 x 15 grey images of the person at home (or of nothing elsewhere).
#include <ces/sim.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim_random.hpp"

namespace ces {
namespace {

using namespace sim_detail;

struct capsule {
  double ax, ay, bx, by, half_width;
};

double distance_to_segment(double px, double py, const capsule& c) {
  const double ex = c.bx - c.ax, ey = c.by - c.ay;
  const double len2 = ex * ex + ey * ey;
  double t = len2 > 0 ? ((px - c.ax) * ex + (py - c.ay) * ey) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (c.ax + t * ex), py - (c.ay + t * ey));
}

// Coverage of a pixel by a shape whose edge is `d_edge` away (positive inside): a one-pixel
// linear ramp, a cheap stand-in for area sampling.
double coverage(double d_edge) {
  return std::clamp(0.5 + d_edge, 0.0, 1.0);
}

} // namespace

void render_image(const world::camera_params& cam, int g, std::mt19937_64& rng,
                  std::span<double, image_pixels> out) {
  const double W = static_cast<double>(image_width), H = static_cast<double>(image_height);
  const double background = uniform(rng, cam.background_min, cam.background_max);
  const double gradient = uniform(rng, -cam.gradient, cam.gradient);
  const double contrast = uniform(rng, cam.contrast_min, cam.contrast_max);
  // The person's placement, size and pose (drawn even without a person, so every image costs
  // the same draws).
  const double s = uniform(rng, cam.scale_min, cam.scale_max);
  const double cx = W / 2 + uniform(rng, -cam.shift, cam.shift);
  const double head_y = 3.0 * s + uniform(rng, -0.6, 0.6);
  const double up_angle[2] = {uniform(rng, 0.10, 0.60),
                              uniform(rng, 0.10, 0.60)}; // rad from vertical
  const double down_angle[2] = {uniform(rng, 0.15, 0.50), uniform(rng, 0.15, 0.50)};
  const double lean = uniform(rng, -0.15, 0.15); // the torso's tilt

  std::vector<capsule> parts;
  double head_r = 0;
  if (g >= 0) {
    head_r = 1.35 * s;
    const double shoulder_y = head_y + 2.1 * s;
    const double hip_y = shoulder_y + 6.0 * s;
    const double hip_x = cx + lean * 6.0 * s;
    parts.push_back({cx, shoulder_y, hip_x, hip_y, 1.6 * s});                    // torso
    parts.push_back({hip_x - 0.7 * s, hip_y, hip_x - 1.4 * s, H + 2, 0.75 * s}); // legs
    parts.push_back({hip_x + 0.7 * s, hip_y, hip_x + 1.4 * s, H + 2, 0.75 * s});
    const double arm = 4.6 * s;
    for (int side = 0; side < 2; ++side) {
      const double dir = side == 0 ? -1.0 : 1.0; // 0: the arm on the image's left
      const bool raised = side == 0 ? (g & 1) != 0 : (g & 2) != 0;
      const double sx = cx + dir * 1.5 * s, sy = shoulder_y + 0.3 * s;
      double hx, hy;
      if (raised) {
        hx = sx + dir * arm * std::sin(up_angle[side]);
        hy = sy - arm * std::cos(up_angle[side]);
      } else {
        hx = sx + dir * arm * std::sin(down_angle[side]);
        hy = sy + arm * std::cos(down_angle[side]);
      }
      parts.push_back({sx, sy, hx, hy, 0.6 * s});
    }
  }
  for (std::size_t r = 0; r < image_height; ++r) {
    for (std::size_t c = 0; c < image_width; ++c) {
      const double px = static_cast<double>(c) + 0.5, py = static_cast<double>(r) + 0.5;
      double cov = 0;
      if (g >= 0) {
        cov = coverage(head_r - std::hypot(px - cx, py - head_y));
        for (const capsule& k : parts)
          cov = std::max(cov, coverage(k.half_width - distance_to_segment(px, py, k)));
      }
      const double v =
          background + gradient * (px / W - 0.5) + contrast * cov + cam.noise * normal(rng);
      out[r * image_width + c] = std::clamp(v, 0.0, 1.0);
    }
  }
}

} // namespace ces
