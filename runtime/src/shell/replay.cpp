// Recording and replaying a run (ces/replay.hpp has the design, docs/debugging.md the user's
// side): what happens at each top of the main loop, which snapshot a replay starts from, and the
// checks that refuse a replay whose state is not the recorded run's.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/replay.hpp>
#include <ces/robot.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "core/engine_snapshot.hpp"
#include "kernels/fnv1a.hpp"
#include "robot/robot_snapshot.hpp"
#include "shell/replay.hpp"
#include "shell/snapshot_file.hpp"

namespace ces {

[[gnu::noinline]] void replay_stop() {
  asm volatile(""); // a call gdb can break on, never folded away
}

namespace detail {

bool replay_on = false;

void get_raw(std::string_view& in, void* p, std::size_t n) {
  if (in.size() < n) throw error("a snapshot's variable is truncated");
  if (n) std::memcpy(p, in.data(), n);
  in.remove_prefix(n);
}

namespace {

class replay_stopped : public time_up {
public:
  const char* what() const noexcept override { return "the replay reached its --stop-at point"; }
};

enum class mode { off, record, replay };

struct controller {
  replay_settings s;
  mode m = mode::off;
  bool has_stop = false, stop_is_time = false;
  std::int64_t stop_cycle = 0;
  double stop_time = 0;
  std::int64_t cycle = 0; // the number of the loop top being run (from 0)
  bool started = false, stopped = false;
  std::int64_t next_due = 0;
  std::vector<cycle_digest> digests; // recording: this run's; replay: the recorded run's
  std::string start_path;            // replay: the snapshot to restore (empty: none)
  std::string weights_fnv, scratch;
  nlohmann::json ident; // make_identity() at the start
  // At the stop: the registered objects to tell (their stop_replay), called by end_replay().
  std::vector<std::pair<void (*)(void*), void*>> stops;
};

controller& ctl() {
  // One per process: a run records or replays as a whole, and the program's cycles call here.
  static controller c;
  return c;
}

// The run's identity as the command line gives it (before the program could reseed).
nlohmann::json make_identity() {
  const controller& c = ctl();
  nlohmann::json j;
  j["program"] = c.s.program;
  j["seed"] = current_seed();
  j["samples"] = config().samples;
  j["time_limit_s"] = c.s.time_limit;
  j["weights_fnv1a"] = c.weights_fnv;
  j["args"] = c.s.args;
  return j;
}
const nlohmann::json& identity() {
  return ctl().ident;
}

void check_identity(const nlohmann::json& recorded, const std::string& path) {
  const nlohmann::json& here = identity();
  for (const auto& [key, value] : here.items())
    if (!recorded.contains(key) || recorded[key] != value)
      throw error(fmt::format("'{}' was recorded with {} = {}, this run has {} = {}: a replay "
                              "needs the recorded run's program, seed, samples, --time, weights "
                              "and arguments",
                              path, key, recorded.contains(key) ? recorded[key].dump() : "nothing",
                              key, value.dump()));
}

// The run's clock: the ces::robot's, else the first registered object's that has one (the log
// robot of ces-mcl), else none (-1).
double robot_time(const snapshot_var* vars, std::size_t n) {
  if (has_robot()) return current_robot().time();
  for (std::size_t k = 0; k < n; ++k)
    if (vars[k].clock)
      if (const double t = vars[k].clock(vars[k].address); t >= 0) return t;
  return -1.0;
}

// The engine, the robot layer, the ces::robot and the objects that keep their own state: what a
// run's course depends on (the program's other variables follow from them).
std::uint64_t state_digest(const snapshot_var* vars, std::size_t n) {
  std::string& b = ctl().scratch;
  b.clear();
  save_engine_state(b);
  save_robot_layer(b);
  if (has_robot()) current_robot().save_state(b, true);
  for (std::size_t k = 0; k < n; ++k)
    if (vars[k].digest) vars[k].digest(vars[k].address, b);
  return fnv1a64_bytes(fnv1a64_basis, b.data(), b.size());
}

// [u64 size][bytes] around what `fill` appends.
template <class F>
void section(std::string& body, F fill) {
  const std::size_t at = body.size();
  body.append(sizeof(std::uint64_t), '\0');
  fill(body);
  const std::uint64_t n = body.size() - at - sizeof(std::uint64_t);
  std::memcpy(body.data() + at, &n, sizeof n);
}
std::string_view take_section(std::string_view& in, const std::string& path) {
  std::uint64_t n = 0;
  if (in.size() < sizeof n)
    throw error(fmt::format("'{}' is malformed: a section is missing", path));
  std::memcpy(&n, in.data(), sizeof n);
  in.remove_prefix(sizeof n);
  if (n > in.size()) throw error(fmt::format("'{}' is malformed: a section overruns it", path));
  const std::string_view piece = in.substr(0, n);
  in.remove_prefix(n);
  return piece;
}

nlohmann::json variable_list(const snapshot_var* vars, std::size_t n) {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < n; ++k) list.push_back({vars[k].name, vars[k].type});
  return list;
}

void try_snapshot(const snapshot_var* vars, std::size_t n, double t) {
  controller& c = ctl();
  std::string body;
  section(body, [](std::string& b) { save_engine_state(b); });
  section(body, [](std::string& b) { save_robot_layer(b); });
  body += has_robot() ? '\1' : '\0';
  section(body, [](std::string& b) {
    if (has_robot()) current_robot().save_state(b, false);
  });
  for (std::size_t k = 0; k < n; ++k) {
    bool saved = true;
    section(body, [&](std::string& b) { saved = vars[k].save(vars[k].address, b); });
    if (!saved) return; // e.g. a library distribution's density: at a later cycle
  }
  nlohmann::json h = identity();
  h["cycle"] = c.cycle;
  h["time_s"] = t;
  h["variables"] = variable_list(vars, n);
  write_snapshot(c.s.record_dir, std::move(h), body);
  c.next_due = (c.cycle / c.s.every + 1) * c.s.every;
  write_digests(c.s.record_dir, identity(), c.digests);
}

void restore(const snapshot_var* vars, std::size_t n) {
  controller& c = ctl();
  const snapshot_file f = read_snapshot(c.start_path);
  check_identity(f.header, f.path);
  if (f.header["variables"] != variable_list(vars, n))
    throw error(fmt::format("'{}' holds the variables {}, the program's main loop has {}: the "
                            "program is not the recorded one",
                            f.path, f.header["variables"].dump(), variable_list(vars, n).dump()));
  std::string_view in = f.body;
  std::string_view e = take_section(in, f.path);
  load_engine_state(e);
  std::string_view rl = take_section(in, f.path);
  load_robot_layer(rl);
  char robot_saved = 0;
  get_raw(in, &robot_saved, 1);
  std::string_view r = take_section(in, f.path);
  if (robot_saved) current_robot().load_state(r);
  for (std::size_t k = 0; k < n; ++k) {
    std::string_view v = take_section(in, f.path);
    vars[k].load(vars[k].address, v);
    if (!v.empty())
      throw error(fmt::format("'{}' is malformed: variable '{}' has {} bytes too many", f.path,
                              vars[k].name, v.size()));
  }
  c.cycle = f.header["cycle"].get<std::int64_t>();
}

} // namespace

bool replay_step(const snapshot_var* vars, std::size_t n) {
  controller& c = ctl();
  if (!c.started) {
    c.started = true;
    for (std::size_t k = 0; k < n; ++k)
      if (!vars[k].supported)
        throw error(fmt::format(
            "the main loop's variable '{}' of type '{}' cannot be saved in a snapshot, so this "
            "run cannot be recorded or replayed (docs/debugging.md lists the types that can)",
            vars[k].name, vars[k].type));
    if (!c.start_path.empty()) restore(vars, n);
  }
  const double t = robot_time(vars, n);
  if (c.m == mode::record) {
    c.digests.push_back({t, state_digest(vars, n)});
    if (c.cycle >= c.next_due) try_snapshot(vars, n, t);
  } else if (c.m == mode::replay && c.cycle < static_cast<std::int64_t>(c.digests.size())) {
    const cycle_digest& d = c.digests[static_cast<std::size_t>(c.cycle)];
    if (d.time_s != t || d.state != state_digest(vars, n))
      throw error(fmt::format(
          "the replay diverged from the recorded run at cycle {} (t = {:.2f} s, recorded "
          "{:.2f} s): its random engine or robot state differs from the recording's in '{}' (a "
          "changed program or library, or state the snapshot does not hold)",
          c.cycle, t, d.time_s, c.s.replay_dir));
  }
  if (c.has_stop && (c.stop_is_time ? t >= c.stop_time : c.cycle >= c.stop_cycle)) {
    c.stopped = true;
    std::fflush(stdout);
    const std::string at = t >= 0 ? fmt::format(" (t = {:.2f} s)", t) : "";
    const std::string from =
        c.start_path.empty() ? ", run from the start" : fmt::format(", from '{}'", c.start_path);
    std::fprintf(stderr, "%s: replay stopped at cycle %lld%s%s\n", c.s.program.c_str(),
                 static_cast<long long>(c.cycle), at.c_str(), from.c_str());
    for (std::size_t k = 0; k < n; ++k)
      if (vars[k].stop) c.stops.emplace_back(vars[k].stop, vars[k].address);
    return true;
  }
  ++c.cycle;
  return false;
}

void end_replay() {
  if (has_robot()) current_robot().stop_replay();
  for (const auto& [stop, address] : ctl().stops) stop(address);
  throw replay_stopped();
}

std::string check_replay_flags(const replay_settings& s, bool training) {
  const bool any = !s.record_dir.empty() || !s.replay_dir.empty() || !s.stop_at.empty();
  if (any && training)
    return "--train runs cannot be recorded or replayed (the optimiser's state is not in "
           "snapshots)";
  if (!s.record_dir.empty() && (!s.replay_dir.empty() || !s.stop_at.empty()))
    return "--snapshots records a whole run: it goes with neither --replay nor --stop-at";
  if (!s.replay_dir.empty() && s.stop_at.empty()) return "--replay DIR needs --stop-at";
  if (s.every < 1) return "--snapshot-every must be at least 1";
  return {};
}

void start_replay(const replay_settings& s) {
  controller& c = ctl();
  c = controller{};
  c.s = s;
  if (!s.weights_path.empty()) {
    std::ifstream f(s.weights_path, std::ios::binary);
    std::ostringstream text;
    if (f) text << f.rdbuf();
    c.weights_fnv = f ? fnv_hex(text.str()) : "";
  }
  c.ident = make_identity();
  if (!s.stop_at.empty()) {
    c.has_stop = true;
    std::size_t used = 0;
    const std::string& x = s.stop_at;
    const char unit = x.empty() ? '\0' : x.back();
    c.stop_is_time = unit == 's' || unit == 'm' || unit == 'h';
    try {
      if (c.stop_is_time) {
        const double scale = unit == 's' ? 1 : unit == 'm' ? 60 : 3600;
        c.stop_time = std::stod(x.substr(0, x.size() - 1), &used) * scale;
        ++used;
      } else {
        c.stop_cycle = std::stoll(x, &used);
      }
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != x.size() || c.stop_cycle < 0 || !(c.stop_time >= 0) || !std::isfinite(c.stop_time))
      throw error(fmt::format("--stop-at '{}' is neither a cycle (a whole number) nor a simulated "
                              "time (a number followed by s, m or h)",
                              x));
  }
  if (!s.record_dir.empty()) {
    c.m = mode::record;
    c.next_due = s.every;
    clear_snapshot_dir(s.record_dir);
  } else if (!s.replay_dir.empty()) {
    c.m = mode::replay;
    const std::vector<snapshot_file> snaps = list_snapshots(s.replay_dir);
    nlohmann::json header;
    c.digests = read_digests(s.replay_dir, header);
    check_identity(header, s.replay_dir + "/digests");
    for (const snapshot_file& f : snaps)
      if (c.stop_is_time ? f.header["time_s"].get<double>() <= c.stop_time
                         : f.header["cycle"].get<std::int64_t>() <= c.stop_cycle)
        c.start_path = f.path;
  }
  replay_on = c.m != mode::off || c.has_stop;
}

void finish_replay(bool program_failed) {
  controller& c = ctl();
  const bool on = replay_on;
  replay_on = false;
  if (!on) return;
  if (!c.started)
    std::fprintf(stderr,
                 "%s: warning: the run never reached the top of a main loop that cesc registered "
                 "(docs/debugging.md): nothing was recorded or replayed\n",
                 c.s.program.c_str());
  if (c.m == mode::record && c.started) write_digests(c.s.record_dir, identity(), c.digests);
  if (c.has_stop && !c.stopped && !program_failed)
    throw error(fmt::format("the run ended at cycle {} before reaching --stop-at {}", c.cycle,
                            c.s.stop_at));
}

} // namespace detail
} // namespace ces
