// The ROS backend (docs/ros.md): ces::robot over ROS 1 topics, built into libces_ros.so.
//
// Threading: everything runs on the program's thread. The node's subscriptions go to a callback
// queue of its own, which is drained only inside the robot calls, so the state below is never
// touched concurrently (roscpp's threads only fill the queue).
//
// Stepping: the backend publishes `cmd_vel` exactly when it must wait for a reading the robot
// has not produced yet and no such command is outstanding (one that no scan, or lock-stepped no
// button press, has answered yet). A lock-stepped ces_sim_node advances one scan period for
// each command it receives (or to the tick of a button press), so the program and the simulator
// take turns as they do in one process; a real robot's base simply receives the program's
// command once per scan. ROS orders no message on one topic against another: with a simulator
// behind the topics (its sim_report), readings are matched to the delivered scan by their
// stamps, and honks and presses are settled through its reports before the next command.
//
// The class is declared here and defined in three files: ros_robot.cpp (construction, the ROS
// set-up, the ces::robot calls and the waiting), ros_callbacks.cpp (the subscriptions' callbacks
// and the lookups of truths and labels) and ros_trace_report.cpp (the delivered scan, the trace
// and the report).
#pragma once

#include "convert.hpp"
#include <ces/atomic_file.hpp>

#include <ces/error.hpp>
#include <ces/robot.hpp>
#include <ces/ros.hpp>

#include "messages.hpp"

#include <ros/callback_queue.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ces::ros_backend {

using steady = std::chrono::steady_clock;

double seconds_since(steady::time_point t);

// t - seconds, but not before ROS time 0 (ros::Time cannot hold a negative time).
ros::Time earlier(const ros::Time& t, double seconds);

struct stamped_pose {
  ros::Time stamp;
  rosconv::planar_pose pose;
};
struct stamped_label {
  ros::Time stamp;
  bool left = false, right = false;
  int person = -1; // buttons[2] when given: 1 a person in view, 0 nobody; -1 not said
};

class ros_robot final : public robot {
public:
  explicit ros_robot(const ros_robot_options& o);

  ~ros_robot() override;

  // ---- ces::robot ----
  void get_sonar(std::span<double, sonar_count> ranges_cm) override;
  // Matched by stamps (a bag, a lock-stepped simulator): the increments stamped up to the
  // delivered scan's cycle (once the cycle's reading has arrived); a second call in the same
  // cycle reads no motion.
  odometry_reading odometry_of_delivered_scan();
  odometry_reading get_odometry() override;
  // Matched by stamps: the newest image stamped in the delivered scan's cycle or before it.
  void image_of_delivered_scan(std::span<double, image_pixels> pixels);
  void get_image(std::span<double, image_pixels> pixels) override;
  void set_velocity(double trans_cm_s, double rot_rad_s) override;
  void horn() override;
  // A simulator behind the topics reports each cycle's button presses: the next command waits
  // until that report and every press it counts have arrived (ROS orders no message on
  // `button` against `sonar`), so the program never sees a press a cycle late.
  bool cycle_settled() const;
  long simulator_horns() const;
  bool get_button() override;
  double target(target_channel c) override;
  // Read when first asked for (the robot's driver sets them when it starts, maybe after us).
  robot_constants constants() const override;
  double time() const override { return have_t0_ ? (now_stamp_ - t0_).toSec() : 0.0; }
  void note_target(std::string_view name, target_channel, double value) override;
  void note_estimate(target_channel c, double estimate, double truth) override;
  void note_trace_values(std::string_view name, std::span<const double> values) override;
  void note_unattributed_train() override { ++unattributed_; }
  void finish() override;

private:
  // ---- ROS set-up ----
  static void init_ros(const ros_robot_options& o);
  static void wait_for_master(double seconds);
  void await_publisher_connections();
  void read_constants();
  static std::string topic(const ros::Subscriber& s) { return s.getTopic(); }

  // ---- waiting ----
  void check_time() const {
    if (is_time_up_) throw time_up();
  }

  // Waits until ready(); with `request_step`, first sends the program's command if none is
  // outstanding, so that a lock-stepped robot advances. Past stop_after seconds of waiting the
  // robot is stopped; past the timeout the wait ends the run (`~on_timeout`: a robot_fault, or
  // with `end` after data has flowed, time_up).
  template <class Ready, class Step, class Why = std::nullptr_t>
  void wait(Ready ready, std::string_view what, const std::string& topic_name, Step step_wanted,
            Why why = nullptr);

  // The scan whose cycle the other readings belong to: the newest received, or reading every
  // scan, the one delivered last.
  ros::Time cycle_ref() const;

  // A simulator is behind the topics when it reports (ces_sim_node's sim_report).
  bool simulator_present() const { return !reports_.empty() || report_sub_.getNumPublishers() > 0; }

  // Readings matched to the delivered scan by their stamps, from queues: reading a bag, and
  // lock-stepped with a simulator (so that which messages have arrived does not matter). A live
  // robot: the newest of each.
  bool stamp_matched() const { return every_scan_ || simulator_present(); }

  // Lock-stepped: the newest queued scan stamped at or before the program's time (the scan
  // before a button press the program waited for), else the next one.
  std::size_t scan_at_program_time() const;
  bool in_cycle(const ros::Time& stamp) const;
  std::string no_reading_or_stale(const char* what, long seq, const ros::Time& stamp,
                                  const std::string& topic_name) const;
  std::string stale_message(const char* what, const ros::Time& stamp) const;
  void send_command(double v, double w);
  void stop_robot();
  void raise_fault();

  // ---- callbacks: convert and store; errors wait for the program's thread ----
  void fault(std::string message);
  void note_first_reading(const ros::Time& stamp);
  void on_scan(const rosmsg::ptr<rosmsg::LaserScan>& m);
  void on_odom(const rosmsg::ptr<rosmsg::Odometry>& m);
  void on_image(const rosmsg::ptr<rosmsg::Image>& m);
  std::size_t queue_cap() const { return every_scan_ ? 100000 : 1000; }
  void on_button(const rosmsg::ptr<rosmsg::Empty>&);
  void on_truth(const rosmsg::ptr<rosmsg::Odometry>& m);
  void on_label(const rosmsg::ptr<rosmsg::Joy>& m);
  void on_report(const rosmsg::ptr<rosmsg::String>& m);

  // ---- truths ----
  // The ground truth of the newest scan's cycle. In training mode it is waited for; outside
  // training mode too once the robot has published one (a simulator), otherwise there is none.
  std::optional<rosconv::planar_pose> truth_now();

  // The label of the image GETIMAGE returned last (before any: of the newest scan's cycle).
  std::optional<stamped_label> label_now();

  // ---- scans, the trace and the report ----
  // Delivers the queued scan at `index` (and drops the ones before it), or without an index the
  // newest received.
  void deliver_scan(std::optional<std::size_t> index);
  // The instant the run ended at: the time limit when it ended the run (in one process the
  // simulator runs to it, also inside a wait for the button), else the program's time.
  ros::Time end_instant() const;
  // The simulator's report of end_instant(), or the newest before it (a limit between two
  // scans: the simulator's state of the scan before it); with `exact`, nothing while a report
  // of the instant may still come.
  const nlohmann::json* matching_report(bool exact = false);
  void open_trace();
  void close_line();
  void close_trace();
  std::string report_text(double wall);
  void write(const std::string& path, const std::string& text);

  struct stamped_report {
    ros::Time stamp;
    nlohmann::json report;
  };

  ros_robot_options opt_;
  steady::time_point wall_start_ = steady::now();
  std::unique_ptr<ros::NodeHandle> nh_, pnh_;
  ros::CallbackQueue queue_;
  ros::Publisher cmd_pub_, horn_pub_;
  ros::Subscriber sonar_sub_, odom_sub_, image_sub_, button_sub_, truth_sub_, label_sub_,
      report_sub_;

  double timeout_ = 10, startup_timeout_ = 30, stop_after_ = 1, sync_tolerance_ = 0.25;
  double odom_jump_m_ = 0.5, odom_jump_rad_ = 1.0, button_tick_ = 0.05, subscriber_wait_ = 2.0;
  bool no_cmd_subscriber_ = false;
  bool connections_awaited_ = false;
  bool end_on_timeout_ = false;
  robot_constants constants_;
  bool constants_ok_ = false, constants_read_ = false;
  std::string missing_constants_;
  int missing_count_ = 0;

  std::string fault_;
  bool is_time_up_ = false, ended_by_timeout_ = false, finished_ = false;
  bool have_t0_ = false;
  ros::Time t0_, now_stamp_;
  bool step_outstanding_ = false;
  double cmd_v_ = 0, cmd_w_ = 0; // m/s, rad/s
  long commands_sent_ = 0, stops_ = 0;

  bool every_scan_ = false; // ~every_scan: read the scans in order, none skipped (a bag)
  struct queued_scan {
    ros::Time stamp;
    std::array<double, sonar_count> cm;
  };
  struct queued_odometry {
    ros::Time stamp;
    double rotation, transl; // rad, m
  };
  struct queued_image {
    ros::Time stamp;
    std::array<double, image_pixels> pixels;
  };
  std::deque<queued_scan> scan_queue_;
  std::deque<queued_odometry> odom_queue_;
  std::deque<queued_image> image_queue_;
  std::array<double, sonar_count> scan_cm_{}, pending_scan_cm_{};
  ros::Time scan_stamp_;
  long scan_seq_ = 0, scan_read_ = 0, scans_read_ = 0;

  rosconv::planar_pose odom_pose_;
  bool have_odom_ = false;
  double unread_rot_ = 0, unread_trans_ = 0; // rad, m
  ros::Time odom_stamp_;
  long odom_seq_ = 0, odom_read_ = 0, odom_jumps_ = 0;

  std::array<double, image_pixels> image_{};
  ros::Time image_stamp_, image_read_stamp_;
  long image_seq_ = 0, image_read_ = 0;

  long presses_pending_ = 0, presses_ = 0, horns_ = 0, unattributed_ = 0;
  bool horn_unanswered_ = false;
  long presses_taken_ = 0; // presses GETBUTTON has returned
  struct press_time {
    ros::Time stamp;
    bool at_scan; // made at a scan's time
  };
  std::vector<press_time> press_stamps_; // the simulator's: when each press was made
  ros::Time scan_due_;                   // a scan stamped so is on its way (a press at its time)
  ros::Time program_time_;               // the delivered scan's stamp, or a press's after it
  std::deque<stamped_pose> truths_;
  std::deque<stamped_label> labels_;
  std::deque<stamped_report> reports_;

  // What a simulator's report says of the instant it is stamped with: its scan count and
  // simulated time, and (each cycle) its readings and (each cycle and press) the true pose as
  // the simulator's doubles. The standard messages carry them rounded (LaserScan's ranges are
  // float32, a yaw goes through a quaternion); with these the program reads exactly what it
  // reads in one process. Kept 30 s back from the delivered scan (a reading older than that
  // is not looked up again).
  struct exact_instant {
    long scans = -1;
    double sim_seconds = 0;
    std::optional<std::array<double, sonar_count>> sonar_cm;
    std::optional<std::pair<double, double>> odom; // rad, cm
    std::optional<rosconv::planar_pose> truth;
  };
  std::map<ros::Time, exact_instant> exact_;
  const exact_instant* exact_at(const ros::Time& stamp) const {
    const auto it = exact_.find(stamp);
    return it == exact_.end() ? nullptr : &it->second;
  }
  // The label of the image GETIMAGE returned last, without waiting (label_now's choice).
  std::optional<stamped_label> current_label() const;
  // The estimates' figures the simulator computes in one process (its trace_and_report.cpp),
  // computed the same way here: the simulator behind the topics never sees the estimates.
  void note_position_error(int axis, double e);
  void flush_gesture();
  long position_scan_ = -1;
  double position_error_[2] = {0, 0};
  bool position_have_[2] = {false, false};
  double position_error_max_m_ = -1;
  struct gesture_acc {
    bool any = false, wrong = false, person = false;
  } gacc_;
  long gesture_examples_ = 0, gesture_errors_ = 0, gesture_blank_examples_ = 0,
       gesture_blank_errors_ = 0;

  double sq_x_ = 0, sq_y_ = 0, sq_theta_ = 0, sq_alpha_ = 0;
  long n_x_ = 0, n_y_ = 0, n_theta_ = 0, n_alpha_ = 0;

  std::unique_ptr<detail::atomic_file> trace_;
  bool line_open_ = false;
  std::map<std::string, double> line_targets_;
  std::map<std::string, std::pair<double, double>> line_estimates_;
  std::map<std::string, std::vector<double>> line_values_;
  double line_odom_rot_ = 0, line_odom_trans_ = 0; // rad, cm
};

template <class Ready, class Step, class Why>
void ros_robot::wait(Ready ready, std::string_view what, const std::string& topic_name,
                     Step step_wanted, Why why) {
  auto request_step = [&] {
    if constexpr (std::is_same_v<Step, bool>)
      return step_wanted;
    else
      return step_wanted();
  };
  const auto start = steady::now();
  bool stopped = false;
  for (;;) {
    queue_.callAvailable(ros::WallDuration(0));
    raise_fault();
    if (ready()) return;
    if (!ros::ok()) throw robot_fault(fmt::format("ROS shut down while waiting for {}", what));
    const double waited = seconds_since(start);
    // A command published before the robot's subscription is connected would be lost (and a
    // lock-stepped simulator would wait for it forever): the first one waits for a
    // subscriber, up to ~subscriber_wait seconds (a bag being played has none).
    // Before the first scan nothing is asked for: a lock-stepped simulator's first cycle is
    // on its way (latched), and a command now would skip it.
    if (!step_outstanding_ && scan_seq_ > 0 && request_step() && cycle_settled()) {
      if (cmd_pub_.getNumSubscribers() > 0 || no_cmd_subscriber_ || waited >= subscriber_wait_) {
        if (cmd_pub_.getNumSubscribers() == 0) no_cmd_subscriber_ = true;
        send_command(cmd_v_, cmd_w_);
      }
    }
    const double limit = have_t0_ ? timeout_ : startup_timeout_;
    // A lock-stepped simulator's robot does not move while the program waits (and a stop
    // would be a step): it is not stopped.
    if (!stopped && waited >= stop_after_ && !simulator_present()) {
      stop_robot();
      stopped = true;
      ++stops_;
    }
    if (waited >= limit) {
      stop_robot();
      if (end_on_timeout_ && have_t0_) {
        ended_by_timeout_ = true;
        is_time_up_ = true;
        throw time_up();
      }
      std::string detail;
      if constexpr (!std::is_same_v<Why, std::nullptr_t>)
        detail = why();
      else
        detail = fmt::format("nothing arrived on {}; is the robot's driver (or ces_sim_node) "
                             "running, and the topic remapped to its name?",
                             topic_name);
      throw robot_fault(fmt::format("--robot ros: no {} within {} s: {}; the robot was stopped",
                                    what, limit, detail));
    }
    queue_.callAvailable(ros::WallDuration(0.01));
  }
}

} // namespace ces::ros_backend
