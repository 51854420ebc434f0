// ces::run_program: the common flags of spec §6, parsed with CLI11.
#include <ces/config.hpp>
#include <ces/error.hpp>
#include <ces/fa.hpp>
#include <ces/program.hpp>
#include <ces/robot.hpp>
#include <ces/sim.hpp>

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "shell/replay.hpp"

namespace ces {
namespace {

std::vector<std::string>& program_args() {
  // The command line is the process's: read by ces::args() anywhere in the program.
  static std::vector<std::string> a;
  return a;
}
std::string& weights_path() {
  // --weights: the session saves there at the process's end.
  static std::string p;
  return p;
}

detail::replay_settings& replay_flags() {
  // --snapshots/--replay/--stop-at: the run's, read when the program reaches its main loop.
  static detail::replay_settings r;
  return r;
}

std::vector<detail::flag_entry>& program_flags() {
  static std::vector<detail::flag_entry> flags; // filled before main by the programs' flags
  return flags;
}

std::string program_name(int argc, char** argv) {
  if (argc < 1 || !argv[0]) return "program";
  std::string n = argv[0];
  if (auto s = n.find_last_of('/'); s != std::string::npos) n = n.substr(s + 1);
  return n;
}

// 0: run the program; 1: exit 0 (help); 2: exit 2 (bad flags).
int parse_flags(int argc, char** argv) {
  const std::string name = program_name(argc, argv);
  std::vector<std::string> ours;
  program_args().clear();
  bool rest = false;
  for (int i = 1; i < argc; ++i) {
    if (!rest && std::strcmp(argv[i], "--") == 0) {
      rest = true;
      continue;
    }
    (rest ? program_args() : ours).push_back(argv[i]);
  }
  // A bare NAME:=VALUE before `--` is a ROS argument, as --ros-arg gives it: roslaunch and rosrun
  // append `__name:=` and `__log:=` to a node's command line, and a launch file's args= uses the
  // same form (docs/ros.md).
  // The value of a `--ros-arg` stays with it.
  std::vector<std::string> bare_ros_args, kept;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const std::string& a = ours[i];
    const bool value_of_flag = i > 0 && ours[i - 1] == "--ros-arg";
    if (!value_of_flag && !a.empty() && a[0] != '-' && a.find(":=") != std::string::npos)
      bare_ros_args.push_back(a);
    else
      kept.push_back(a);
  }
  ours = std::move(kept);
  CLI::App app{"A CES program. Flags common to all CES programs:", name};
  app.footer("Arguments after `--` are the program's own (ces::args()).");
  std::uint64_t seed_value = 0;
  std::size_t samples = 0;
  bool train = false;
  auto* seed_opt =
      app.add_option("--seed", seed_value, "seed of the random engine (same seed: same output)");
  auto* samples_opt = app.add_option("--samples", samples, "samples per sampled distribution")
                          ->check(CLI::Range(std::size_t{1}, std::size_t{100000000}));
  app.add_flag("--train", train, "training mode: .train() updates the approximators");
  double time_limit = 0;
  std::string trace_path, report_path;
  app.add_option("--time", time_limit, "simulated seconds a robot program runs, then ends cleanly")
      ->check(CLI::PositiveNumber);
  app.add_option("--weights", weights_path(),
                 "approximators' parameters: loaded at start, saved at the end of a --train run");
  app.add_option("--trace", trace_path, "write every simulator cycle to FILE (JSON lines)");
  app.add_option("--report", report_path, "write the run's report to FILE (JSON)");
  std::string robot_name = "sim";
  std::vector<std::string> ros_args;
  app.add_option("--robot", robot_name,
                 "the robot: sim (the built-in simulator) or ros (a robot over ROS topics, "
                 "docs/ros.md)")
      ->check(CLI::IsMember({"sim", "ros"}));
  app.add_option("--ros-arg", ros_args,
                 "with --robot ros: a ROS remapping or private parameter, e.g. sonar:=/b21/sonar "
                 "or _timeout:=5 (repeatable)")
      ->allow_extra_args(false);
  detail::replay_settings& rs = replay_flags();
  rs = detail::replay_settings{};
  app.add_option("--snapshots", rs.record_dir,
                 "record snapshots of the run into DIR, for --replay (docs/debugging.md)");
  app.add_option("--snapshot-every", rs.every, "cycles between two snapshots")
      ->capture_default_str();
  app.add_option("--replay", rs.replay_dir,
                 "replay the run recorded in DIR from its latest snapshot before --stop-at");
  app.add_option("--stop-at", rs.stop_at,
                 "stop at this cycle (N) or simulated time (Ns, Nm, Nh): ces::replay_stop()");
  std::vector<std::pair<CLI::Option*, bool*>> given;
  for (const detail::flag_entry& f : program_flags()) {
    CLI::Option* o = nullptr;
    switch (f.kind) {
    case detail::flag_kind::text:
      o = app.add_option(f.name, *static_cast<std::string*>(f.value), f.help);
      break;
    case detail::flag_kind::number:
      o = app.add_option(f.name, *static_cast<double*>(f.value), f.help);
      break;
    case detail::flag_kind::integer:
      o = app.add_option(f.name, *static_cast<long long*>(f.value), f.help);
      break;
    case detail::flag_kind::toggle:
      o = app.add_flag(f.name, *static_cast<bool*>(f.value), f.help);
      break;
    }
    o->group(name + "'s own flags");
    if (f.kind != detail::flag_kind::toggle) o->capture_default_str();
    if (f.required) o->required();
    given.emplace_back(o, f.given);
  }
  std::vector<std::string> reversed(ours.rbegin(), ours.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 1;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", name.c_str(), e.what(), name.c_str());
    return 2;
  }
  for (auto& [o, g] : given) *g = o->count() > 0;
  if (*samples_opt) config().samples = samples;
  if (*seed_opt) seed(seed_value);
  set_training(train);
  sim_options& so = default_sim_options();
  so.time_limit = time_limit;
  so.trace_path = trace_path;
  so.program_name = name;
  so.report_path = report_path;
  robot_choice& rc = default_robot_choice();
  rc.kind = robot_name == "ros" ? robot_kind::ros : robot_kind::sim;
  rc.ros_args = ros_args;
  rc.ros_args.insert(rc.ros_args.end(), bare_ros_args.begin(), bare_ros_args.end());
  if (rc.kind != robot_kind::ros && !rc.ros_args.empty()) {
    std::fprintf(stderr, "%s: error: --ros-arg and NAME:=VALUE need --robot ros (see %s --help)\n",
                 name.c_str(), name.c_str());
    return 2;
  }
  rc.node_name = name;
  rs.program = name;
  rs.args = program_args();
  rs.weights_path = weights_path();
  rs.time_limit = time_limit;
  if (const std::string bad = detail::check_replay_flags(rs, train); !bad.empty()) {
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", name.c_str(), bad.c_str(),
                 name.c_str());
    return 2;
  }
  return 0;
}

// The program's life: weights in, the program (a robot program ends cleanly when its simulated
// time is used up, then writes its report and trace), weights out.
// A robot fault (the robot, not the program, failed) keeps what was learnt until then: the
// weights are saved as at a clean end before the fault ends the program.
// The program failed: its error is the one to report, not a failure to write the digests.
void finish_replay_quietly() {
  try {
    detail::finish_replay(true);
  } catch (const std::exception&) {
  }
}

// A recording or a replay (docs/debugging.md) is set up once the weights are in and finished
// (the recording's digests written) also when the program fails.
int run_lifecycle(const std::function<int()>& body) {
  if (!weights_path().empty()) use_weights_file(weights_path());
  detail::start_replay(replay_flags());
  int status = 0;
  try {
    status = run_robot_program(body);
  } catch (const robot_fault&) {
    finish_weights();
    finish_replay_quietly();
    throw;
  } catch (...) {
    finish_replay_quietly();
    throw;
  }
  finish_weights();
  detail::finish_replay(false);
  return status;
}

template <class F>
int guarded(const std::string& name, F f) {
  try {
    return f();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 1;
  }
}

} // namespace

int run_program(int argc, char** argv, int (*user_main)()) {
  const int p = parse_flags(argc, argv);
  if (p) return p == 1 ? 0 : 2;
  return guarded(program_name(argc, argv),
                 [&] { return run_lifecycle([&] { return user_main(); }); });
}

int run_program(int argc, char** argv, int (*user_main)(int, char**)) {
  const int p = parse_flags(argc, argv);
  if (p) return p == 1 ? 0 : 2;
  // argv for a program's own main(argc, argv): it must outlive the program's run.
  static std::vector<std::string> storage;
  static std::vector<char*> pointers;
  storage.assign(1, argc > 0 && argv[0] ? argv[0] : "program");
  for (const std::string& a : program_args()) storage.push_back(a);
  pointers.clear();
  for (std::string& s : storage) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return guarded(program_name(argc, argv), [&] {
    return run_lifecycle(
        [&] { return user_main(static_cast<int>(storage.size()), pointers.data()); });
  });
}

namespace detail {
void register_flag(const flag_entry& entry) {
  program_flags().push_back(entry);
}
} // namespace detail

const std::vector<std::string>& args() {
  return program_args();
}

} // namespace ces
