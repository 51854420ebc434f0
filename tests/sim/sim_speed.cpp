// ces_sim_speed: how much faster than real time the simulator runs (not a unit test: timing
// depends on the machine and its load). Runs each §6 program for the given simulated time
// (default 3600 s) and prints the real-time factor.
//   build-sim/tests/sim/ces_sim_speed [seconds]
#include "programs.hpp"

#include <ces/config.hpp>
#include <ces/sim.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 3600.0;
  struct entry {
    const char* name;
    int (*main)();
  } programs[] = {{"drive_straight", sim_programs::drive_straight_main},
                  {"spin", sim_programs::spin_main},
                  {"oracle_mail", sim_programs::oracle_mail_main}};
  double worst = 1e300;
  for (const entry& e : programs) {
    ces::seed(7);
    ces::default_sim_options() = {};
    ces::default_sim_options().time_limit = seconds;
    ces::default_sim_options().progress = ces::sim_options::progress_mode::never;
    ces::set_robot(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      e.main();
    } catch (const ces::time_up&) {
    }
    const std::string report = ces::finish_run();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto j = nlohmann::json::parse(report);
    const double rtf = j["sim_seconds"].get<double>() / wall;
    worst = std::min(worst, rtf);
    std::printf("%-15s %7.0f s simulated in %6.3f s wall: %8.0fx real time  (collisions %ld, "
                "deliveries %ld/%ld)\n",
                e.name, j["sim_seconds"].get<double>(), wall, rtf, j["collisions"].get<long>(),
                j["deliveries_completed"].get<long>(), j["deliveries_requested"].get<long>());
  }
  std::printf("slowest: %.0fx real time (needed: 100x)\n", worst);
  return worst >= 100 ? 0 : 1;
}
