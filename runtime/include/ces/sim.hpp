// The 24-sonar corridor simulator: the default robot of spec §6 (see docs/simulator.md).
//
// A world (walls, home, two delivery points, the robot's and its sensors' parameters, people)
// is a ces::world, loaded from a small JSON file (load_world) or built in (default_world(), the
// same text as share/ces/worlds/corridor.json). World files are in SI units (metres, seconds,
// radians); the robot interface (ces/robot.hpp) speaks the paper's centimetres.
//
// Determinism: a simulator draws only from its own engines, seeded from the seed it is given
// (by default ces::current_seed() when it is created), one independent stream per part
// (sonar noise, odometry, people, camera frames, the dispatcher and the button). It never
// touches the program's random engine, so the program's own draws do not depend on what the
// simulator does, and the same seed and the same program give the same run, bit for bit.
//
// Program lifecycle (what the program wrapper calls):
//   default_sim_options()       the options the default simulator is created with: fill them
//                               from --time, --trace, --report (and CES_WORLD) before the
//                               program runs;
//   run_robot_program(f)        runs f, ends cleanly on ces::time_up, then finish_run();
//   finish_run()                finishes the current robot (report, trace) and drops it.
#pragma once

#include <ces/robot.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace ces {

struct vec2 {
  double x = 0, y = 0;
};
struct pose2 {
  double x = 0, y = 0, theta = 0; // metres, radians (counter-clockwise from +x)
};

// Everything about a world, in SI units. Defaults are the built-in corridor's robot and sensor
// parameters; a world file may give any subset of them (see docs/simulator.md).
struct world {
  std::string name = "unnamed";
  // Wall polylines (metres). Walls are two-sided segments; a concave corner between two
  // segments of one polyline reflects sound back strongly.
  std::vector<std::vector<vec2>> walls;
  pose2 home;                 // the start pose and the home point
  vec2 a, b;                  // delivery points A and B
  double home_radius = 1.5;   // the robot is "at home" (sees the dispatcher) within this
  double accept_radius = 3.0; // a honk within this of a requested point delivers there
  double start_jitter_xy = 0.05, start_jitter_theta = 0.05; // uniform +- at the start

  struct timing_params {
    double tick = 0.05;       // physics step and GETBUTTON's poll interval, s
    double scan_period = 0.5; // a full 24-sonar scan, odometry reading and camera frame, s
  } timing;

  struct robot_params {
    double radius = 0.26;        // the round base, m (52 cm across)
    double max_trans_vel = 0.40; // m/s (MAXTRANSVEL = 40 cm/s)
    double max_rot_vel = 0.5;    // rad/s (MAXROTVEL)
    double max_trans_acc = 0.8;  // m/s^2
    double max_rot_acc = 3.0;    // rad/s^2
  } robot;

  struct sonar_params {
    double ring_radius = 0.26;            // transducers on the base's perimeter, m
    double min_range = 0.08;              // closer echoes read as this, m
    double max_range = 8.0;               // no echo reads as this, m
    double half_cone_deg = 15;            // main lobe half angle
    int rays = 7;                         // rays traced across the cone
    double max_incidence_deg = 25;        // a wall echoes a ray striking it closer to normal
    double person_max_incidence_deg = 70; // people (round, clothed) echo up to this
    double corner_radius = 0.10;          // a concave corner within this echoes any ray
    // The four-part beam model (Probabilistic Robotics 6.3): shares of short, max and random
    // readings; the rest are hits with sigma = sigma_hit_const + sigma_hit_prop * range.
    double z_short = 0.03, z_max = 0.02, z_rand = 0.02;
    double lambda_short = 1.0; // 1/m, the exponential of short readings
    double sigma_hit_const = 0.01, sigma_hit_prop = 0.01;
  } sonar;

  struct odometry_params {
    // The odometry motion model (Probabilistic Robotics 5.4), SI units (rad, m).
    double alpha1 = 0.01, alpha2 = 0.0005, alpha3 = 0.001, alpha4 = 0.0001;
    // Per-robot systematic error drawn at start-up: the translation scale is off by
    // +-U(0.5, 1) * trans_bias, the rotation scale by +-U(0.5, 1) * rot_bias, and the heading
    // drifts by +-U(0.5, 1) * drift radians per metre travelled.
    double trans_bias = 0.03, rot_bias = 0.05, drift = 0.01;
  } odometry;

  struct people_params {
    double mean_interval = 40; // s between people entering (Poisson); <= 0: no people
    int max_count = 4;
    double radius = 0.22;
    double speed_min = 1.0, speed_max = 1.5; // m/s
    // The band people walk in: x in [x_min, x_max], entering at y_min or y_max.
    double x_min = 0.3, x_max = 1.9, y_min = 0.4, y_max = 39.6;
    double look_ahead = 3.0; // they see the robot this far ahead and step aside
    double side_speed = 0.8; // m/s sideways
    double clearance = 0.12; // gap they keep from the robot when passing, m
    double give_up = 8.0;    // s blocked before turning back
  } people;

  struct dispatcher_params {
    // At home a person shows a gesture to the camera: no arm for U(idle_min, idle_max) s, then
    // a request (left -> A, right -> B, both -> A then B) held until the robot leaves home or
    // for hold_max s. A robot leaving within `grace` s after the request ended takes it.
    double idle_min = 3, idle_max = 6, hold_max = 20, grace = 3;
    double button_delay_min = 2, button_delay_max = 8; // HORN -> button press, s
  } dispatcher;

  struct camera_params {
    double noise = 0.04; // per-pixel Gaussian noise
    double background_min = 0.1, background_max = 0.5;
    double contrast_min = 0.35, contrast_max = 0.5;
    double gradient = 0.15; // lighting slope across the image, +-
    double shift = 3.0;     // person's horizontal offset, +- px
    double scale_min = 0.85, scale_max = 1.15;
  } camera;

  // The robot interface's constants (cm, cm/s, rad/s).
  robot_constants constants() const;
};

// The built-in corridor (identical to share/ces/worlds/corridor.json).
const world& default_world();
// The built-in corridor's JSON text.
std::string_view default_world_json();
// Parses a world from JSON text; `origin` names it in error messages. Unknown keys and bad
// values throw ces::error naming the key.
world parse_world(std::string_view json_text, std::string_view origin = "world");
world load_world(const std::string& path);

struct sim_options {
  double time_limit = 0;             // simulated seconds; 0 = no limit (--time)
  std::string trace_path;            // JSON lines, one per scan (--trace); empty: none
  std::string report_path;           // JSON object (--report); empty: none
  std::string program_name;          // the trace header's "program" (the wrapper: argv[0]'s name)
  std::string world_path;            // a world file; empty: default_world() (or CES_WORLD)
  std::optional<std::uint64_t> seed; // default: ces::current_seed() at creation
  enum class progress_mode { automatic, never, always } progress = progress_mode::automatic;
  bool people = true;     // false: nobody walks the corridor
  bool dispatcher = true; // false: nobody at home (blank images everywhere)
  // Guided runs (docs/simulator.md, "Guided training"): an operator drives the robot through
  // the requested deliveries on the true pose, as the paper's hand-collected training data was
  // gathered; the program's SETVEL commands are recorded, not executed. automatic: guided
  // exactly when the program is in training mode when the simulator is created; CES_GUIDE=0/1
  // in the environment overrides automatic. hold (CES_GUIDE=hold): the operator keeps the robot
  // at home, where the dispatcher's requests come and go — a gesture test session (the paper's
  // independently collected test images) for a trained program.
  enum class guide_mode { automatic, on, off, hold } guide = guide_mode::automatic;
  // The guided operator's route (docs/simulator.md, "Guided training"): how far either side of
  // the goal's line it weaves (m, 0 to 1.5; CES_GUIDE_WEAVE overrides), and every how many
  // metres along the corridor it stops and turns the robot once around in place (0: only at the
  // delivery points; otherwise at least 1 m; CES_GUIDE_TURN_EVERY overrides).
  double guide_weave = 0.45;
  double guide_turn_every = 0.0;
};
// The options the default simulator is created with (filled by the program wrapper).
sim_options& default_sim_options();

// Counters and error sums from which the report is computed.
struct sim_stats {
  double sim_seconds = 0, wall_seconds = 0;
  long deliveries_requested = 0, deliveries_completed = 0, wrong_location = 0;
  long collisions = 0, horns = 0, button_presses = 0, scans = 0, people_entered = 0;
  std::vector<double> delivery_errors_m;
  // The process's peak resident memory (MiB) at each full simulated hour: a soak run reads from
  // one report whether memory grows with time (docs/reliability.md).
  std::vector<double> peak_rss_mib_by_hour;
  // Heap bytes in use (MiB, glibc's mallinfo2) at the same instants: a leak grows it, a passing
  // peak does not (freed memory stays in the process, so resident memory keeps a peak's size).
  std::vector<double> heap_in_use_mib_by_hour;
  double sq_x = 0, sq_y = 0;
  long n_x = 0, n_y = 0; // position errors (m^2)
  // The largest distance between the (x, y) estimate and the truth over the scans after the
  // first 10 s at which the program recorded both (m); negative while there is none.
  double position_error_max_m = -1;
  double sq_theta = 0;
  long n_theta = 0; // rad^2
  double sq_alpha = 0;
  long n_alpha = 0;                                          // rad^2, modulo pi
  long gesture_examples = 0, gesture_errors = 0;             // images with a person
  long gesture_blank_examples = 0, gesture_blank_errors = 0; // images without one
  long unattributed_train = 0;
  double distance_m = 0;             // true path length
  double odometry_final_error_m = 0; // raw odometry against the truth at the end
};

struct person_state {
  double x, y;  // m
  double speed; // m/s along y, signed
  double radius;
  bool avoids = true; // false: a statue (tests)
  double blocked_for = 0, lane = 0;
};

class simulator final : public robot {
public:
  explicit simulator(world w = default_world(), sim_options o = {});
  ~simulator() override;
  simulator(const simulator&) = delete;
  simulator& operator=(const simulator&) = delete;

  // ---- ces::robot ----
  void get_sonar(std::span<double, sonar_count> ranges_cm) override;
  odometry_reading get_odometry() override;
  void get_image(std::span<double, image_pixels> pixels) override;
  void set_velocity(double trans_cm_s, double rot_rad_s) override;
  void horn() override;
  bool get_button() override;
  double target(target_channel c) override;
  robot_constants constants() const override;
  double time() const override;
  void note_target(std::string_view name, target_channel c, double value) override;
  void note_estimate(target_channel c, double estimate, double truth) override;
  void note_trace_values(std::string_view name, std::span<const double> values) override;
  void note_unattributed_train() override;
  void finish() override;
  void save_state(std::string& out, bool digest) const override; // sim_snapshot.cpp
  void load_state(std::string_view& in) override;
  void stop_replay() override;

  // ---- inspection and control for tests, tools and benchmarks ----
  const world& get_world() const;
  const sim_options& options() const;
  std::uint64_t seed() const;
  pose2 true_pose() const;
  pose2 odometry_pose() const; // raw odometry integrated from the start pose (m, rad)
  void set_pose(pose2 p);      // teleport (clears contact, keeps odometry's own pose)
  vec2 true_velocity() const;  // (m/s, rad/s)
  // Advance simulated time by `seconds` (rounded up to ticks), as if the program waited.
  void advance(double seconds);
  // Noise-free ranges from the current pose (m): the ray-traced echo, max_range where none.
  std::array<double, sonar_count> expected_ranges() const;
  // One noisy reading for the given expected range (m), from the sonar stream.
  double noisy_range(double expected_m);
  // The odometry's systematic errors drawn for this robot.
  struct odometry_bias {
    double trans_scale, rot_scale, drift_per_m;
  };
  odometry_bias bias() const;
  std::vector<person_state>& people();
  // The gesture class the dispatcher shows now (0 none, 1 left, 2 right, 3 both; -1 when the
  // robot is not at home and nobody is visible).
  int visible_gesture() const;
  bool at_home() const;
  double clearance() const; // distance from the robot's edge to the nearest wall or person, m
  const sim_stats& stats() const;
  // The report as JSON text (what --report writes); wall_seconds is the only key that differs
  // between two runs with the same seed.
  std::string report_json() const;

  struct impl;

private:
  std::unique_ptr<impl> p_;
};

// Renders one camera image of gesture class g (0 none, 1 left, 2 right, 3 both; -1: no
// person) with the camera's variation, drawing from `rng`.
void render_image(const world::camera_params& cam, int g, std::mt19937_64& rng,
                  std::span<double, image_pixels> out);

// The current robot as a simulator, or nullptr when it is another robot (or none exists).
simulator* current_simulator();

// Finishes the current robot (the simulator writes --report and --trace, atomically) and drops
// it. Without a robot, writes a report of an empty run when default_sim_options().report_path
// is set, and an empty trace (no cycle ran) when its trace_path is. Safe to call more than once.
// Returns the report's JSON text ("" for a non-simulator).
std::string finish_run();

// Runs a robot program: f() until it returns or the simulated time is used up (ces::time_up
// ends it cleanly with status 0), then finish_run(). Another exception is rethrown after
// finish_run(), so the trace of a failed run is kept.
int run_robot_program(const std::function<int()>& f);

// Writes `text` to `path` atomically: a temporary file in the same folder, fsynced and renamed
// over `path` (the runtime's one atomic-write helper); on failure ces::error "cannot write
// 'PATH': what failed", and `path` is as it was.
void write_file_atomically(const std::string& path, std::string_view text);

} // namespace ces
