// The laser robot a localization program filters: where its scans and odometry come from, where
// its pose estimates go, and who may restart it. ces-mcl (examples/mcl.ces) is one program over
// two of them:
//
// - a recorded CARMEN log played through an mcl_plan (ces/mcl_run.hpp): every scan, the plan's
//   odometry, scored against the log's reference poses afterwards;
// - ROS (ces_mcl_node, docs/localization.md "On a ROS robot"): amcl's interface — `scan` in,
//   odometry from tf (odom -> base_link), the map from a map_server YAML or the `map` topic,
//   `amcl_pose`, `particlecloud` and the map -> odom transform out, `initialpose` and the
//   `global_localization` service in. It lives in libces_ros.so, opened with dlopen like the
//   mail robot's backend (ces/ros.hpp): nothing of ROS is linked into a program that does not
//   use it, and this header names no ROS type.
//
// Invariant: a robot hands out readings in time order, each at most once; a reading's odometry
// is the odometry pose at the scan's time, in the odometry's own frame.
#pragma once

#include <ces/error.hpp>
#include <ces/localization.hpp>
#include <ces/mcl_run.hpp>
#include <ces/pose.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ces {

// One scan to filter and the odometry at its time.
struct laser_reading {
  double time = 0; // seconds: the log's time, or the scan's stamp (ROS time) on ROS
  laser_scan scan; // in the laser's frame
  pose2d laser;    // the laser's pose in the robot's (base) frame; the logs': (0, 0, 0)
  pose2d odometry; // the odometry pose at the scan's time
};

// A restart of the filter asked for from outside: at a pose with a (diagonal) spread, as rviz's
// "2D Pose Estimate" sends on `initialpose` and amcl's initial_pose_* parameters give at the
// start; or anywhere in the map's free space (the `global_localization` service).
struct relocalization {
  enum class kind { pose, global } what = kind::pose;
  pose2d mean;
  double var_x = 0, var_y = 0, var_theta = 0; // m^2, m^2, rad^2; all 0: exactly at `mean`
};

// What the filter holds after a reading: published by the ROS robot, scored by the log's.
struct laser_estimate {
  double time = 0;                          // the reading's
  pose2d mean;                              // ces::mean of the pose
  std::array<std::array<double, 3>, 3> cov; // ces::covariance of (x, y, theta)
  pose2d odometry;                          // the reading's (for map -> odom)
  const std::vector<pose2d>* particles = nullptr;
};

// The filter's settings where the robot decides them: ROS parameters (amcl's names, docs/
// localization.md) on ROS; ces-mcl's flags for a log.
struct laser_filter_settings {
  std::size_t particles = default_tracking_particles; // amcl's max_particles
  odometry_alphas alphas = default_odometry_alphas;   // odom_alpha1..4
  likelihood_field_params field;                      // laser_max_beams, laser_sigma_hit, ...
  // Augmented MCL's averages of the per-beam fit (recovery_alpha_slow, recovery_alpha_fast);
  // fresh poses are drawn when the fast one falls below recovery_ratio of the slow one.
  double recovery_alpha_slow = 0.001, recovery_alpha_fast = 0.1, recovery_ratio = 0.8;
};

class laser_robot {
public:
  virtual ~laser_robot() = default;
  virtual laser_filter_settings settings() const = 0;
  // The map to localize in; a ROS robot waits for one (logging that it waits) until it comes.
  // Called once, before the first next(); the map lives as long as the robot.
  virtual const occupancy_grid& map() = 0;
  // A pending restart (each is handed out once), including the start's: nullopt when none.
  virtual std::optional<relocalization> take_relocalization() = 0;
  // The next reading; nullopt when the run is over (the log's end, the time limit, shutdown).
  virtual std::optional<laser_reading> next() = 0;
  // The estimate after the reading next() gave last.
  virtual void publish(const laser_estimate& e) = 0;
  // The filter drew fresh poses for this share of its particles after the estimate (augmented
  // MCL's recovery): the log robot's trace lists it; the ROS robot ignores it.
  virtual void note_recovery(double share) { (void)share; }

  // Snapshots of a recorded run (docs/debugging.md, "Replaying a run"; ces/replay.hpp: a
  // program's std::unique_ptr<laser_robot> is saved through these): the robot's state appended
  // to `out` (`digest`: only what the run's course depends on) and restored from `in`; time() the
  // log time of the reading the next next() hands out (the run's clock for --stop-at Ns);
  // stop_replay() a replay stopped before the next next(). A robot whose world cannot be rewound
  // (ROS) keeps these defaults: a recording or replay over it fails at its first cycle.
  virtual void save_state(std::string& out, bool digest) const {
    (void)out, (void)digest;
    throw error("this laser robot cannot be recorded or replayed: a ROS robot's world cannot be "
                "rewound (docs/debugging.md, \"What cannot be replayed\")");
  }
  virtual void load_state(std::string_view& in) {
    (void)in;
    throw error("this laser robot cannot restore a snapshot: only a log can be replayed");
  }
  virtual double time() const { return -1.0; }
  virtual void stop_replay() {}
};

// ---- A recorded log ----

// A log played through a plan (ces-mcl without --robot ros): the plan's steps in order, each its
// scan and the plan's odometry; the start's relocalization from the plan's mode (tracking:
// exactly at plan.start; global and kidnapped: anywhere); each estimate handed to the scorer.
class log_laser_robot final : public laser_robot {
public:
  // The log and the plan must outlive the robot.
  log_laser_robot(const carmen_log& log, const mcl_plan& plan, occupancy_grid map,
                  laser_filter_settings settings);
  laser_filter_settings settings() const override { return settings_; }
  const occupancy_grid& map() override { return map_; }
  std::optional<relocalization> take_relocalization() override;
  std::optional<laser_reading> next() override;
  void publish(const laser_estimate& e) override;
  void note_recovery(double share) override;
  const mcl_scorer& scorer() const { return scorer_; }

  void save_state(std::string& out, bool digest) const override;
  void load_state(std::string_view& in) override;
  double time() const override;
  void stop_replay() override;

private:
  // The trace, format v1 with robot "log" (docs/trace-format.md, log_trace.cpp): written to the
  // program's --trace (default_sim_options().trace_path; empty: none), atomically, when the log
  // ends or a replay stops. A line opens when next() hands out its step and closes at the next
  // next() (or at the end), with the watched variables and the events of its cycle.
  struct trace_line {
    bool open = false;
    std::string head;   // the keys known when the line opened and at the estimate
    std::string events; // restarts, the carry, recoveries so far
    std::uint64_t resamples = 0, fallbacks = 0; // the core's counts when the line opened
  };
  void open_line(const mcl_step& step);
  void note_restart(const relocalization& r);
  void note_estimate(const pose2d& estimate, const pose2d& reference);
  void close_line();
  void write_trace();
  std::string trace_header() const;
  std::string run_identity() const;

  const carmen_log* log_;
  const mcl_plan* plan_;
  occupancy_grid map_;
  laser_filter_settings settings_;
  mcl_scorer scorer_;
  std::size_t next_step_ = 0;
  bool started_ = false;
  std::string trace_path_, program_;
  std::string trace_;     // the header and the closed lines
  std::size_t lines_ = 0; // the number of the next line (= its cycle)
  trace_line line_;
  bool written_ = false;
};

// ---- ROS (libces_ros.so) ----

struct ros_laser_options {
  std::string node_name = "ces_mcl_node"; // `__name:=` overrides it
  std::vector<std::string> ros_args; // remappings and private parameters (docs/localization.md)
  double time_limit = 0;             // ROS seconds from the first scan (--time); 0: none
  // Reads a map_server YAML (ces::read_map, which the plugin does not link): the `map_file`
  // parameter.
  std::function<occupancy_grid(const std::string& yaml_path)> read_map;
};

// The version of ros_laser_options' layout and of laser_robot's virtual members that libces_ros.so
// and the program must agree on.
inline constexpr int ros_laser_plugin_abi = 2;

// Loads libces_ros.so (where ces/ros.hpp says) and creates the ROS laser robot. Throws
// ces::error naming every place tried when it is not there.
std::unique_ptr<laser_robot> load_ros_laser_robot(ros_laser_options o);

} // namespace ces

// libces_ros.so's entry point. Returns a new robot (the caller owns it), or throws ces::error.
extern "C" ces::laser_robot* ces_ros_create_laser_robot(int abi,
                                                        const ces::ros_laser_options* options);
