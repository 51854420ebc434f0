// The simulator's geometry and sonar (docs/simulator.md, "Sonar"): the world's walls as
// segments with their corners, the segments within sonar range of the robot, the ray casting of
// each transducer's cone against walls and people (an echo only from a surface seen within the
// incidence limit, or from a concave corner), and the beam model's noise on the expected range.
#include <ces/sim.hpp>

#include <algorithm>
#include <cmath>

#include "sim_random.hpp"
#include "simulator_state.hpp"

namespace ces {

using namespace sim_detail;

void simulator::impl::build_geometry() {
  for (const auto& line : w.walls)
    for (std::size_t i = 1; i < line.size(); ++i) {
      segment s;
      s.a = line[i - 1];
      s.b = line[i];
      const vec2 e = sub(s.b, s.a);
      const double len = std::hypot(e.x, e.y);
      s.n = {-e.y / len, e.x / len};
      segs.push_back(s);
    }
  std::vector<vec2> pts;
  for (const auto& line : w.walls)
    for (const vec2& p : line) {
      bool dup = false;
      for (const vec2& q : pts) dup = dup || std::hypot(p.x - q.x, p.y - q.y) < 1e-9;
      if (!dup) pts.push_back(p);
    }
  for (const vec2& p : pts) {
    corner c;
    c.p = p;
    for (int i = 0; i < static_cast<int>(segs.size()); ++i) {
      const segment& s = segs[i];
      corner::other o{i, {}, 0};
      if (std::hypot(p.x - s.a.x, p.y - s.a.y) < 1e-9)
        o.far[o.n_far++] = s.b;
      else if (std::hypot(p.x - s.b.x, p.y - s.b.y) < 1e-9)
        o.far[o.n_far++] = s.a;
      else if (distance_to_segment(p, s) < 1e-9) {
        o.far[o.n_far++] = s.a;
        o.far[o.n_far++] = s.b;
      } else
        continue;
      c.others.push_back(o);
    }
    if (c.others.size() < 2) continue; // a free end is no corner
    const int ci = static_cast<int>(corners.size());
    for (const auto& o : c.others) segs[o.seg].corners.push_back(ci);
    corners.push_back(std::move(c));
  }
}

void simulator::impl::update_near(bool force) {
  const double margin = 1.0;
  if (!force && std::hypot(pose.x - near_centre.x, pose.y - near_centre.y) < margin * 0.5) return;
  near.clear();
  near_centre = {pose.x, pose.y};
  const double reach = w.sonar.max_range + w.sonar.ring_radius + margin;
  for (int i = 0; i < static_cast<int>(segs.size()); ++i)
    if (distance_to_segment(near_centre, segs[i]) <= reach) near.push_back(i);
}

// A concave corner near the hit point on segment si, seen from origin o?
bool simulator::impl::concave_corner_near(int si, vec2 hit, vec2 o) const {
  const segment& s = segs[si];
  const double r = w.sonar.corner_radius;
  if (r <= 0) return false;
  const double side_o = dot(sub(o, s.a), s.n);
  for (int ci : s.corners) {
    const corner& c = corners[ci];
    if (std::hypot(hit.x - c.p.x, hit.y - c.p.y) > r) continue;
    for (const auto& other : c.others) {
      if (other.seg == si) continue;
      for (int k = 0; k < other.n_far; ++k) {
        const double side_q = dot(sub(other.far[k], s.a), s.n);
        if (side_q * side_o > 1e-12) return true;
      }
    }
  }
  return false;
}

// The echo range of one ray (m from the transducer), inf when it returns none.
double simulator::impl::cast_ray(vec2 o, vec2 d) const {
  double best = inf;
  int best_seg = -1;
  for (int i : near) {
    const segment& s = segs[i];
    const vec2 e = sub(s.b, s.a);
    const double den = cross(d, e);
    if (std::fabs(den) < 1e-12) continue;
    const vec2 ao = sub(s.a, o);
    const double t = cross(ao, e) / den;
    if (t <= 1e-9 || t >= best) continue;
    const double u = cross(ao, d) / den;
    if (u < 0 || u > 1) continue;
    best = t;
    best_seg = i;
  }
  int best_person = -1;
  for (int k = 0; k < static_cast<int>(people.size()); ++k) {
    const person_state& p = people[k];
    const vec2 oc{o.x - p.x, o.y - p.y};
    const double b = dot(oc, d);
    const double c = dot(oc, oc) - p.radius * p.radius;
    double t;
    if (c <= 0)
      t = 0; // the transducer is inside the person
    else {
      const double disc = b * b - c;
      if (disc < 0) continue;
      t = -b - std::sqrt(disc);
      if (t <= 0) continue;
    }
    if (t < best) {
      best = t;
      best_person = k;
      best_seg = -1;
    }
  }
  if (best == inf) return inf;
  if (best_person >= 0) {
    const person_state& p = people[best_person];
    if (best <= 0) return 0;
    const vec2 h{o.x + best * d.x, o.y + best * d.y};
    const vec2 n{(h.x - p.x) / p.radius, (h.y - p.y) / p.radius};
    return std::fabs(dot(d, n)) >= cos_person ? best : inf;
  }
  const segment& s = segs[best_seg];
  if (std::fabs(dot(d, s.n)) >= cos_wall) return best;
  const vec2 h{o.x + best * d.x, o.y + best * d.y};
  return concave_corner_near(best_seg, h, o) ? best : inf;
}

std::array<double, sonar_count> simulator::impl::expected() const {
  std::array<double, sonar_count> r{};
  const auto& S = w.sonar;
  for (std::size_t k = 0; k < sonar_count; ++k) {
    const double phi = pose.theta - static_cast<double>(k) * (pi / 12);
    const vec2 o{pose.x + S.ring_radius * std::cos(phi), pose.y + S.ring_radius * std::sin(phi)};
    double best = inf;
    for (double beta : ray_offsets) {
      const double a = phi + beta;
      best = std::min(best, cast_ray(o, {std::cos(a), std::sin(a)}));
    }
    r[k] = best >= S.max_range ? S.max_range : std::max(best, S.min_range);
  }
  return r;
}

double simulator::impl::noisy(double z) {
  const auto& S = w.sonar;
  double u = uniform(rng_sonar);
  if (u < S.z_rand) return uniform(rng_sonar, S.min_range, S.max_range);
  u -= S.z_rand;
  if (u < S.z_max) return S.max_range;
  u -= S.z_max;
  if (u < S.z_short) {
    const double lo = S.min_range, hi = std::min(z, S.max_range);
    if (hi <= lo) return lo;
    const double q = uniform(rng_sonar);
    return lo - std::log(1 - q * (1 - std::exp(-S.lambda_short * (hi - lo)))) / S.lambda_short;
  }
  if (z >= S.max_range) return S.max_range;
  const double r = z + (S.sigma_hit_const + S.sigma_hit_prop * z) * normal(rng_sonar);
  return std::clamp(r, S.min_range, S.max_range);
}

} // namespace ces
