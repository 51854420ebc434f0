// The 24-sonar corridor simulator (docs/simulator.md has the model and its parameters).
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/program.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string_view>
#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <unistd.h>

#include "sim_random.hpp"

namespace ces {

namespace {

using namespace sim_detail;

constexpr double pi = 3.14159265358979323846;
constexpr double two_pi = 2 * pi;
constexpr double inf = std::numeric_limits<double>::infinity();

// An option of the guided operator: the environment variable `env` when it is set (a number,
// or ces::error naming it), otherwise the sim_options value.
double guide_option(double value, const char* env, const char* option) {
  const char* text = std::getenv(env);
  if (!text || !*text) return value;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    throw error(
        fmt::format("{}='{}' is not a number (it sets sim_options::{})", env, text, option));
  return v;
}

double wrap_pi(double a) { // (-pi, pi]
  a = std::fmod(a, two_pi);
  if (a <= -pi) a += two_pi;
  if (a > pi) a -= two_pi;
  return a;
}
double wrap_2pi(double a) { // [0, 2 pi)
  a = std::fmod(a, two_pi);
  if (a < 0) a += two_pi;
  if (a >= two_pi) a -= two_pi;
  return a;
}
double wrap_half(double a) { // (-pi/2, pi/2]
  a = std::fmod(a, pi);
  if (a <= -pi / 2) a += pi;
  if (a > pi / 2) a -= pi;
  return a;
}

double cross(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }
double dot(vec2 a, vec2 b) { return a.x * b.x + a.y * b.y; }
vec2 sub(vec2 a, vec2 b) { return {a.x - b.x, a.y - b.y}; }

struct segment {
  vec2 a, b, n; // n: unit normal
  std::vector<int> corners;
};
struct corner {
  vec2 p;
  struct other {
    int seg;
    vec2 far[2];
    int n_far;
  };
  std::vector<other> others;
};

double distance_to_segment(vec2 p, const segment& s) {
  const vec2 e = sub(s.b, s.a);
  const double len2 = dot(e, e);
  double t = len2 > 0 ? dot(sub(p, s.a), e) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (s.a.x + t * e.x), p.y - (s.a.y + t * e.y));
}

using ordered_json = nlohmann::ordered_json;

ordered_json number_or_null(bool have, double v) { return have ? ordered_json(v) : ordered_json(nullptr); }

struct report_context {
  std::uint64_t seed = 0;
  std::string world_name;
  double time_limit = 0;
  bool training = false;
  std::string guide = "off"; // off, on (the operator drives), hold (kept at home)
};

std::string report_text(const sim_stats& s, const report_context& c) {
  ordered_json j;
  j["sim_seconds"] = s.sim_seconds;
  j["wall_seconds"] = s.wall_seconds;
  j["deliveries_requested"] = s.deliveries_requested;
  j["deliveries_completed"] = s.deliveries_completed;
  j["wrong_location"] = s.wrong_location;
  j["collisions"] = s.collisions;
  const bool have_pos = s.n_x + s.n_y > 0;
  const double pos_mse = (s.n_x ? s.sq_x / s.n_x : 0.0) + (s.n_y ? s.sq_y / s.n_y : 0.0);
  j["position_rmse_m"] = number_or_null(have_pos, std::sqrt(pos_mse));
  j["position_error_max_m"] = number_or_null(s.position_error_max_m >= 0, s.position_error_max_m);
  double dmax = 0;
  for (double e : s.delivery_errors_m) dmax = std::max(dmax, e);
  j["delivery_error_max_m"] = number_or_null(!s.delivery_errors_m.empty(), dmax);
  const bool have_theta = s.n_theta > 0, have_alpha = s.n_alpha > 0;
  const double theta_rmse = have_theta ? std::sqrt(s.sq_theta / s.n_theta) : 0.0;
  const double alpha_rmse = have_alpha ? std::sqrt(s.sq_alpha / s.n_alpha) : 0.0;
  j["orientation_rmse_rad"] =
      number_or_null(have_theta || have_alpha, have_theta ? theta_rmse : alpha_rmse);
  j["gesture_test_examples"] = s.gesture_examples;
  j["gesture_error_rate"] =
      number_or_null(s.gesture_examples > 0,
                     s.gesture_examples ? double(s.gesture_errors) / double(s.gesture_examples) : 0.0);
  // Beyond spec §6's keys.
  j["orientation_source"] = have_theta ? "theta" : have_alpha ? "alpha" : "none";
  j["theta_rmse_rad"] = number_or_null(have_theta, theta_rmse);
  j["alpha_rmse_rad"] = number_or_null(have_alpha, alpha_rmse);
  j["position_samples"] = std::max(s.n_x, s.n_y);
  j["delivery_errors_m"] = s.delivery_errors_m;
  j["gesture_errors"] = s.gesture_errors;
  j["gesture_blank_examples"] = s.gesture_blank_examples;
  j["gesture_blank_errors"] = s.gesture_blank_errors;
  j["unattributed_train_calls"] = s.unattributed_train;
  j["horns"] = s.horns;
  j["button_presses"] = s.button_presses;
  j["scans"] = s.scans;
  j["people_entered"] = s.people_entered;
  j["distance_m"] = s.distance_m;
  j["odometry_final_error_m"] = s.odometry_final_error_m;
  j["peak_rss_mib_by_hour"] = s.peak_rss_mib_by_hour;
  j["heap_in_use_mib_by_hour"] = s.heap_in_use_mib_by_hour;
  j["real_time_factor"] = s.wall_seconds > 0 ? s.sim_seconds / s.wall_seconds : 0.0;
  j["seed"] = c.seed;
  j["training"] = c.training;
  j["guide"] = c.guide;
  j["world"] = c.world_name;
  j["time_limit_s"] = c.time_limit;
  return j.dump(2) + "\n";
}

} // namespace

std::string empty_report_json() {
  report_context c;
  c.seed = current_seed();
  c.world_name = "none (no robot was used)";
  c.time_limit = default_sim_options().time_limit;
  c.training = training();
  return report_text(sim_stats{}, c);
}

struct simulator::impl {
  world w;
  sim_options opt;
  std::uint64_t seed = 0;

  // Geometry.
  std::vector<segment> segs;
  std::vector<corner> corners;
  std::vector<int> near; // segments within sonar range (+ margin) of the robot
  vec2 near_centre{inf, inf};
  double cos_wall = 0, cos_person = 0;
  std::vector<double> ray_offsets;

  // Streams.
  std::mt19937_64 rng_sonar, rng_odom, rng_people, rng_dispatch;

  // Time.
  std::int64_t tick = 0, scan_ticks = 10, limit_ticks = -1;
  bool is_time_up = false, finished = false;
  long idle_calls = 0;
  std::chrono::steady_clock::time_point wall_start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_progress = wall_start;
  bool progress_on = false, progress_printed = false;

  // The robot.
  pose2 pose;
  double v = 0, omega = 0, cmd_v = 0, cmd_omega = 0;
  bool contact = false;

  // Odometry.
  odometry_bias bias{1, 1, 0};
  pose2 boundary_pose, odom_pose;
  double rot_acc = 0;
  double unread_rot = 0, unread_trans = 0; // rad, m
  double last_rotation = 0, last_transl = 0;
  std::int64_t odom_id = -1, odom_read = -1;

  // Sonar.
  std::array<double, sonar_count> scan{}; // cm
  std::int64_t scan_id = -1, scan_read = -1;

  // Camera.
  int frame_gesture = -1;
  std::int64_t frame_read = -1;
  int image_gesture = -2; // class in the last image returned; -2: none returned yet
  struct gesture_acc {
    bool any = false, wrong = false, person = false;
  } gacc;

  // People.
  std::vector<person_state> people;
  double next_spawn = 0;

  // Dispatcher and mail.
  enum class phase { away, idle, request } ph = phase::away;
  int cls = 0, last_cls = 0;
  double phase_end = 0, last_end = -inf;
  bool was_home = false;
  std::vector<int> trip; // pending delivery points: 0 = A, 1 = B
  std::int64_t press_tick = -1;
  bool pressed = false;

  sim_stats st;

  // Guided runs: the operator's own plan of the trip (delivery points, then home).
  bool guided = false;
  bool hold = false; // guided, and the operator never leaves home (a gesture test session)
  std::vector<vec2> guide_goals;
  std::size_t guide_active = 0;
  double guide_pause_until = -inf;
  static constexpr double guide_gesture_session = 600; // s at home at the start
  static constexpr double guide_home_session = 120;    // s at home after each trip
  double guide_weave_amplitude = 0.0, guide_turn_every = 0.0;  // m, from sim_options at creation
  static constexpr double guide_weave_wavelength = 5.0;        // m
  double guide_last_turn_y = 0.0; // where the operator last turned the robot on the way (m)
  double guide_session_until = guide_gesture_session;
  double prog_v = 0, prog_omega = 0; // the program's last SETVEL while guided (m/s, rad/s)

  // Trace.
  std::FILE* trace = nullptr;
  std::string trace_tmp, buf, head;
  bool line_open = false;
  std::map<std::string, double> line_targets;
  std::map<std::string, std::pair<double, double>> line_estimates;
  std::map<std::string, std::vector<double>> line_values;

  // ---------------------------------------------------------------------------------------
  impl(world world_in, sim_options o) : w(std::move(world_in)), opt(std::move(o)) {
    seed = opt.seed ? *opt.seed : current_seed();
    build_geometry();
    const auto& S = w.sonar;
    cos_wall = std::cos(S.max_incidence_deg * pi / 180);
    cos_person = std::cos(S.person_max_incidence_deg * pi / 180);
    for (int j = 0; j < S.rays; ++j)
      ray_offsets.push_back(S.rays == 1 ? 0.0
                                        : (-S.half_cone_deg + 2 * S.half_cone_deg * j / (S.rays - 1)) * pi / 180);
    scan_ticks = std::llround(w.timing.scan_period / w.timing.tick);
    if (opt.time_limit < 0 || !std::isfinite(opt.time_limit))
      throw error(fmt::format("the simulated time limit {} must be >= 0", opt.time_limit));
    if (opt.time_limit > 0) limit_ticks = static_cast<std::int64_t>(std::ceil(opt.time_limit / w.timing.tick - 1e-9));

    rng_sonar = make_engine(seed, stream_sonar);
    rng_odom = make_engine(seed, stream_odometry);
    rng_people = make_engine(seed, stream_people);
    rng_dispatch = make_engine(seed, stream_dispatcher);
    std::mt19937_64 rs = make_engine(seed, stream_start);
    pose = w.home;
    pose.x += uniform(rs, -w.start_jitter_xy, w.start_jitter_xy);
    pose.y += uniform(rs, -w.start_jitter_xy, w.start_jitter_xy);
    pose.theta = wrap_2pi(pose.theta + uniform(rs, -w.start_jitter_theta, w.start_jitter_theta));
    const auto& O = w.odometry;
    bias.trans_scale = 1 + sign(rs) * uniform(rs, 0.5, 1.0) * O.trans_bias;
    bias.rot_scale = 1 + sign(rs) * uniform(rs, 0.5, 1.0) * O.rot_bias;
    bias.drift_per_m = sign(rs) * uniform(rs, 0.5, 1.0) * O.drift;
    boundary_pose = pose;
    odom_pose = pose; // the odometer starts where the robot is
    next_spawn = people_interval() * 0.25;

    progress_on = opt.progress == sim_options::progress_mode::always ||
                  (opt.progress == sim_options::progress_mode::automatic && ::isatty(2));
    if (!opt.trace_path.empty()) {
      trace_tmp = fmt::format("{}.tmp.{}", opt.trace_path, static_cast<long>(::getpid()));
      trace = std::fopen(trace_tmp.c_str(), "wb");
      if (!trace) throw error(fmt::format("cannot write the trace file '{}'", trace_tmp));
    }
    switch (opt.guide) {
      case sim_options::guide_mode::on: guided = true; break;
      case sim_options::guide_mode::off: guided = false; break;
      case sim_options::guide_mode::hold: guided = hold = true; break;
      case sim_options::guide_mode::automatic: {
        guided = training();
        if (const char* g = std::getenv("CES_GUIDE"); g && *g) {
          const std::string_view v(g);
          if (v != "0" && v != "1" && v != "hold")
            throw error(fmt::format("CES_GUIDE='{}' is not 0, 1 or hold", v));
          guided = v != "0";
          hold = v == "hold";
        }
        break;
      }
    }
    guide_weave_amplitude = guide_option(opt.guide_weave, "CES_GUIDE_WEAVE", "guide_weave");
    guide_turn_every =
        guide_option(opt.guide_turn_every, "CES_GUIDE_TURN_EVERY", "guide_turn_every");
    if (guide_weave_amplitude < 0 || guide_weave_amplitude > 1.5)
      throw error(fmt::format("the guided operator's weave {} m is outside [0, 1.5] "
                              "(sim_options::guide_weave, CES_GUIDE_WEAVE)",
                              guide_weave_amplitude));
    if (guide_turn_every != 0 && guide_turn_every < 1)
      throw error(fmt::format("the guided operator's turn spacing {} m is neither 0 (off) nor at "
                              "least 1 m (sim_options::guide_turn_every, CES_GUIDE_TURN_EVERY)",
                              guide_turn_every));
    update_near(true);
    update_dispatcher();
    boundary(); // scan, odometry reading and frame 0 at t = 0
  }

  ~impl() {
    if (trace) {
      std::fclose(trace);
      std::remove(trace_tmp.c_str());
    }
  }

  double people_interval() {
    const double m = w.people.mean_interval;
    return m > 0 ? -m * std::log(1 - uniform(rng_people)) : inf;
  }

  double now() const { return static_cast<double>(tick) * w.timing.tick; }

  // ---- geometry ----
  void build_geometry() {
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

  void update_near(bool force) {
    const double margin = 1.0;
    if (!force && std::hypot(pose.x - near_centre.x, pose.y - near_centre.y) < margin * 0.5) return;
    near.clear();
    near_centre = {pose.x, pose.y};
    const double reach = w.sonar.max_range + w.sonar.ring_radius + margin;
    for (int i = 0; i < static_cast<int>(segs.size()); ++i)
      if (distance_to_segment(near_centre, segs[i]) <= reach) near.push_back(i);
  }

  // A concave corner near the hit point on segment si, seen from origin o?
  bool concave_corner_near(int si, vec2 hit, vec2 o) const {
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
  double cast_ray(vec2 o, vec2 d) const {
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

  std::array<double, sonar_count> expected() const {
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

  double noisy(double z) {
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

  // ---- collisions ----
  double clearance_at(vec2 c) const {
    double m = inf;
    for (int i : near) m = std::min(m, distance_to_segment(c, segs[i]) - w.robot.radius);
    for (const person_state& p : people)
      m = std::min(m, std::hypot(c.x - p.x, c.y - p.y) - w.robot.radius - p.radius);
    return m;
  }
  bool overlaps(vec2 c) const { return clearance_at(c) < 0; }
  // The same for the walls alone, anywhere in the world (not only near the robot).
  double clearance_of_walls(vec2 c) const {
    double m = inf;
    for (const segment& s : segs) m = std::min(m, distance_to_segment(c, s) - w.robot.radius);
    return m;
  }

  void collide() {
    if (!contact) ++st.collisions;
    contact = true;
    v = omega = cmd_v = cmd_omega = 0; // the bumper stops the robot
  }

  // ---- the operator of a guided run ----
  // When a turn once around in place, begun at t, is done (with 2 s to settle): at a delivery
  // point and every guide_turn_every metres on the way.
  double full_turn_end(double t) const { return t + 2 * pi / w.robot.max_rot_vel + 2.0; }

  // Table 1's scheduler and way-point rule on the true pose, with a proportional turn: at home
  // it waits for the dispatcher's request, drives to each requested point and back home,
  // pausing a few seconds at each point, and stops for anyone close ahead.
  void guide() {
    const auto& R = w.robot;
    const double t = now();
    if (guide_goals.empty()) {
      cmd_v = cmd_omega = 0;
      if (hold) return;
      // The first minutes are a gesture session: the robot stays home and the dispatcher's
      // requests come and go in front of the camera (the paper's "few minutes worth of data").
      // Back home, two more minutes of it before the next request is taken: gestures seen only
      // in the first session are forgotten over the hours of blank frames on the trips.
      if (t < guide_session_until) return;
      if (at_home() && ph == phase::request) {
        // Let the camera see the request for a few seconds, then go.
        if (guide_pause_until < t - 60) guide_pause_until = t + 5.0;
        if (t < guide_pause_until) return;
        for (int p : locations(cls)) guide_goals.push_back(p == 0 ? w.a : w.b);
        guide_goals.push_back({w.home.x, w.home.y});
        guide_active = 0;
        guide_pause_until = -inf;
      }
      return;
    }
    if (t < guide_pause_until) {
      // At a delivery point the operator turns the robot once around, so that the sonar is seen
      // from every heading (the paper's "randomly rotating robot" of its Figure 1).
      cmd_v = 0;
      cmd_omega = R.max_rot_vel;
      return;
    }
    const vec2 goal = guide_goals[guide_active];
    const bool home_next = guide_active + 1 == guide_goals.size();
    const double dir = home_next ? -1.0 : 1.0;
    if (dir * (pose.y - goal.y) > 0) {
      cmd_v = cmd_omega = 0;
      if (++guide_active == guide_goals.size()) {
        guide_goals.clear();
        guide_session_until = t + guide_home_session;
      } else {
        guide_pause_until = full_turn_end(t);
      }
      return;
    }
    // On the way the operator weaves across the corridor (guide_weave, by default 0.45 m either
    // side of the goal's line, a 5 m wavelength, headings up to about 0.5 rad off the corridor's
    // axis), aiming 1.5 m ahead:
    // driving only along the axis, the sonar net learnt that every heading in motion is the axis
    // and read 0.1 rad of real heading as none. The last 2 m aim at the point itself.
    // Near people it drives along the goal's line instead (they step aside to pass; weaving
    // into the side a person stepped to left both waiting for the other, measured).
    bool people_near = false;
    for (const person_state& q : people)
      people_near = people_near || (dir * (q.y - pose.y) > -0.5 && std::fabs(q.y - pose.y) < 4.0);
    // Every guide_turn_every metres along the corridor (clear of the goal and of people) the
    // operator also turns the robot once around, so the sonar is seen from every heading all
    // along the corridor, not only at the delivery points.
    if (guide_turn_every > 0 && std::fabs(pose.y - guide_last_turn_y) > guide_turn_every &&
        std::fabs(goal.y - pose.y) > 2.0 && !people_near) {
      guide_last_turn_y = pose.y;
      guide_pause_until = full_turn_end(t);
      cmd_v = 0;
      cmd_omega = R.max_rot_vel;
      return;
    }
    vec2 aim = goal;
    if (std::fabs(goal.y - pose.y) > 2.0) {
      const double y_ahead = pose.y + dir * 1.5;
      const double weave = people_near ? 0.0 : std::sin(2 * pi * y_ahead / guide_weave_wavelength);
      // The weave is centred on the free stretch across the corridor there (from the goal's
      // line out to where the base would come within 5 cm of a wall) and kept inside it, so a
      // wide weave covers the corridor's width, whatever the corridor, without touching a wall.
      auto free_to = [&](double step) {
        double x = goal.x;
        while (std::fabs(x - goal.x) < 5.0 && clearance_of_walls({x + step, y_ahead}) > 0.05) x += step;
        return x;
      };
      const double lo = free_to(-0.05), hi = free_to(0.05);
      aim = {people_near ? goal.x : std::clamp(0.5 * (lo + hi) + guide_weave_amplitude * weave, lo, hi),
             y_ahead};
    }
    const double diff = wrap_pi(std::atan2(aim.y - pose.y, aim.x - pose.x) - pose.theta);
    cmd_omega = std::clamp(1.5 * diff, -R.max_rot_vel, R.max_rot_vel);
    cmd_v = std::fabs(diff) < 0.4 ? R.max_trans_vel : 0.0;
    const vec2 ahead{std::cos(pose.theta), std::sin(pose.theta)};
    for (const person_state& q : people) {
      const vec2 d{q.x - pose.x, q.y - pose.y};
      const double along = dot(d, ahead), across = std::fabs(cross(ahead, d));
      if (along > 0 && along < R.radius + q.radius + 0.6 && across < R.radius + q.radius + 0.1) cmd_v = 0;
    }
  }

  // ---- one physics tick ----
  void step() {
    const double dt = w.timing.tick;
    const auto& R = w.robot;
    if (guided) guide();
    v += std::clamp(cmd_v - v, -R.max_trans_acc * dt, R.max_trans_acc * dt);
    omega += std::clamp(cmd_omega - omega, -R.max_rot_acc * dt, R.max_rot_acc * dt);
    const double dth = omega * dt;
    const double chord = std::fabs(dth) > 1e-9 ? v * dt * std::sin(dth / 2) / (dth / 2) : v * dt;
    const double dir = pose.theta + dth / 2;
    auto at = [&](double f) { return vec2{pose.x + f * chord * std::cos(dir), pose.y + f * chord * std::sin(dir)}; };
    double f = 1;
    if (chord != 0 && overlaps(at(1))) {
      double lo = 0, hi = 1;
      for (int i = 0; i < 14; ++i) {
        const double mid = (lo + hi) / 2;
        (overlaps(at(mid)) ? hi : lo) = mid;
      }
      f = lo;
      const vec2 p = at(f);
      pose.x = p.x;
      pose.y = p.y;
      pose.theta = wrap_2pi(pose.theta + f * dth);
      rot_acc += f * dth;
      st.distance_m += f * std::fabs(chord);
      collide();
    } else {
      const vec2 p = at(1);
      pose.x = p.x;
      pose.y = p.y;
      pose.theta = wrap_2pi(pose.theta + dth);
      rot_acc += dth;
      st.distance_m += std::fabs(chord);
    }
    update_people(dt);
    const double c = clearance_at({pose.x, pose.y});
    if (c < 0) collide(); // a person who does not look (tests) walked into the robot
    else if (contact && c > 0.02) contact = false;
    ++tick;
    update_dispatcher();
    if (press_tick >= 0 && tick >= press_tick) {
      pressed = true;
      press_tick = -1;
      ++st.button_presses;
    }
    if (tick % scan_ticks == 0) boundary();
  }

  void update_people(double dt) {
    const auto& P = w.people;
    const double t = now();
    if (opt.people && P.mean_interval > 0 && t >= next_spawn) {
      if (static_cast<int>(people.size()) < P.max_count) {
        const double s = sign(rng_people);
        const double y = s > 0 ? P.y_min : P.y_max;
        const double x = uniform(rng_people, P.x_min, P.x_max);
        const double speed = uniform(rng_people, P.speed_min, P.speed_max);
        if (std::hypot(x - pose.x, y - pose.y) > 2.0 + w.robot.radius + P.radius) {
          people.push_back({x, y, s * speed, P.radius, true, 0, x});
          ++st.people_entered;
          next_spawn = t + people_interval();
        } else {
          next_spawn = t + 2.0;
        }
      } else {
        next_spawn = t + people_interval();
      }
    }
    const double rr = w.robot.radius;
    for (person_state& p : people) {
      if (!p.avoids) {
        p.y += p.speed * dt; // a blind walker (tests)
        continue;
      }
      const double dir = p.speed >= 0 ? 1.0 : -1.0;
      const double ahead = (pose.y - p.y) * dir;
      const double dx = pose.x - p.x;
      const double need = rr + p.radius + P.clearance;
      double vx = 0, vy = p.speed;
      if (ahead > -need && ahead < P.look_ahead + need && std::fabs(dx) < need) {
        // Pass on one's own side of the robot; cross over to the other only while still far
        // ahead (never step in front of it); without room, get as far aside as the band lets.
        const double left = pose.x - need, right = pose.x + need;
        const bool left_ok = left >= P.x_min - 1e-9, right_ok = right <= P.x_max + 1e-9;
        const bool own_left = p.x <= pose.x;
        const bool own_ok = own_left ? left_ok : right_ok, other_ok = own_left ? right_ok : left_ok;
        const bool cross = !own_ok && other_ok && ahead > need + 1.5;
        const bool go_left = own_left != cross;
        const double target = std::clamp(go_left ? left : right, P.x_min, P.x_max);
        vx = std::clamp((target - p.x) / dt, -P.side_speed, P.side_speed);
        // Too close to pass yet: step aside first. Only a robot ahead holds one up; once it is
        // behind (the person has passed it, or turned back), the person walks on.
        if (ahead > 0 && ahead < need + 0.4) vy = 0;
      }
      double nx = std::clamp(p.x + vx * dt, P.x_min, P.x_max);
      double ny = p.y + vy * dt;
      const double keep = rr + p.radius + 0.03;
      if (std::hypot(nx - pose.x, ny - pose.y) < keep) {
        if (std::hypot(nx - pose.x, p.y - pose.y) >= keep)
          ny = p.y;
        else {
          nx = p.x;
          ny = p.y;
        }
      }
      if (ny == p.y && p.speed != 0)
        p.blocked_for += dt;
      else
        p.blocked_for = 0;
      if (p.blocked_for > P.give_up) {
        p.speed = -p.speed; // gives up and walks back
        p.blocked_for = 0;
      }
      p.x = nx;
      p.y = ny;
    }
    std::erase_if(people, [&](const person_state& p) {
      return p.avoids && ((p.speed > 0 && p.y > P.y_max) || (p.speed < 0 && p.y < P.y_min));
    });
  }

  // ---- the person at home, the mail ----
  bool at_home() const { return std::hypot(pose.x - w.home.x, pose.y - w.home.y) <= w.home_radius; }

  static std::vector<int> locations(int c) {
    if (c == 1) return {0};
    if (c == 2) return {1};
    if (c == 3) return {0, 1};
    return {};
  }

  void update_dispatcher() {
    const bool home = at_home();
    const double t = now();
    const auto& D = w.dispatcher;
    if (home && !was_home) {
      ph = phase::idle;
      phase_end = t + uniform(rng_dispatch, D.idle_min, D.idle_max);
    } else if (!home && was_home) {
      // The robot leaves home: it takes the request shown (or just ended), if any.
      if (ph == phase::request)
        trip = locations(cls);
      else if (last_cls > 0 && t - last_end <= D.grace)
        trip = locations(last_cls);
      else
        trip.clear();
      last_cls = 0;
      ph = phase::away;
    } else if (home && t >= phase_end) {
      if (ph == phase::idle) {
        if (opt.dispatcher) {
          ph = phase::request;
          cls = 1 + static_cast<int>(index(rng_dispatch, 3));
          st.deliveries_requested += cls == 3 ? 2 : 1;
          phase_end = t + D.hold_max;
        } else {
          phase_end = inf;
        }
      } else if (ph == phase::request) { // nobody came: the person lowers the arm, tries later
        ph = phase::idle;
        last_cls = cls;
        last_end = t;
        phase_end = t + uniform(rng_dispatch, D.idle_min, D.idle_max);
      }
    }
    was_home = home;
  }

  int visible_gesture() const {
    if (!opt.dispatcher || !at_home()) return -1;
    return ph == phase::request ? cls : 0;
  }

  // ---- a scan boundary: sonar scan, odometry reading, camera frame, trace line ----
  void boundary() {
    if (now() >= 3600.0 * double(st.peak_rss_mib_by_hour.size() + 1)) {
      rusage u{};
      getrusage(RUSAGE_SELF, &u);
      st.peak_rss_mib_by_hour.push_back(double(u.ru_maxrss) / 1024.0); // Linux: KiB
#ifdef __GLIBC__
      const struct mallinfo2 m = mallinfo2();
      st.heap_in_use_mib_by_hour.push_back(double(m.uordblks + m.hblkhd) / (1024.0 * 1024.0));
#endif
    }
    // Odometry: the true motion since the last reading, decomposed as rot1, trans, rot2.
    {
      const auto& O = w.odometry;
      const double dx = pose.x - boundary_pose.x, dy = pose.y - boundary_pose.y;
      double trans = std::hypot(dx, dy), rot1 = 0;
      if (trans > 1e-12) {
        rot1 = wrap_pi(std::atan2(dy, dx) - boundary_pose.theta);
        if (std::fabs(rot1) > pi / 2) { // backwards
          trans = -trans;
          rot1 = wrap_pi(rot1 + pi);
        }
      }
      const double rot2 = rot_acc - rot1;
      const double n1 = normal(rng_odom), n2 = normal(rng_odom), n3 = normal(rng_odom);
      const double s_rot1 = std::sqrt(O.alpha1 * rot1 * rot1 + O.alpha2 * trans * trans);
      const double s_trans = std::sqrt(O.alpha3 * trans * trans + O.alpha4 * (rot1 * rot1 + rot2 * rot2));
      const double s_rot2 = std::sqrt(O.alpha1 * rot2 * rot2 + O.alpha2 * trans * trans);
      const double o_rot1 = rot1 * bias.rot_scale + s_rot1 * n1;
      const double o_trans = trans * bias.trans_scale + s_trans * n2;
      const double o_rot2 = rot2 * bias.rot_scale + s_rot2 * n3 + bias.drift_per_m * std::fabs(trans);
      odom_pose.theta += o_rot1;
      odom_pose.x += o_trans * std::cos(odom_pose.theta);
      odom_pose.y += o_trans * std::sin(odom_pose.theta);
      odom_pose.theta = wrap_2pi(odom_pose.theta + o_rot2);
      last_rotation = o_rot1 + o_rot2;
      last_transl = o_trans;
      unread_rot += last_rotation;
      unread_trans += o_trans;
      boundary_pose = pose;
      rot_acc = 0;
      ++odom_id;
    }
    update_near(false);
    const auto z = expected();
    for (std::size_t k = 0; k < sonar_count; ++k) scan[k] = noisy(z[k]) * 100;
    ++scan_id;
    ++st.scans;
    frame_gesture = visible_gesture();
    if (trace) trace_boundary();
    if (progress_on && (scan_id & 15) == 0) progress();
  }

  void progress() {
    const auto t = std::chrono::steady_clock::now();
    const double since_start = std::chrono::duration<double>(t - wall_start).count();
    if (since_start < 2.0 || std::chrono::duration<double>(t - last_progress).count() < 0.5) return;
    last_progress = t;
    progress_printed = true;
    const double s = now();
    std::fprintf(stderr, "\r[ces sim] %.0f%s s simulated, %.0fx real time, deliveries %ld/%ld, collisions %ld   ",
                 s, opt.time_limit > 0 ? fmt::format(" / {:.0f}", opt.time_limit).c_str() : "",
                 s / since_start, st.deliveries_completed, st.deliveries_requested, st.collisions);
    std::fflush(stderr);
  }

  // ---- the trace (JSON lines, one per scan) ----
  void trace_boundary() {
    close_line();
    head.clear();
    auto out = std::back_inserter(head);
    fmt::format_to(out, "{{\"t\":{:.2f},\"scan\":{},\"pose\":[{:.3f},{:.3f},{:.5f}],", now(), scan_id,
                   pose.x * 100, pose.y * 100, pose.theta);
    fmt::format_to(out, "\"odom_pose\":[{:.3f},{:.3f},{:.5f}],\"odom\":[{:.6f},{:.4f}],", odom_pose.x * 100,
                   odom_pose.y * 100, odom_pose.theta, last_rotation, last_transl * 100);
    fmt::format_to(out, "\"vel\":[{:.3f},{:.4f}],\"cmd\":[{:.3f},{:.4f}],\"sonar\":[", v * 100, omega, cmd_v * 100,
                   cmd_omega);
    for (std::size_t k = 0; k < sonar_count; ++k) fmt::format_to(out, "{}{:.1f}", k ? "," : "", scan[k]);
    fmt::format_to(out, "],\"people\":[");
    for (std::size_t k = 0; k < people.size(); ++k)
      fmt::format_to(out, "{}[{:.1f},{:.1f}]", k ? "," : "", people[k].x * 100, people[k].y * 100);
    fmt::format_to(out, "],\"gesture\":{},\"at_home\":{},\"collisions\":{},\"deliveries\":{}", frame_gesture,
                   at_home() ? "true" : "false", st.collisions, st.deliveries_completed);
    line_open = true;
  }

  void close_line() {
    if (!line_open) return;
    line_open = false;
    buf += head;
    auto out = std::back_inserter(buf);
    fmt::format_to(out, ",\"targets\":{{");
    bool first = true;
    for (const auto& [k, val] : line_targets) {
      fmt::format_to(out, "{}{}:{}", first ? "" : ",", ordered_json(k).dump(), val);
      first = false;
    }
    fmt::format_to(out, "}},\"estimates\":{{");
    first = true;
    for (const auto& [k, ev] : line_estimates) {
      fmt::format_to(out, "{}\"{}\":[{},{}]", first ? "" : ",", k, ev.first, ev.second);
      first = false;
    }
    fmt::format_to(out, "}},\"values\":{{");
    first = true;
    for (const auto& [k, vals] : line_values) {
      fmt::format_to(out, "{}{}:[", first ? "" : ",", ordered_json(k).dump());
      for (std::size_t i = 0; i < vals.size(); ++i) fmt::format_to(out, "{}{}", i ? "," : "", vals[i]);
      buf += ']';
      first = false;
    }
    buf += "}}\n";
    line_targets.clear();
    line_estimates.clear();
    line_values.clear();
    if (buf.size() > (1u << 20)) flush_trace();
  }

  void flush_trace() {
    if (!trace || buf.empty()) return;
    if (std::fwrite(buf.data(), 1, buf.size(), trace) != buf.size())
      throw error(fmt::format("cannot write the trace file '{}'", trace_tmp));
    buf.clear();
  }

  // ---- waiting in simulated time ----
  void check_time() const {
    if (is_time_up) throw time_up();
  }
  void run_until(std::int64_t target) {
    check_time();
    if (limit_ticks >= 0 && target > limit_ticks) {
      while (tick < limit_ticks) step();
      is_time_up = true;
      throw time_up();
    }
    while (tick < target) step();
    idle_calls = 0;
  }
  std::int64_t next_boundary() const { return (tick / scan_ticks + 1) * scan_ticks; }
  // A call that takes no simulated time; a program that never reads a sensor still sees
  // time pass (one tick per call after a million such calls in a row).
  void idle_call() {
    check_time();
    if (++idle_calls > 1000000) run_until(tick + 1);
  }

  void flush_gesture() {
    if (!gacc.any) return;
    if (gacc.person) {
      ++st.gesture_examples;
      st.gesture_errors += gacc.wrong;
    } else {
      ++st.gesture_blank_examples;
      st.gesture_blank_errors += gacc.wrong;
    }
    gacc = {};
  }

  // The position error of the current scan's cycle, once both coordinates are recorded in it
  // (each coordinate's latest estimate in the cycle).
  long position_scan = -1;
  double position_error[2] = {0, 0};
  bool position_have[2] = {false, false};
  void note_position_error(int axis, double e) {
    if (position_scan != st.scans) {
      position_scan = st.scans;
      position_have[0] = position_have[1] = false;
    }
    position_error[axis] = e;
    position_have[axis] = true;
    if (position_have[0] && position_have[1] && now() > 10.0)
      st.position_error_max_m =
          std::max(st.position_error_max_m, std::hypot(position_error[0], position_error[1]));
  }

  int current_image_class() const { return image_gesture == -2 ? visible_gesture() : image_gesture; }

  void finish() {
    if (finished) return;
    finished = true;
    flush_gesture();
    st.sim_seconds = now();
    st.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    st.odometry_final_error_m = std::hypot(odom_pose.x - pose.x, odom_pose.y - pose.y);
    if (progress_printed) {
      progress_printed = false;
      std::fprintf(stderr, "\n");
    }
    if (trace) {
      close_line();
      flush_trace();
      const bool ok = std::fflush(trace) == 0;
      std::fclose(trace);
      trace = nullptr;
      if (!ok || std::rename(trace_tmp.c_str(), opt.trace_path.c_str()) != 0) {
        std::remove(trace_tmp.c_str());
        throw error(fmt::format("cannot write the trace file '{}'", opt.trace_path));
      }
    }
    if (!opt.report_path.empty()) write_file_atomically(opt.report_path, report());
  }

  std::string report() const {
    sim_stats s = st;
    if (!finished) {
      s.sim_seconds = now();
      s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      s.odometry_final_error_m = std::hypot(odom_pose.x - pose.x, odom_pose.y - pose.y);
    }
    report_context c;
    c.seed = seed;
    c.world_name = w.name;
    c.time_limit = opt.time_limit;
    c.training = training();
    c.guide = hold ? "hold" : guided ? "on" : "off";
    return report_text(s, c);
  }
};

// ---------------------------------------------------------------------------------------------

simulator::simulator(world w, sim_options o) : p_(std::make_unique<impl>(std::move(w), std::move(o))) {}
simulator::~simulator() = default;

void simulator::get_sonar(std::span<double, sonar_count> ranges_cm) {
  impl& m = *p_;
  if (m.scan_id == m.scan_read) m.run_until(m.next_boundary());
  else m.check_time();
  std::copy(m.scan.begin(), m.scan.end(), ranges_cm.begin());
  m.scan_read = m.scan_id;
}

odometry_reading simulator::get_odometry() {
  impl& m = *p_;
  if (m.odom_id == m.odom_read) m.run_until(m.next_boundary());
  else m.check_time();
  odometry_reading r{m.unread_rot, m.unread_trans * 100};
  m.unread_rot = m.unread_trans = 0;
  m.odom_read = m.odom_id;
  return r;
}

void simulator::get_image(std::span<double, image_pixels> pixels) {
  impl& m = *p_;
  if (m.scan_id == m.frame_read) m.run_until(m.next_boundary());
  else m.check_time();
  m.flush_gesture();
  m.frame_read = m.scan_id;
  m.image_gesture = m.frame_gesture;
  std::mt19937_64 e = make_engine(m.seed, stream_camera, static_cast<std::uint64_t>(m.scan_id));
  render_image(m.w.camera, m.frame_gesture, e, pixels);
}

void simulator::set_velocity(double trans_cm_s, double rot_rad_s) {
  impl& m = *p_;
  m.idle_call();
  if (!std::isfinite(trans_cm_s) || !std::isfinite(rot_rad_s))
    throw error(fmt::format("SETVEL({}, {}): velocities must be finite", trans_cm_s, rot_rad_s));
  const double v = std::clamp(trans_cm_s / 100, -m.w.robot.max_trans_vel, m.w.robot.max_trans_vel);
  const double omega = std::clamp(rot_rad_s, -m.w.robot.max_rot_vel, m.w.robot.max_rot_vel);
  if (m.guided) { // the operator drives: the program's command is recorded, not executed
    m.prog_v = v;
    m.prog_omega = omega;
    return;
  }
  m.cmd_v = v;
  m.cmd_omega = omega;
}

void simulator::horn() {
  impl& m = *p_;
  m.idle_call();
  ++m.st.horns;
  // Which delivery point is this? The nearest; a delivery if it was requested and is close.
  const double da = std::hypot(m.pose.x - m.w.a.x, m.pose.y - m.w.a.y);
  const double db = std::hypot(m.pose.x - m.w.b.x, m.pose.y - m.w.b.y);
  const int point = da <= db ? 0 : 1;
  const double d = std::min(da, db);
  auto it = std::find(m.trip.begin(), m.trip.end(), point);
  if (it != m.trip.end() && d <= m.w.accept_radius) {
    ++m.st.deliveries_completed;
    m.st.delivery_errors_m.push_back(d);
    m.trip.erase(it);
  } else {
    ++m.st.wrong_location;
  }
  if (m.press_tick < 0 && !m.pressed) {
    const auto& D = m.w.dispatcher;
    const double delay = uniform(m.rng_dispatch, D.button_delay_min, D.button_delay_max);
    m.press_tick = m.tick + std::max<std::int64_t>(1, std::llround(delay / m.w.timing.tick));
  }
}

bool simulator::get_button() {
  impl& m = *p_;
  m.run_until(m.tick + 1);
  if (!m.pressed) return false;
  m.pressed = false;
  return true;
}

double simulator::target(target_channel c) {
  impl& m = *p_;
  m.idle_call();
  const int g = m.current_image_class();
  switch (c) {
  case target_channel::x: return m.pose.x * 100;
  case target_channel::y: return m.pose.y * 100;
  case target_channel::theta: return wrap_2pi(m.pose.theta);
  case target_channel::alpha: {
    double a = std::fmod(wrap_2pi(m.pose.theta), pi);
    return a >= pi ? 0.0 : a;
  }
  case target_channel::gesture_left: return g > 0 && (g & 1) ? 1.0 : 0.0;
  case target_channel::gesture_right: return g > 0 && (g & 2) ? 1.0 : 0.0;
  case target_channel::gesture: return g > 0 ? g : 0;
  }
  return 0;
}

robot_constants simulator::constants() const { return p_->w.constants(); }
double simulator::time() const { return p_->now(); }

void simulator::note_target(std::string_view name, target_channel, double value) {
  if (p_->trace) p_->line_targets[std::string(name)] = value;
}

void simulator::note_estimate(target_channel c, double est, double truth) {
  impl& m = *p_;
  if (!std::isfinite(est)) throw error(fmt::format("the estimate of {} is {}", channel_name(c), est));
  switch (c) {
  case target_channel::x: {
    const double e = (est - truth) / 100;
    m.st.sq_x += e * e;
    ++m.st.n_x;
    m.note_position_error(0, e);
    break;
  }
  case target_channel::y: {
    const double e = (est - truth) / 100;
    m.st.sq_y += e * e;
    ++m.st.n_y;
    m.note_position_error(1, e);
    break;
  }
  case target_channel::theta: {
    const double e = wrap_pi(est - truth);
    m.st.sq_theta += e * e;
    ++m.st.n_theta;
    break;
  }
  case target_channel::alpha: {
    const double e = wrap_half(est - truth);
    m.st.sq_alpha += e * e;
    ++m.st.n_alpha;
    break;
  }
  case target_channel::gesture_left:
  case target_channel::gesture_right:
  case target_channel::gesture: {
    const bool wrong = c == target_channel::gesture ? std::lround(est) != std::lround(truth)
                                                    : (est > 0.5) != (truth > 0.5);
    m.gacc.any = true;
    m.gacc.wrong = m.gacc.wrong || wrong;
    m.gacc.person = m.current_image_class() >= 0;
    break;
  }
  }
  if (m.trace) m.line_estimates[std::string(channel_name(c))] = {est, truth};
}

void simulator::note_trace_values(std::string_view name, std::span<const double> values) {
  if (p_->trace) p_->line_values[std::string(name)].assign(values.begin(), values.end());
}

void simulator::note_unattributed_train() { ++p_->st.unattributed_train; }

void simulator::finish() { p_->finish(); }

const world& simulator::get_world() const { return p_->w; }
const sim_options& simulator::options() const { return p_->opt; }
std::uint64_t simulator::seed() const { return p_->seed; }
pose2 simulator::true_pose() const { return p_->pose; }
pose2 simulator::odometry_pose() const { return p_->odom_pose; }

void simulator::set_pose(pose2 p) {
  impl& m = *p_;
  m.pose = p;
  m.pose.theta = wrap_2pi(p.theta);
  m.boundary_pose = m.pose;
  m.rot_acc = 0;
  m.contact = false;
  m.update_near(true);
}

vec2 simulator::true_velocity() const { return {p_->v, p_->omega}; }

void simulator::advance(double seconds) {
  impl& m = *p_;
  m.run_until(m.tick + static_cast<std::int64_t>(std::ceil(seconds / m.w.timing.tick - 1e-9)));
}

std::array<double, sonar_count> simulator::expected_ranges() const {
  const_cast<impl&>(*p_).update_near(false);
  return p_->expected();
}

double simulator::noisy_range(double expected_m) { return p_->noisy(expected_m); }
simulator::odometry_bias simulator::bias() const { return p_->bias; }
std::vector<person_state>& simulator::people() { return p_->people; }
int simulator::visible_gesture() const { return p_->visible_gesture(); }
bool simulator::at_home() const { return p_->at_home(); }
double simulator::clearance() const { return p_->clearance_at({p_->pose.x, p_->pose.y}); }
const sim_stats& simulator::stats() const { return p_->st; }
std::string simulator::report_json() const { return p_->report(); }

} // namespace ces
