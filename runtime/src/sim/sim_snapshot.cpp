// The simulator's whole state as bytes, for the snapshots of a replayable run (ces/replay.hpp,
// docs/debugging.md "Replaying a run").
//
// What is saved: everything simulator::impl changes while it runs (the clock, the robot, the
// odometer, the sensors' last readings, the four random engines, the people, the dispatcher and
// its requests, the guide, the statistics and the trace line being assembled). What is not: what
// the construction derives from the world and the options (the geometry, the timing, the seed,
// which the replay's identical flags give again), the trace file (a replay writes its own, from
// the snapshot's cycle on), and the wall clock. Structs are written field by field, never as raw
// bytes with their padding, so that equal states give equal bytes (the per-cycle digest).
// `digest` leaves out the process's measurements (the hourly memory figures), which differ
// between the recording run and its replay without changing the run, and the trace line being
// assembled (a replay may write a trace where its recording did not).
//
// Invariant, checked at compile time: the sizes of impl and of the structs saved here are the
// ones these functions were written for. A new field fails the build until it is saved here.
#include <ces/core_events.hpp>
#include <ces/error.hpp>
#include <ces/sim.hpp>

#include <fmt/format.h>

#include <cstring>
#include <type_traits>

#include "simulator_state.hpp"

namespace ces {

namespace {

static_assert(sizeof(simulator::impl) == 12320,
              "simulator::impl changed: save and load the new state in sim_snapshot.cpp");
static_assert(sizeof(sim_stats) == 280,
              "sim_stats changed: save and load the new figures in sim_snapshot.cpp");
static_assert(sizeof(person_state) == 56 && sizeof(simulator::impl::request_record) == 56,
              "a saved struct changed: save and load its new fields in sim_snapshot.cpp");
static_assert(std::is_trivially_copyable_v<std::mt19937_64>);

struct writer {
  std::string& out;
  template <class T>
  requires std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::mt19937_64>
  void operator()(const T& v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void operator()(const vec2& v) { (*this)(v.x), (*this)(v.y); }
  void operator()(const pose2& p) { (*this)(p.x), (*this)(p.y), (*this)(p.theta); }
  void operator()(const std::string& s) {
    (*this)(std::uint64_t{s.size()});
    out += s;
  }
  template <class T>
  void operator()(const std::vector<T>& v) {
    (*this)(std::uint64_t{v.size()});
    for (const T& e : v) (*this)(e);
  }
  template <class T>
  void operator()(const std::deque<T>& v) {
    (*this)(std::uint64_t{v.size()});
    for (const T& e : v) (*this)(e);
  }
  template <class K, class V>
  void operator()(const std::map<K, V>& m) {
    (*this)(std::uint64_t{m.size()});
    for (const auto& [k, v] : m) (*this)(k), (*this)(v);
  }
  template <class A, class B>
  void operator()(const std::pair<A, B>& p) {
    (*this)(p.first), (*this)(p.second);
  }
  void operator()(const person_state& p) {
    (*this)(p.x), (*this)(p.y), (*this)(p.speed), (*this)(p.radius), (*this)(p.avoids);
    (*this)(p.blocked_for), (*this)(p.lane);
  }
  void operator()(const simulator::impl::request_record& r) {
    (*this)(r.t), (*this)(r.cls), (*this)(r.taken), (*this)(r.delivered[0]);
    (*this)(r.delivered[1]), (*this)(r.error_m[0]), (*this)(r.error_m[1]);
  }
};

struct reader {
  std::string_view& in;
  void raw(void* p, std::size_t n) {
    if (in.size() < n) throw error("a snapshot's simulator state is truncated");
    std::memcpy(p, in.data(), n);
    in.remove_prefix(n);
  }
  std::uint64_t count() {
    std::uint64_t n = 0;
    raw(&n, sizeof n);
    if (n > in.size()) throw error("a snapshot's simulator state is truncated");
    return n;
  }
  template <class T>
  requires std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::mt19937_64>
  void operator()(T& v) { raw(&v, sizeof v); }
  void operator()(vec2& v) { (*this)(v.x), (*this)(v.y); }
  void operator()(pose2& p) { (*this)(p.x), (*this)(p.y), (*this)(p.theta); }
  void operator()(std::string& s) {
    s.resize(count());
    raw(s.data(), s.size());
  }
  template <class T>
  void operator()(std::vector<T>& v) {
    v.resize(count());
    for (T& e : v) (*this)(e);
  }
  template <class T>
  void operator()(std::deque<T>& v) {
    v.resize(count());
    for (T& e : v) (*this)(e);
  }
  template <class K, class V>
  void operator()(std::map<K, V>& m) {
    m.clear();
    for (std::uint64_t n = count(); n > 0; --n) {
      std::pair<K, V> e;
      (*this)(e.first), (*this)(e.second);
      m.insert(std::move(e));
    }
  }
  template <class A, class B>
  void operator()(std::pair<A, B>& p) {
    (*this)(p.first), (*this)(p.second);
  }
  void operator()(person_state& p) {
    (*this)(p.x), (*this)(p.y), (*this)(p.speed), (*this)(p.radius), (*this)(p.avoids);
    (*this)(p.blocked_for), (*this)(p.lane);
  }
  void operator()(simulator::impl::request_record& r) {
    (*this)(r.t), (*this)(r.cls), (*this)(r.taken), (*this)(r.delivered[0]);
    (*this)(r.delivered[1]), (*this)(r.error_m[0]), (*this)(r.error_m[1]);
  }
};

// Every saved field of impl, in one order for saving and loading: `io` is a writer or a reader,
// `m` the impl (const for a writer).
template <class IO, class M>
void fields(IO& io, M& m, bool digest) {
  io(m.near), io(m.near_centre);
  io(m.rng_sonar), io(m.rng_odom), io(m.rng_people), io(m.rng_dispatch);
  io(m.tick), io(m.scan_ticks), io(m.limit_ticks), io(m.is_time_up), io(m.finished);
  io(m.idle_calls);
  io(m.pose), io(m.v), io(m.omega), io(m.cmd_v), io(m.cmd_omega), io(m.contact);
  io(m.bias.trans_scale), io(m.bias.rot_scale), io(m.bias.drift_per_m);
  io(m.boundary_pose), io(m.odom_pose), io(m.rot_acc), io(m.unread_rot), io(m.unread_trans);
  io(m.last_rotation), io(m.last_transl), io(m.odom_id), io(m.odom_read);
  for (auto& r : m.scan) io(r);
  io(m.scan_id), io(m.scan_read);
  io(m.frame_gesture), io(m.frame_read), io(m.image_gesture);
  io(m.gacc.any), io(m.gacc.wrong), io(m.gacc.person);
  io(m.people), io(m.next_spawn);
  io(m.ph), io(m.cls), io(m.last_cls), io(m.phase_end), io(m.last_end), io(m.was_home);
  io(m.trip);
  io(m.settled.requests), io(m.settled.pieces), io(m.settled.delivered), io(m.settled.last_t);
  io(m.requests), io(m.trip_request), io(m.last_request), io(m.press_tick), io(m.pressed);
  auto& s = m.st;
  io(s.sim_seconds), io(s.deliveries_requested), io(s.deliveries_completed);
  io(s.wrong_location), io(s.collisions), io(s.horns), io(s.button_presses), io(s.scans);
  io(s.people_entered), io(s.delivery_errors_m);
  if (!digest) io(s.peak_rss_mib_by_hour), io(s.heap_in_use_mib_by_hour);
  io(s.sq_x), io(s.sq_y), io(s.n_x), io(s.n_y), io(s.position_error_max_m);
  io(s.sq_theta), io(s.n_theta), io(s.sq_alpha), io(s.n_alpha);
  io(s.gesture_examples), io(s.gesture_errors), io(s.gesture_blank_examples);
  io(s.gesture_blank_errors), io(s.unattributed_train), io(s.distance_m);
  io(s.odometry_final_error_m);
  io(m.position_scan), io(m.position_error[0]), io(m.position_error[1]);
  io(m.position_have[0]), io(m.position_have[1]);
  io(m.guided), io(m.hold), io(m.guide_goals), io(m.guide_active), io(m.guide_pause_until);
  io(m.guide_weave_amplitude), io(m.guide_turn_every), io(m.guide_last_turn_y);
  io(m.guide_session_until), io(m.prog_v), io(m.prog_omega);
  // The trace line being assembled is the trace's, whether a run writes one or not.
  if (!digest) {
    io(m.head), io(m.line_open), io(m.line_targets), io(m.line_estimates), io(m.line_values);
    io(m.trace_cycle), io(m.mark.collisions), io(m.mark.deliveries), io(m.mark.requests);
    io(m.mark.horns), io(m.mark.gesture), io(m.mark.new_gesture), io(m.mark.t);
    // The core's event counters are the process's (a replay's count from its own start): the
    // snapshot holds how many the open line has seen so far, and a load sets the marks to match.
    const core_event_counts now = core_events();
    std::uint64_t resamples = now.resamples - m.mark.resamples;
    std::uint64_t fallbacks = now.multiply_fallbacks - m.mark.fallbacks;
    io(resamples), io(fallbacks);
    if constexpr (!std::is_const_v<M>) {
      m.mark.resamples = now.resamples - resamples;
      m.mark.fallbacks = now.multiply_fallbacks - fallbacks;
    }
  }
}

} // namespace

void simulator::impl::save_state(std::string& out, bool digest) const {
  writer w{out};
  w(seed);
  fields(w, *this, digest);
}

void simulator::impl::load_state(std::string_view& in) {
  reader r{in};
  std::uint64_t recorded_seed = 0;
  r(recorded_seed);
  if (recorded_seed != seed)
    throw error(fmt::format("the snapshot is of a simulator with seed {}, this one has seed {}",
                            recorded_seed, seed));
  fields(r, *this, false);
  // The line open at the snapshot began before it: part of its events (the core's resamplings
  // and fallbacks) happened in the recorded process. The replay's trace starts with the first scan
  // that begins after the snapshot, whose every key the replay computes itself. Lines of the
  // replay's own start go; its header stays.
  if (line_open) ++trace_cycle; // its number is the dropped line's
  line_open = false;
  line_targets.clear();
  line_estimates.clear();
  line_values.clear();
  if (trace) trace->sink().buffer() = trace_header();
}

void simulator::save_state(std::string& out, bool digest) const {
  p_->save_state(out, digest);
}
void simulator::load_state(std::string_view& in) {
  p_->load_state(in);
}
void simulator::stop_replay() {
  p_->line_open = false;
}

} // namespace ces
