// A Monte Carlo localization run on a recorded laser log, as `ces-mcl` and its peers make it:
// the plan (which scans, with which odometry), the scoring against the log's reference poses,
// and the outputs (report.json, trajectory.csv, mcl.png). The filter itself is not here: it is
// the CES program examples/mcl.ces (and, for comparison, the MRPT harness in peers/mrpt), so
// every filter compared is given the same inputs and scored by the same code.
//
// Invariants: a plan is a function of (log, mode, odometry noise, seed) alone, drawn from its own
// random stream (not the CES engine), so two programs given the same four see the same noisy
// odometry bit for bit. The scorer sees the estimates in step order, one per step.
#pragma once

#include <ces/localization.hpp>
#include <ces/pose.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ces {

enum class mcl_mode {
  tracking,  // the start pose is known
  global,    // the start is uniform over the map's free space
  kidnapped, // global, and once, unannounced, the robot is carried elsewhere
};
mcl_mode parse_mcl_mode(std::string_view name); // "tracking" | "global" | "kidnapped"
std::string_view mcl_mode_name(mcl_mode mode);

// The odometry motion model's noise (Probabilistic Robotics, sample_motion_model_odometry):
// a1 rotation from rotation, a2 rotation from translation, a3 translation from translation,
// a4 translation from rotation.
using odometry_alphas = std::array<double, 4>;
// The defaults of ces-mcl (docs/localization.md says why).
inline constexpr odometry_alphas default_odometry_alphas{0.02, 0.01, 0.02, 0.01};
odometry_alphas parse_odometry_alphas(std::string_view text); // "A1,A2,A3,A4", each >= 0

// The particle counts of ces-mcl and its peers when --particles is not given: a known start
// needs few; a start anywhere on the map needs enough to have some near the robot at once.
inline constexpr std::size_t default_tracking_particles = 2000;
inline constexpr std::size_t default_global_particles = 20000;
inline std::size_t default_particles(mcl_mode mode) {
  return mode == mcl_mode::tracking ? default_tracking_particles : default_global_particles;
}

// One filter update: the scan of the log to use and the odometry pose reported with it.
struct mcl_step {
  std::size_t scan = 0;   // index into carmen_log::scans
  double time = 0.0;      // the scan's log time (seconds from the log's start)
  pose2d odometry;        // the odometry the filter is given (the reference's increments with the
                          // motion model's noise, cumulated in the odometry's own frame)
  pose2d reference;       // where the robot is (the log's reference pose)
  bool kidnapped = false; // the robot was carried here since the previous step, unannounced:
                          // the odometry shows no motion for it
};

struct mcl_plan {
  mcl_mode mode = mcl_mode::tracking;
  odometry_alphas alphas = default_odometry_alphas;
  std::uint64_t seed = 1;
  pose2d start; // the known start (tracking); the first step's reference pose
  std::vector<mcl_step> steps;
  std::size_t kidnap_step = 0; // kidnapped mode: the index of the step after the carry, else 0
};

// Throws ces::error for a log without scans (or too short for the mode).
mcl_plan plan_mcl_run(const carmen_log& log, mcl_mode mode, const odometry_alphas& alphas,
                      std::uint64_t seed);

struct mcl_report {
  std::string log; // the log's file name
  std::string mode;
  std::string filter; // "ces" or the peer's name
  std::uint64_t seed = 0;
  std::size_t particles = 0;
  std::size_t scans = 0; // steps scored
  double position_rmse_m = 0;
  double heading_rmse_deg = 0;
  double max_error_m = 0;
  double lost_fraction = 0;
  std::optional<double> converged_after_s;     // log time of the first scan of convergence
  std::optional<double> converged_at_fraction; // its place in the run: step index / steps
  std::optional<double> recovered_after_s;     // kidnapped: log seconds from the carry to recovery
  double updates_per_s = 0; // filter updates per second of the filter's own wall time
  double update_seconds = 0;
  odometry_alphas alphas{};
};

// Scores estimates against the plan's reference poses (docs/localization.md, "Scores").
class mcl_scorer {
public:
  explicit mcl_scorer(const mcl_plan& plan);
  void add(const pose2d& estimate); // the estimate after step estimates().size()
  const std::vector<pose2d>& estimates() const { return estimates_; }
  // update_seconds: the filter's wall time over all updates (motion and measurement).
  mcl_report finish(std::string log_name, std::string filter, std::size_t particles,
                    double update_seconds) const;

private:
  const mcl_plan* plan_;
  std::vector<pose2d> estimates_;
};

std::string mcl_report_json(const mcl_report& r);

// "what: done/total (percent) ..." rewritten in place on standard error when it is a terminal,
// at most ten times a second; nothing otherwise (logs and CI stay clean).
class progress_line {
public:
  progress_line(std::string what, std::size_t total);
  void update(std::size_t done, std::string_view detail = {});
  void finish(); // ends the line (a terminal only)
  // A replayable run's snapshots (ces/replay.hpp) hold nothing of it: the count it shows is the
  // caller's, and its throttle is the wall clock's, which a replay does not repeat.
  void save_state(std::string&, bool) const {}
  void load_state(std::string_view&) {}

private:
  std::string what_;
  std::size_t total_;
  bool terminal_;
  double last_ = -1.0;
};

// Writes DIR/report.json, DIR/trajectory.csv and DIR/mcl.png (the map, the reference and
// estimated paths, the final particles), each atomically; creates DIR.
void write_mcl_outputs(const std::string& dir, const mcl_plan& plan, const occupancy_grid& map,
                       const mcl_scorer& scorer, const mcl_report& report,
                       const std::vector<pose2d>& final_particles);

} // namespace ces
