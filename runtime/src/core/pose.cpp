// Poses: circular means, covariances, the odometry motion model and uniform poses (design in
// include/ces/pose.hpp). The draws are bulk draws of the one engine (random.hpp), three standard
// normals per sample in one call, so a motion update costs one pass over the samples and its
// result does not depend on the thread count.
#include <ces/engine.hpp>
#include <ces/error.hpp>
#include <ces/learn.hpp>
#include <ces/pose.hpp>

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "kernels/random.hpp"

namespace ces {

double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;
  a = std::fmod(a, two_pi);
  if (a <= -std::numbers::pi) a += two_pi;
  if (a > std::numbers::pi) a -= two_pi;
  return a;
}

pose2d mean(const prob<pose2d>& p) {
  double x = 0.0, y = 0.0, c = 0.0, s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = p.weight(i);
    const pose2d& v = p.values()[i];
    x += w * v.x;
    y += w * v.y;
    c += w * std::cos(v.theta);
    s += w * std::sin(v.theta);
  }
  return {x, y, std::atan2(s, c)};
}

std::array<std::array<double, 3>, 3> covariance(const prob<pose2d>& p) {
  const pose2d m = mean(p);
  std::array<std::array<double, 3>, 3> c{};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double w = p.weight(i);
    const pose2d& v = p.values()[i];
    const double d[3] = {v.x - m.x, v.y - m.y, wrap_angle(v.theta - m.theta)};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c[a][b] += w * d[a] * d[b];
  }
  return c;
}

odometry_motion motion_between(const pose2d& from, const pose2d& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  odometry_motion m;
  m.trans = std::hypot(dx, dy);
  // The decomposition is exact (apply_motion(from, m) == to): the rule for short motions is in
  // the noise, not here.
  m.rot1 = m.trans > 0.0 ? wrap_angle(std::atan2(dy, dx) - from.theta) : 0.0;
  m.rot2 = wrap_angle(to.theta - from.theta - m.rot1);
  return m;
}

odometry_motion motion_noise_sd(const odometry_motion& m, const std::array<double, 4>& alpha) {
  // Shorter than 1 cm the direction of travel is noise: its first rotation carries no noise.
  // A backward motion counts the noise of the forward motion it mirrors (amcl's rule).
  const double r1 =
      m.trans < 0.01 ? 0.0
                     : std::min(std::abs(m.rot1), std::abs(wrap_angle(m.rot1 - std::numbers::pi)));
  const double r2 = std::min(std::abs(m.rot2), std::abs(wrap_angle(m.rot2 - std::numbers::pi)));
  const double t2 = m.trans * m.trans;
  return {std::sqrt(alpha[0] * r1 * r1 + alpha[1] * t2),
          std::sqrt(alpha[2] * t2 + alpha[3] * (r1 * r1 + r2 * r2)),
          std::sqrt(alpha[0] * r2 * r2 + alpha[1] * t2)};
}

pose2d apply_motion(const pose2d& p, const odometry_motion& m) {
  return {p.x + m.trans * std::cos(p.theta + m.rot1), p.y + m.trans * std::sin(p.theta + m.rot1),
          wrap_angle(p.theta + m.rot1 + m.rot2)};
}

prob<pose2d> sample_motion_model_odometry(const prob<pose2d>& x, const pose2d& from,
                                          const pose2d& to, const std::array<double, 4>& alpha) {
  for (std::size_t k = 0; k < 4; ++k)
    if (!(alpha[k] >= 0.0) || !std::isfinite(alpha[k]))
      throw error(fmt::format("sample_motion_model_odometry: alpha{} = {} must be finite and >= 0",
                              k + 1, alpha[k]));
  const odometry_motion m = motion_between(from, to);
  const odometry_motion sd = motion_noise_sd(m, alpha);
  const double sd_rot1 = sd.rot1, sd_trans = sd.trans, sd_rot2 = sd.rot2;
  if (sd_rot1 == 0.0 && sd_trans == 0.0 && sd_rot2 == 0.0) {
    // No noise: the motion applied to every value; exact stays exact.
    std::vector<pose2d> v(x.values());
    for (pose2d& p : v) p = apply_motion(p, m);
    if (x.is_exact()) {
      std::vector<double> w(v.size());
      for (std::size_t i = 0; i < w.size(); ++i) w[i] = x.weight(i);
      return prob<pose2d>::from_weighted_atoms(std::move(v), std::move(w), x.scores());
    }
    return prob<pose2d>::from_checked_samples(std::move(v), x.weights(), {}, x.scores());
  }
  // The source of each result sample: a sampled x is moved sample by sample; an exact x (a known
  // start, a few hypotheses) is drawn from N times, stratified.
  std::vector<pose2d> base;
  detail::scores_ptr scores = x.scores();
  std::vector<double> weights;
  if (x.is_exact()) {
    const std::size_t n = detail::sample_count();
    const auto idx = detail::resample_indices(x.weights_or_null(), x.size(), n);
    base.reserve(n);
    for (auto i : idx) base.push_back(x.values()[i]);
    scores = detail::gather_scores(scores, idx);
  } else {
    base = x.values();
    weights = x.weights();
  }
  const std::size_t n = base.size();
  std::vector<double> z(3 * n);
  detail::draw_normal(z.data(), z.size(), 0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const odometry_motion noisy{m.rot1 - sd_rot1 * z[3 * i], m.trans - sd_trans * z[3 * i + 1],
                                m.rot2 - sd_rot2 * z[3 * i + 2]};
    base[i] = apply_motion(base[i], noisy);
  }
  return prob<pose2d>::from_checked_samples(std::move(base), std::move(weights), {},
                                            std::move(scores));
}

prob<pose2d> uniform_poses(const std::vector<pose2d>& cell_centres, double cell_size) {
  if (cell_centres.empty()) throw error("uniform_poses: no cells to draw from");
  if (!(cell_size >= 0.0) || !std::isfinite(cell_size))
    throw error(fmt::format("uniform_poses: cell size {} must be finite and >= 0", cell_size));
  const std::size_t n = detail::sample_count();
  std::vector<double> u(4 * n);
  detail::draw_uniform(u.data(), u.size(), 0.0, 1.0);
  std::vector<pose2d> v(n);
  const double cells = static_cast<double>(cell_centres.size());
  for (std::size_t i = 0; i < n; ++i) {
    auto c = static_cast<std::size_t>(u[4 * i] * cells);
    if (c >= cell_centres.size()) c = cell_centres.size() - 1;
    const pose2d& centre = cell_centres[c];
    v[i] = {centre.x + (u[4 * i + 1] - 0.5) * cell_size,
            centre.y + (u[4 * i + 2] - 0.5) * cell_size,
            wrap_angle((2.0 * u[4 * i + 3] - 1.0) * std::numbers::pi)};
  }
  return prob<pose2d>::from_checked_samples(std::move(v));
}

} // namespace ces
