// The camera: four gesture classes, varied, distinguishable; nothing away from home.
#include "support.hpp"

#include <array>
#include <vector>

using namespace sim_test;

namespace {
using image = std::array<double, ces::image_pixels>;

image render(int g, std::mt19937_64& rng) {
  image im;
  ces::render_image(ces::default_world().camera, g, rng, im);
  return im;
}

// Mean brightness of a block of the image (rows r0..r1, columns c0..c1, inclusive).
double block(const image& im, int r0, int r1, int c0, int c1) {
  double s = 0;
  int n = 0;
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c, ++n) s += im[r * ces::image_width + c];
  return s / n;
}
} // namespace

TEST_CASE("camera: images are 300 pixels in [0, 1]") {
  std::mt19937_64 rng(3);
  for (int g = -1; g <= 3; ++g) {
    const image im = render(g, rng);
    for (double v : im) {
      REQUIRE(v >= 0);
      REQUIRE(v <= 1);
    }
  }
}

TEST_CASE("camera: the four gesture classes are learnable, and varied") {
  // Per arm, a logistic regression on the raw pixels (the simplest learner, weaker than
  // Table 1's two-layer nets) trained on fresh images tells raised from lowered on fresh ones.
  std::mt19937_64 rng(11);
  const int train = 2000, test = 1000;
  std::vector<image> xs;
  std::vector<int> gs;
  for (int i = 0; i < train + test; ++i) {
    const int g = static_cast<int>(rng() % 4);
    xs.push_back(render(g, rng));
    gs.push_back(g);
  }
  for (int arm : {1, 2}) {
    std::vector<double> w(ces::image_pixels + 1, 0.0);
    for (int epoch = 0; epoch < 30; ++epoch)
      for (int i = 0; i < train; ++i) {
        double z = w.back();
        for (std::size_t p = 0; p < ces::image_pixels; ++p) z += w[p] * xs[i][p];
        const double err = 1 / (1 + std::exp(-z)) - ((gs[i] & arm) ? 1 : 0);
        for (std::size_t p = 0; p < ces::image_pixels; ++p) w[p] -= 0.05 * err * xs[i][p];
        w.back() -= 0.05 * err;
      }
    int wrong = 0;
    for (int i = train; i < train + test; ++i) {
      double z = w.back();
      for (std::size_t p = 0; p < ces::image_pixels; ++p) z += w[p] * xs[i][p];
      wrong += (z > 0) != ((gs[i] & arm) != 0);
    }
    INFO("arm " << arm);
    CHECK(wrong / double(test) < 0.03);
  }
  // Two images of one class are not the same picture.
  double spread = 0;
  for (int g = 0; g < 4; ++g) {
    const image a = render(g, rng), b = render(g, rng);
    for (std::size_t p = 0; p < ces::image_pixels; ++p)
      spread += std::fabs(a[p] - b[p]) / ces::image_pixels / 4;
  }
  CHECK(spread > 0.05);
}

TEST_CASE("camera: a raised arm brightens the top corner on its side") {
  std::mt19937_64 rng(5);
  const int n = 300;
  double diff_left = 0, diff_right = 0, diff_none = 0;
  for (int i = 0; i < n; ++i) {
    // The same draws for the classes: only the arms differ.
    std::mt19937_64 a = rng, b = rng, c = rng, d = rng;
    rng.discard(1000);
    const image none = render(0, a), left = render(1, b), right = render(2, c), both = render(3, d);
    diff_left += block(left, 0, 4, 0, 9) - block(none, 0, 4, 0, 9);
    diff_right += block(right, 0, 4, 10, 19) - block(none, 0, 4, 10, 19);
    diff_none += block(right, 0, 4, 0, 9) - block(none, 0, 4, 0, 9); // the other side: unchanged
    CHECK(block(both, 0, 4, 0, 19) > block(none, 0, 4, 0, 19));
  }
  CHECK(diff_left / n > 0.03);
  CHECK(diff_right / n > 0.03);
  CHECK(std::fabs(diff_none / n) < 0.005);
}

TEST_CASE("camera: at home the dispatcher shows all four classes and elsewhere nothing") {
  ces::sim_options o = quiet_options();
  o.dispatcher = true;
  ces::simulator sim(ces::default_world(), o);
  std::array<int, 4> seen{};
  image im;
  for (int i = 0; i < 2000; ++i) {
    sim.get_image(im);
    const int g = sim.visible_gesture();
    REQUIRE(g >= 0);
    ++seen[g];
    CHECK(sim.target(ces::target_channel::gesture) == g);
    CHECK(sim.target(ces::target_channel::gesture_left) == double(g & 1));
    CHECK(sim.target(ces::target_channel::gesture_right) == double((g >> 1) & 1));
  }
  for (int g = 0; g < 4; ++g) CHECK(seen[g] > 100);
  // Requests that nobody takes time out and count as requested.
  CHECK(sim.stats().deliveries_requested > 10);
  // Away from home: no person, all targets 0.
  sim.set_pose({1.2, 20, 1.5707963});
  sim.advance(1);
  sim.get_image(im);
  CHECK(sim.visible_gesture() == -1);
  CHECK(sim.target(ces::target_channel::gesture_left) == 0);
  CHECK(sim.target(ces::target_channel::gesture_right) == 0);
  double mean = 0;
  for (double v : im) mean += v / ces::image_pixels;
  const auto& cam = sim.get_world().camera;
  CHECK(mean >= cam.background_min - cam.gradient);
  CHECK(mean <= cam.background_max + cam.gradient);
}

TEST_CASE("camera: the same frame renders the same image") {
  ces::sim_options o = quiet_options();
  o.dispatcher = true;
  ces::simulator a(ces::default_world(), o), b(ces::default_world(), o);
  image ia, ib;
  for (int i = 0; i < 20; ++i) {
    a.get_image(ia);
    b.get_image(ib);
    REQUIRE(ia == ib);
  }
}
