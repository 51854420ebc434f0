// The sonar's four-part beam model: proportions of hits, short, maximum and random readings.
#include "support.hpp"

#include <vector>

using namespace sim_test;

TEST_CASE("sonar noise: the four parts in their proportions") {
  // Large shares so each part is measured well; sigma_hit constant so the hit window is known.
  ces::world w = world_with_walls("[[[0,0],[4,0],[4,4],[0,4],[0,0]]]",
                                  R"("sonar": {"z_short": 0.1, "z_max": 0.1, "z_rand": 0.1,
                                      "lambda_short": 1.0, "sigma_hit_const": 0.02,
                                      "sigma_hit_prop": 0.0})");
  ces::simulator sim(w, quiet_options());
  const auto& S = sim.get_world().sonar;
  const double z = 2.0, sigma = 0.02, lo = S.min_range, hi = S.max_range;
  const int n = 40000;
  int at_max = 0, in_window = 0, below = 0, above = 0;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double r = sim.noisy_range(z);
    REQUIRE(r >= lo);
    REQUIRE(r <= hi);
    if (r == hi)
      ++at_max;
    else if (std::fabs(r - z) < 4 * sigma) {
      ++in_window;
      sum += r;
      sum2 += r * r;
    } else if (r < z)
      ++below;
    else
      ++above;
  }
  // The mixture's probabilities of the four regions, from the model's definition.
  const double range = hi - lo, lam = 1.0;
  const double short_norm = 1 - std::exp(-lam * (z - lo));
  auto short_cdf = [&](double x) { return (1 - std::exp(-lam * (x - lo))) / short_norm; };
  const double p_hit_in = 0.7 * 0.9999366575; // P(|N(0,1)| < 4)
  const double p_window =
      p_hit_in + 0.1 * (8 * sigma / range) + 0.1 * (1 - short_cdf(z - 4 * sigma));
  const double p_below = 0.1 * ((z - 4 * sigma - lo) / range) + 0.1 * short_cdf(z - 4 * sigma);
  const double p_above = 0.1 * ((hi - z - 4 * sigma) / range);
  CHECK(at_max / double(n) == Approx(0.1).margin(proportion_tolerance(0.1, n)));
  CHECK(in_window / double(n) == Approx(p_window).margin(proportion_tolerance(p_window, n)));
  CHECK(below / double(n) == Approx(p_below).margin(proportion_tolerance(p_below, n)));
  CHECK(above / double(n) == Approx(p_above).margin(proportion_tolerance(p_above, n)));
  // The hits are centred on the true range with sigma_hit's spread.
  const double mean = sum / in_window, sd = std::sqrt(sum2 / in_window - mean * mean);
  CHECK(mean == Approx(z).margin(5 * sigma / std::sqrt(double(in_window))));
  CHECK(sd == Approx(sigma).epsilon(0.05));
}

TEST_CASE("sonar noise: no echo reads maximum range unless a random or short reading replaces it") {
  ces::simulator sim(ces::default_world(), quiet_options());
  const auto& S = sim.get_world().sonar;
  const int n = 20000;
  int at_max = 0;
  for (int i = 0; i < n; ++i) at_max += sim.noisy_range(S.max_range) == S.max_range;
  const double p = 1 - S.z_rand - S.z_short;
  CHECK(at_max / double(n) == Approx(p).margin(proportion_tolerance(p, n)));
}

TEST_CASE("sonar noise: the built-in sonar's readings of a wall, through GETSONAR's path") {
  // The robot in the corridor, still; sonar 6 looks at the right wall 0.94 m away.
  ces::sim_options o = quiet_options();
  ces::simulator sim(ces::default_world(), o);
  sim.set_pose({1.2, 7.5, 3.14159265358979 / 2});
  const double z = sim.expected_ranges()[6] * 100;
  const auto& S = sim.get_world().sonar;
  const double sigma = (S.sigma_hit_const + S.sigma_hit_prop * z / 100) * 100;
  const int scans = 5000;
  int near = 0, max = 0;
  std::array<double, 24> scan;
  for (int i = 0; i < scans; ++i) {
    sim.get_sonar(scan);
    near += std::fabs(scan[6] - z) < 4 * sigma;
    max += scan[6] == S.max_range * 100;
  }
  // Hits, plus the few random and short readings that fall into the window.
  const double p_near = 1 - S.z_short - S.z_max - S.z_rand;
  CHECK(near / double(scans) >= p_near - proportion_tolerance(p_near, scans));
  CHECK(near / double(scans) <= p_near + 0.01 + proportion_tolerance(p_near, scans));
  CHECK(max / double(scans) == Approx(S.z_max).margin(proportion_tolerance(S.z_max, scans)));
  CHECK(sim.time() == Approx(0.5 * (scans - 1)).margin(1e-9)); // one scan every 0.5 s
}
