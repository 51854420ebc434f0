// Private: the state of one simulator (simulator::impl), shared by the files that simulate it.
//
// The public ces::simulator (ces/sim.hpp) forwards to one impl. Each concern keeps its member
// functions in its own file:
//   simulator.cpp               construction, the clock (ticks, scan boundaries, simulated-time
//                               limit) and the thin public member functions
//   geometry_and_sonar.cpp      wall segments and corners, the sonar's ray casting and noise
//   motion_and_odometry.cpp     one physics tick, collisions, the odometer's reading
//   guided_operator.cpp         the operator who drives the robot in a guided run
//   people_and_dispatcher.cpp   people in the corridor, the person at home and the mail
//   trace_and_report.cpp        the trace (JSON lines), the report, the estimates' errors
//   trace_v1.cpp                the trace's header, each cycle's watched values, events and
//                               losses, the closing line (docs/trace-format.md)
//   process_memory.cpp          the hourly memory figures of a soak run
//   sim_snapshot.cpp            the whole state as bytes, for a replayable run's snapshots
// Random draws come only from the engines here (sim_random.hpp), one per stream, so that what
// one part draws never shifts another part's draws.
#pragma once

#include <ces/sim.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <ces/atomic_file.hpp>

namespace ces {

namespace sim_detail {

inline constexpr double pi = 3.14159265358979323846;
inline constexpr double two_pi = 2 * pi;
inline constexpr double inf = std::numeric_limits<double>::infinity();

inline double wrap_pi(double a) { // (-pi, pi]
  a = std::fmod(a, two_pi);
  if (a <= -pi) a += two_pi;
  if (a > pi) a -= two_pi;
  return a;
}
inline double wrap_2pi(double a) { // [0, 2 pi)
  a = std::fmod(a, two_pi);
  if (a < 0) a += two_pi;
  if (a >= two_pi) a -= two_pi;
  return a;
}
inline double wrap_half(double a) { // (-pi/2, pi/2]
  a = std::fmod(a, pi);
  if (a <= -pi / 2) a += pi;
  if (a > pi / 2) a -= pi;
  return a;
}

inline double cross(vec2 a, vec2 b) {
  return a.x * b.y - a.y * b.x;
}
inline double dot(vec2 a, vec2 b) {
  return a.x * b.x + a.y * b.y;
}
inline vec2 sub(vec2 a, vec2 b) {
  return {a.x - b.x, a.y - b.y};
}

// A wall segment from a to b, with the corners at its ends or on it.
struct segment {
  vec2 a, b, n; // n: unit normal
  std::vector<int> corners;
};
// A point where two or more segments meet, with each segment's far end(s) seen from it.
struct corner {
  vec2 p;
  struct other {
    int seg;
    vec2 far[2];
    int n_far;
  };
  std::vector<other> others;
};

inline double distance_to_segment(vec2 p, const segment& s) {
  const vec2 e = sub(s.b, s.a);
  const double len2 = dot(e, e);
  double t = len2 > 0 ? dot(sub(p, s.a), e) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (s.a.x + t * e.x), p.y - (s.a.y + t * e.y));
}

} // namespace sim_detail

struct simulator::impl {
  using segment = sim_detail::segment;
  using corner = sim_detail::corner;

  world w;
  sim_options opt;
  std::uint64_t seed = 0;

  // Geometry.
  std::vector<segment> segs;
  std::vector<corner> corners;
  std::vector<int> near; // segments within sonar range (+ margin) of the robot
  vec2 near_centre{sim_detail::inf, sim_detail::inf};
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
  double phase_end = 0, last_end = -sim_detail::inf;
  bool was_home = false;
  std::vector<int> trip; // pending delivery points: 0 = A, 1 = B
  // The dispatcher's requests, for the report's `requests`: a sweep counts the pieces asked for
  // early enough to be deliverable before the run's end, which the totals cannot tell. A request
  // stays itemised while it can still change (the robot may take it or deliver its pieces) and
  // for `request_itemised_s` after it was made; then it is folded into `settled`, so that the
  // record of an 8-hour run stays a few requests long. Invariant: `requests` holds the requests
  // numbered `settled.requests`, `settled.requests + 1`, ... in the order they were made, and
  // every settled request was made more than `request_itemised_s` before the present.
  static constexpr double request_itemised_s = 120;
  struct request_record {
    double t = 0;                   // s, when the arm went up
    int cls = 0;                    // 1 left (A), 2 right (B), 3 both (A, then B)
    double taken = -1;              // s, when the robot left home with it; negative: never
    double delivered[2] = {-1, -1}; // s, per piece in locations(cls)'s order; negative: not
    double error_m[2] = {0, 0};     // the delivery errors of the delivered pieces
  };
  struct settled_requests {
    long requests = 0, pieces = 0, delivered = 0;
    double last_t = -1; // s, when the latest settled request was made; negative: none
  } settled;
  std::deque<request_record> requests;
  long trip_request = -1; // the number of the request whose pieces `trip` holds; -1: none
  long last_request = -1; // the request whose arm went down last (taken within the grace time)
  request_record& request(long number) {
    return requests[static_cast<std::size_t>(number - settled.requests)];
  }
  long request_count() const { return settled.requests + static_cast<long>(requests.size()); }
  void settle_requests();
  std::int64_t press_tick = -1;
  bool pressed = false;

  sim_stats st;

  // The position error of the current scan's cycle, once both coordinates are recorded in it
  // (each coordinate's latest estimate in the cycle).
  long position_scan = -1;
  double position_error[2] = {0, 0};
  bool position_have[2] = {false, false};

  // Guided runs: the operator's own plan of the trip (delivery points, then home).
  bool guided = false;
  bool hold = false; // guided, and the operator never leaves home (a gesture test session)
  std::vector<vec2> guide_goals;
  std::size_t guide_active = 0;
  double guide_pause_until = -sim_detail::inf;
  static constexpr double guide_gesture_session = 600;        // s at home at the start
  static constexpr double guide_home_session = 120;           // s at home after each trip
  double guide_weave_amplitude = 0.0, guide_turn_every = 0.0; // m, from sim_options at creation
  static constexpr double guide_weave_wavelength = 5.0;       // m
  double guide_last_turn_y = 0.0; // where the operator last turned the robot on the way (m)
  double guide_session_until = guide_gesture_session;
  double prog_v = 0, prog_omega = 0; // the program's last SETVEL while guided (m/s, rad/s)

  // Trace: the lines so far go into `trace` (none when no trace is written); the current scan's
  // line is `head` until the scan's cycle ends, with the cycle's targets, estimates and values.
  std::unique_ptr<detail::atomic_file> trace;
  std::string head;
  bool line_open = false;
  std::map<std::string, double> line_targets;
  std::map<std::string, std::pair<double, double>> line_estimates;
  std::map<std::string, std::vector<double>> line_values;
  // Format v1 (trace_v1.cpp): the number of the next cycle's line, and the counters as they
  // were when the open line's scan began (the cycle's events are their differences).
  long trace_cycle = 0;
  struct trace_mark {
    long collisions = 0, deliveries = 0, requests = 0, horns = 0;
    int gesture = -1;         // the camera's class at the open line's scan
    bool new_gesture = false; // a raised arm the previous scan did not show
    std::uint64_t resamples = 0, fallbacks = 0;
    double t = 0;
  } mark;

  impl(world world_in, sim_options o);

  double now() const { return static_cast<double>(tick) * w.timing.tick; }

  // ---- the clock (simulator.cpp) ----
  void check_time() const {
    if (is_time_up) throw time_up();
  }
  void run_until(std::int64_t target);
  std::int64_t next_boundary() const { return (tick / scan_ticks + 1) * scan_ticks; }
  // A sensor call: waits for the next scan boundary when the reading taken last (`taken`, a scan
  // or odometry id) is the one the program read last (`read`).
  void await_reading(std::int64_t taken, std::int64_t read);
  void idle_call();
  void boundary();

  // ---- geometry and sonar (geometry_and_sonar.cpp) ----
  void build_geometry();
  void update_near(bool force);
  bool concave_corner_near(int si, vec2 hit, vec2 o) const;
  double cast_ray(vec2 o, vec2 d) const;
  std::array<double, sonar_count> expected() const;
  double noisy(double z);

  // ---- motion, collisions and odometry (motion_and_odometry.cpp) ----
  void step();
  double clearance_at(vec2 c) const;
  bool overlaps(vec2 c) const { return clearance_at(c) < 0; }
  double clearance_of_walls(vec2 c) const;
  void collide();
  void read_odometer();

  // ---- the operator of a guided run (guided_operator.cpp) ----
  void configure_guide();
  // When a turn once around in place, begun at t, is done (with 2 s to settle): at a delivery
  // point and every guide_turn_every metres on the way.
  double full_turn_end(double t) const {
    return t + 2 * sim_detail::pi / w.robot.max_rot_vel + 2.0;
  }
  void guide();

  // ---- people, the person at home, the mail (people_and_dispatcher.cpp) ----
  double people_interval();
  void update_people(double dt);
  bool at_home() const { return std::hypot(pose.x - w.home.x, pose.y - w.home.y) <= w.home_radius; }
  static std::vector<int> locations(int c);
  void update_dispatcher();
  int visible_gesture() const;
  void horn();

  // ---- trace, report, the estimates' errors (trace_and_report.cpp) ----
  void open_trace();
  void progress();
  void trace_boundary();
  void close_line();
  void flush_gesture();
  void note_estimate(target_channel c, double est, double truth);
  void note_position_error(int axis, double e);
  // ---- format v1's header, cycle additions and end (trace_v1.cpp) ----
  std::string trace_header() const;
  void mark_trace_cycle();
  void trace_cycle_tail(std::string& buf);
  std::string trace_end() const;
  int current_image_class() const {
    return image_gesture == -2 ? visible_gesture() : image_gesture;
  }
  void finish();
  std::string report() const;

  // ---- snapshots of a replayable run (sim_snapshot.cpp) ----
  void save_state(std::string& out, bool digest) const;
  void load_state(std::string_view& in);
};

// ---- process_memory.cpp ----
// At the first scan boundary of each full simulated hour, the process's peak resident memory
// and heap in use join st's hourly figures (a soak run's leak check).
void note_hourly_memory(double sim_seconds, sim_stats& st);

} // namespace ces
