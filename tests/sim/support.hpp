// Helpers shared by the simulator tests.
#pragma once

#include <ces/config.hpp>
#include <ces/robot.hpp>
#include <ces/sim.hpp>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace sim_test {

// This process's temporary folder, removed when the process ends.
inline struct temp_folder {
  std::filesystem::path dir;
  ~temp_folder() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
} temp_files;

inline std::string temp_path(const std::string& name) {
  if (temp_files.dir.empty())
    temp_files.dir =
        std::filesystem::temp_directory_path() / ("ces_sim_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(temp_files.dir);
  return (temp_files.dir / name).string();
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A world from JSON text with the robot and sensor defaults; walls given as a JSON array.
inline ces::world world_with_walls(const std::string& walls, const std::string& extra = "") {
  return ces::parse_world(R"({"name": "test", "walls": )" + walls +
                              R"(, "home": {"x": 1, "y": 1, "theta": 1.5707963267948966},
                                 "a": {"x": 1, "y": 5}, "b": {"x": 1, "y": 9}, "start_jitter_xy": 0,
                                 "start_jitter_theta": 0)" +
                              (extra.empty() ? "" : ", " + extra) + "}",
                          "test world");
}

inline ces::sim_options quiet_options(double time_limit = 0) {
  ces::sim_options o;
  o.time_limit = time_limit;
  o.progress = ces::sim_options::progress_mode::never;
  o.people = false;
  o.dispatcher = false;
  o.seed = 1;
  return o;
}

// Runs a §6 program as the program wrapper would: the default simulator, --time, --seed and
// --report, then returns the parsed report.
inline nlohmann::json run_program(int (*f)(), double seconds, std::uint64_t seed,
                                  const std::string& report_name,
                                  const std::string& trace_name = "") {
  ces::seed(seed);
  ces::sim_options& o = ces::default_sim_options();
  o = {};
  o.time_limit = seconds;
  o.progress = ces::sim_options::progress_mode::never;
  o.report_path = temp_path(report_name);
  if (!trace_name.empty()) o.trace_path = temp_path(trace_name);
  ces::set_robot(nullptr);
  const int status = ces::run_robot_program(f);
  REQUIRE(status == 0);
  REQUIRE_FALSE(ces::has_robot());
  nlohmann::json j = nlohmann::json::parse(read_text(o.report_path));
  o = {};
  return j;
}

// The report without its wall-clock and memory keys (the only ones that differ between equal runs).
inline nlohmann::json deterministic_part(nlohmann::json j) {
  j.erase("wall_seconds");
  j.erase("real_time_factor");
  j.erase("peak_rss_mib_by_hour");
  j.erase("heap_in_use_mib_by_hour");
  return j;
}

// z standard errors of a proportion p from n samples.
inline double proportion_tolerance(double p, double n, double z = 5) {
  return z * std::sqrt(p * (1 - p) / n) + 1e-12;
}

} // namespace sim_test
