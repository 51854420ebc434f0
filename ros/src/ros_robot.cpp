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
#include "convert.hpp"

#include <ces/error.hpp>
#include <ces/robot.hpp>
#include <ces/ros.hpp>

#include "messages.hpp"

#include <ros/callback_queue.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <unistd.h>

namespace ces {
namespace {

using steady = std::chrono::steady_clock;

double seconds_since(steady::time_point t) {
  return std::chrono::duration<double>(steady::now() - t).count();
}

// "_name:=value" arguments, the private parameters given on the command line.
std::map<std::string, std::string> private_args(const std::vector<std::string>& args) {
  std::map<std::string, std::string> m;
  for (const std::string& a : args) {
    const auto p = a.find(":=");
    if (p == std::string::npos)
      throw error(fmt::format("--ros-arg '{}': expected FROM:=TO or _parameter:=value", a));
    if (a.size() > 1 && a[0] == '_' && a[1] != '_') m[a.substr(1, p - 1)] = a.substr(p + 2);
  }
  return m;
}

double parse_seconds(const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= 0) || !std::isfinite(v))
    throw error(fmt::format("--ros-arg _{}:={}: not a number of seconds >= 0", name, text));
  return v;
}

// The trace's names of the channels (the runtime's channel_name, which this library does not link).
std::string channel_key(target_channel c) {
  switch (c) {
  case target_channel::x:
    return "x";
  case target_channel::y:
    return "y";
  case target_channel::theta:
    return "theta";
  case target_channel::alpha:
    return "alpha";
  case target_channel::gesture_left:
    return "gesture_left";
  case target_channel::gesture_right:
    return "gesture_right";
  case target_channel::gesture:
    return "gesture";
  }
  return "?";
}

// t - seconds, but not before ROS time 0 (ros::Time cannot hold a negative time).
ros::Time earlier(const ros::Time& t, double seconds) {
  return t.toSec() > seconds ? t - ros::Duration(seconds) : ros::Time(0, 0);
}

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
  explicit ros_robot(const ros_robot_options& o) : opt_(o) {
    const auto args = private_args(o.ros_args);
    auto arg = [&](const char* name) -> std::optional<std::string> {
      if (auto it = args.find(name); it != args.end()) return it->second;
      return std::nullopt;
    };
    init_ros(o);
    const double master_wait = arg("timeout") ? parse_seconds("timeout", *arg("timeout")) : 10.0;
    wait_for_master(master_wait);

    nh_ = std::make_unique<ros::NodeHandle>();
    pnh_ = std::make_unique<ros::NodeHandle>("~");
    nh_->setCallbackQueue(&queue_);
    pnh_->setCallbackQueue(&queue_);
    auto num = [&](const char* name, double def) {
      if (auto a = arg(name)) return parse_seconds(name, *a);
      double v = def;
      pnh_->param(name, v, def);
      if (!(v >= 0) || !std::isfinite(v))
        throw error(fmt::format("ROS parameter ~{} = {}: not a number >= 0", name, v));
      return v;
    };
    timeout_ = num("timeout", 10.0);
    startup_timeout_ = num("startup_timeout", 30.0);
    stop_after_ = num("stop_after", 1.0);
    sync_tolerance_ = num("sync_tolerance", 0.25);
    odom_jump_m_ = num("odom_jump_m", 0.5);
    odom_jump_rad_ = num("odom_jump_rad", 1.0);
    button_tick_ = num("button_tick", 0.05);
    subscriber_wait_ = num("subscriber_wait", 2.0);
    if (auto a = arg("every_scan"))
      every_scan_ = *a == "true" || *a == "1";
    else
      pnh_->param("every_scan", every_scan_, false);
    std::string on_timeout = "error";
    if (auto a = arg("on_timeout"))
      on_timeout = *a;
    else
      pnh_->param<std::string>("on_timeout", on_timeout, "error");
    if (on_timeout != "error" && on_timeout != "end")
      throw error(fmt::format("ROS parameter ~on_timeout = '{}': 'error' or 'end'", on_timeout));
    end_on_timeout_ = on_timeout == "end";

    const auto hints = ros::TransportHints().tcpNoDelay();
    // Reading every scan (a bag), nothing may be dropped before the program has read it.
    const std::uint32_t q = every_scan_ ? 100000 : 0;
    cmd_pub_ = nh_->advertise<rosmsg::Twist>("cmd_vel", 10);
    horn_pub_ = nh_->advertise<rosmsg::Empty>("horn", 10);
    sonar_sub_ = nh_->subscribe("sonar", q ? q : 10, &ros_robot::on_scan, this, hints);
    odom_sub_ = nh_->subscribe("odom", q ? q : 200, &ros_robot::on_odom, this, hints);
    image_sub_ = nh_->subscribe("image", q ? q : 2, &ros_robot::on_image, this, hints);
    button_sub_ = nh_->subscribe("button", 20, &ros_robot::on_button, this, hints);
    truth_sub_ =
        nh_->subscribe("base_pose_ground_truth", q ? q : 20, &ros_robot::on_truth, this, hints);
    label_sub_ = nh_->subscribe("gesture_label", q ? q : 20, &ros_robot::on_label, this, hints);
    report_sub_ = nh_->subscribe("sim_report", 8, &ros_robot::on_report, this, hints);
    if (!opt_.trace_path.empty()) open_trace();
  }

  ~ros_robot() override {
    try {
      if (!finished_) finish();
    } catch (...) {
    }
  }

  // ---- ces::robot ----
  void get_sonar(std::span<double, sonar_count> ranges_cm) override {
    check_time();
    queue_.callAvailable(ros::WallDuration(0));
    if (stamp_matched()) {
      auto ready = [&] {
        return !scan_queue_.empty() &&
               (scan_due_.isZero() || scan_queue_.back().stamp >= scan_due_);
      };
      if (!ready()) wait(ready, "sonar scan", topic(sonar_sub_), true);
      scan_due_ = ros::Time();
      deliver_scan(every_scan_ ? 0 : scan_at_program_time());
    } else {
      if (scan_seq_ == scan_read_)
        wait([&] { return scan_seq_ != scan_read_; }, "sonar scan", topic(sonar_sub_), true);
      deliver_scan(std::nullopt);
    }
    std::copy(scan_cm_.begin(), scan_cm_.end(), ranges_cm.begin());
  }

  // Matched by stamps (a bag, a lock-stepped simulator): the increments stamped up to the
  // delivered scan's cycle (once the cycle's reading has arrived); a second call in the same
  // cycle reads no motion.
  odometry_reading odometry_of_delivered_scan() {
    wait([&] { return odom_seq_ > 0 && in_cycle(odom_stamp_); }, "odometry", topic(odom_sub_),
         false,
         [&] { return no_reading_or_stale("odometry", odom_seq_, odom_stamp_, topic(odom_sub_)); });
    const ros::Time until = cycle_ref() + ros::Duration(sync_tolerance_);
    odometry_reading r;
    unread_rot_ = unread_trans_ = 0;
    while (!odom_queue_.empty() && odom_queue_.front().stamp <= until) {
      r.rotation += odom_queue_.front().rotation;
      r.transl += odom_queue_.front().transl * 100;
      odom_queue_.pop_front();
    }
    line_odom_rot_ += r.rotation;
    line_odom_trans_ += r.transl;
    return r;
  }

  odometry_reading get_odometry() override {
    check_time();
    queue_.callAvailable(ros::WallDuration(0));
    if (stamp_matched()) return odometry_of_delivered_scan();
    // The reading of the newest scan's cycle, unread; when this cycle's has been read, the next
    // cycle's (a step is asked for); when it is still on its way, no step.
    wait([&] { return odom_seq_ != odom_read_ && in_cycle(odom_stamp_); }, "odometry",
         topic(odom_sub_),
         [&] { return odom_seq_ > 0 && odom_seq_ == odom_read_ && in_cycle(odom_stamp_); },
         [&] { return no_reading_or_stale("odometry", odom_seq_, odom_stamp_, topic(odom_sub_)); });
    odom_read_ = odom_seq_;
    odometry_reading r{unread_rot_, unread_trans_ * 100};
    unread_rot_ = unread_trans_ = 0;
    odom_queue_.clear(); // all of it is in this reading
    line_odom_rot_ += r.rotation;
    line_odom_trans_ += r.transl;
    return r;
  }

  // Matched by stamps: the newest image stamped in the delivered scan's cycle or before it.
  void image_of_delivered_scan(std::span<double, image_pixels> pixels) {
    wait([&] { return image_seq_ > 0 && in_cycle(image_stamp_); }, "camera image",
         topic(image_sub_), false,
         [&] { return no_reading_or_stale("image", image_seq_, image_stamp_, topic(image_sub_)); });
    const ros::Time until = cycle_ref() + ros::Duration(sync_tolerance_);
    while (image_queue_.size() > 1 && image_queue_[1].stamp <= until) image_queue_.pop_front();
    image_read_ = image_seq_;
    image_read_stamp_ = image_queue_.front().stamp;
    std::copy(image_queue_.front().pixels.begin(), image_queue_.front().pixels.end(),
              pixels.begin());
  }

  void get_image(std::span<double, image_pixels> pixels) override {
    check_time();
    queue_.callAvailable(ros::WallDuration(0));
    if (stamp_matched()) {
      image_of_delivered_scan(pixels);
      return;
    }
    wait([&] { return image_seq_ != image_read_ && in_cycle(image_stamp_); }, "camera image",
         topic(image_sub_),
         [&] { return image_seq_ > 0 && image_seq_ == image_read_ && in_cycle(image_stamp_); },
         [&] { return no_reading_or_stale("image", image_seq_, image_stamp_, topic(image_sub_)); });
    image_read_ = image_seq_;
    image_read_stamp_ = image_stamp_;
    std::copy(image_.begin(), image_.end(), pixels.begin());
  }

  void set_velocity(double trans_cm_s, double rot_rad_s) override {
    check_time();
    if (!std::isfinite(trans_cm_s) || !std::isfinite(rot_rad_s))
      throw error(fmt::format("SETVEL({}, {}): velocities must be finite", trans_cm_s, rot_rad_s));
    double v = trans_cm_s / 100, w = rot_rad_s;
    if (!constants_read_) read_constants();
    if (constants_ok_) {
      v = std::clamp(v, -constants_.max_trans_vel / 100, constants_.max_trans_vel / 100);
      w = std::clamp(w, -constants_.max_rot_vel, constants_.max_rot_vel);
    }
    cmd_v_ = v;
    cmd_w_ = w;
  }

  void horn() override {
    check_time();
    horn_pub_.publish(rosmsg::Empty());
    ++horns_;
    horn_unanswered_ = true;
    // A simulator behind the topics says when the honk is in (its report counts it), so that
    // the next command cannot overtake it: ROS orders no message on `horn` against `cmd_vel`.
    queue_.callAvailable(ros::WallDuration(0));
    if (report_sub_.getNumPublishers() > 0 || !reports_.empty())
      wait([&] { return simulator_horns() >= horns_; }, "simulator's report of the honk",
           topic(report_sub_), false,
           [&] {
             return fmt::format("the simulator's report on {} counts {} honks of our {}",
                                topic(report_sub_), simulator_horns(), horns_);
           });
  }

  // A simulator behind the topics reports each cycle's button presses: the next command waits
  // until that report and every press it counts have arrived (ROS orders no message on
  // `button` against `sonar`), so the program never sees a press a cycle late.
  bool cycle_settled() const {
    if (reports_.empty() && report_sub_.getNumPublishers() == 0) return true;
    for (auto it = reports_.rbegin(); it != reports_.rend(); ++it)
      if (it->stamp == scan_stamp_) {
        const nlohmann::json& r = it->report;
        return !r.contains("button_presses") || !r["button_presses"].is_number() ||
               presses_ >= r["button_presses"].get<long>();
      }
    return false;
  }

  long simulator_horns() const {
    if (reports_.empty()) return -1;
    const nlohmann::json& r = reports_.back().report;
    return r.contains("horns") && r["horns"].is_number() ? r["horns"].get<long>() : -1;
  }

  bool get_button() override {
    check_time();
    queue_.callAvailable(ros::WallDuration(0));
    if (presses_pending_ == 0 && !(every_scan_ && horn_unanswered_)) {
      const ros::Time until = ros::Time::now() + ros::Duration(button_tick_);
      const long seq = scan_seq_;
      wait([&] { return presses_pending_ > 0 || scan_seq_ != seq || ros::Time::now() >= until; },
           "button press or clock tick", topic(button_sub_), true);
      if (have_t0_ && opt_.time_limit > 0 &&
          (ros::Time::now() - t0_).toSec() > opt_.time_limit + 1e-6) {
        is_time_up_ = true;
        throw time_up();
      }
    }
    if (presses_pending_ == 0) {
      // A bag cannot press the button for a program that was not there when it was recorded:
      // reading every scan (a bag), a honk is answered at the next GETBUTTON.
      if (every_scan_ && horn_unanswered_) {
        horn_unanswered_ = false;
        return true;
      }
      return false;
    }
    --presses_pending_;
    horn_unanswered_ = false;
    ++presses_taken_;
    if (simulator_present()) {
      // The program's time is the press's: the scans after it are the next cycles' (in one
      // process, GETSONAR after the press returns the scan before it when it is unread).
      wait([&] { return static_cast<long>(press_stamps_.size()) >= presses_taken_; },
           "simulator's report of the button press", topic(report_sub_), false);
      const auto& press = press_stamps_[static_cast<std::size_t>(presses_taken_ - 1)];
      program_time_ = press.stamp;
      // A press at a scan's time: that scan (sent right after it) is the one to read next.
      if (press.at_scan) scan_due_ = press.stamp;
      // A lock-stepped simulator stops at a press made before its next scan: the command that
      // asked for the step is answered.
      else
        step_outstanding_ = false;
    }
    return true;
  }

  double target(target_channel c) override {
    check_time();
    if (c == target_channel::gesture_left || c == target_channel::gesture_right ||
        c == target_channel::gesture) {
      const std::optional<stamped_label> l = label_now();
      if (!l) return std::nan("");
      const int g = (l->left ? 1 : 0) + (l->right ? 2 : 0);
      if (c == target_channel::gesture) return g;
      return (c == target_channel::gesture_left ? l->left : l->right) ? 1.0 : 0.0;
    }
    const std::optional<rosconv::planar_pose> p = truth_now();
    if (!p) return std::nan("");
    switch (c) {
    case target_channel::x:
      return p->x * 100;
    case target_channel::y:
      return p->y * 100;
    case target_channel::theta:
      return rosconv::wrap_2pi(p->theta);
    case target_channel::alpha: {
      const double a = std::fmod(rosconv::wrap_2pi(p->theta), rosconv::pi);
      return a >= rosconv::pi ? 0.0 : a;
    }
    default:
      return std::nan("");
    }
  }

  // Read when first asked for (the robot's driver sets them when it starts, maybe after us).
  robot_constants constants() const override {
    if (!constants_read_) const_cast<ros_robot*>(this)->read_constants();
    if (!constants_ok_)
      throw error(fmt::format("--robot ros: the robot's constants are ROS parameters in metres "
                              "(m/s, rad/s) and {} {} not set (ces_sim_node sets them; for a "
                              "real robot `rosparam set`, docs/ros.md)",
                              missing_constants_, missing_count_ == 1 ? "is" : "are"));
    return constants_;
  }

  double time() const override { return have_t0_ ? (now_stamp_ - t0_).toSec() : 0.0; }

  void note_target(std::string_view name, target_channel, double value) override {
    if (trace_) line_targets_[std::string(name)] = value;
  }

  void note_estimate(target_channel c, double estimate, double truth) override {
    if (!std::isfinite(truth) || !std::isfinite(estimate)) return;
    double e = estimate - truth;
    switch (c) {
    case target_channel::x:
      sq_x_ += (e / 100) * (e / 100), ++n_x_;
      break;
    case target_channel::y:
      sq_y_ += (e / 100) * (e / 100), ++n_y_;
      break;
    case target_channel::theta:
      e = rosconv::wrap_pi(e), sq_theta_ += e * e, ++n_theta_;
      break;
    case target_channel::alpha:
      e = std::remainder(e, rosconv::pi), sq_alpha_ += e * e, ++n_alpha_;
      break;
    default:
      break;
    }
    if (trace_) line_estimates_[channel_key(c)] = {estimate, truth};
  }

  void note_trace_values(std::string_view name, std::span<const double> values) override {
    if (trace_) line_values_[std::string(name)].assign(values.begin(), values.end());
  }

  void note_unattributed_train() override { ++unattributed_; }

  void finish() override {
    if (finished_) return;
    finished_ = true;
    const double wall = seconds_since(wall_start_);
    if (ros::ok()) {
      stop_robot();
      // The simulator's report for the last scan the program read, when a simulator sends one.
      const auto start = steady::now();
      if (report_sub_.getNumPublishers() > 0 || !reports_.empty())
        while (!matching_report() && seconds_since(start) < 2.0 && ros::ok())
          queue_.callAvailable(ros::WallDuration(0.01));
    }
    close_trace();
    if (!opt_.report_path.empty()) write(opt_.report_path, report_text(wall));
  }

private:
  // ---- ROS set-up ----
  static void init_ros(const ros_robot_options& o) {
    static bool initialised = false;
    if (initialised) return;
    ros::M_string remap;
    for (const std::string& a : o.ros_args) {
      const auto p = a.find(":=");
      if (p == std::string::npos)
        throw error(fmt::format("--ros-arg '{}': expected FROM:=TO or _parameter:=value", a));
      // Private parameters ("_name:=value") are read by the backend itself: roscpp would set
      // them on the master inside ros::init and wait there forever when there is none.
      if (a.size() > 1 && a[0] == '_' && a[1] != '_') continue;
      remap[a.substr(0, p)] = a.substr(p + 2);
    }
    ros::init(remap, rosconv::ros_node_name(o.node_name), ros::init_options::NoSigintHandler);
    initialised = true;
  }

  static void wait_for_master(double seconds) {
    const auto start = steady::now();
    while (!ros::master::check()) {
      if (seconds_since(start) >= seconds)
        throw robot_fault(fmt::format(
            "--robot ros: no ROS master at {} (ROS_MASTER_URI) after {} s; start one (roscore, "
            "or rosmaster --core) or point ROS_MASTER_URI at the robot's",
            ros::master::getURI(), seconds));
      ::usleep(100000);
    }
  }

  void read_constants() {
    constants_read_ = true;
    missing_constants_.clear();
    missing_count_ = 0;
    struct item {
      const char* name;
      double* field;
      double scale;
    };
    const item items[] = {
        {"robot_constants/home_x", &constants_.xhome, 100},
        {"robot_constants/home_y", &constants_.yhome, 100},
        {"robot_constants/a_x", &constants_.xa, 100},
        {"robot_constants/a_y", &constants_.ya, 100},
        {"robot_constants/b_x", &constants_.xb, 100},
        {"robot_constants/b_y", &constants_.yb, 100},
        {"robot_constants/max_trans_vel", &constants_.max_trans_vel, 100},
        {"robot_constants/max_rot_vel", &constants_.max_rot_vel, 1},
    };
    for (const item& i : items) {
      double v = 0;
      if (nh_->getParam(i.name, v) && std::isfinite(v)) {
        *i.field = v * i.scale;
      } else {
        if (!missing_constants_.empty()) missing_constants_ += ", ";
        missing_constants_ += nh_->resolveName(i.name);
        ++missing_count_;
      }
    }
    constants_ok_ = missing_count_ == 0;
  }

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
            Why why = nullptr) {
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

  // The scan whose cycle the other readings belong to: the newest received, or reading every
  // scan, the one delivered last.
  ros::Time cycle_ref() const {
    return stamp_matched() && scans_read_ > 0 ? now_stamp_ : scan_stamp_;
  }

  // A simulator is behind the topics when it reports (ces_sim_node's sim_report).
  bool simulator_present() const { return !reports_.empty() || report_sub_.getNumPublishers() > 0; }

  // Readings matched to the delivered scan by their stamps, from queues: reading a bag, and
  // lock-stepped with a simulator (so that which messages have arrived does not matter). A live
  // robot: the newest of each.
  bool stamp_matched() const { return every_scan_ || simulator_present(); }

  // Lock-stepped: the newest queued scan stamped at or before the program's time (the scan
  // before a button press the program waited for), else the next one.
  std::size_t scan_at_program_time() const {
    std::size_t pick = 0;
    for (std::size_t i = 0; i < scan_queue_.size(); ++i)
      if (scan_queue_[i].stamp <= program_time_) pick = i;
    return pick;
  }

  bool in_cycle(const ros::Time& stamp) const {
    if (scan_seq_ == 0) return true;
    return (stamp - cycle_ref()).toSec() >= -sync_tolerance_;
  }

  std::string no_reading_or_stale(const char* what, long seq, const ros::Time& stamp,
                                  const std::string& topic_name) const {
    if (seq == 0)
      return fmt::format("nothing arrived on {}; is the robot's driver (or ces_sim_node) "
                         "running, and the topic remapped to its name?",
                         topic_name);
    if (!in_cycle(stamp)) return stale_message(what, stamp);
    return fmt::format("no new message on {}", topic_name);
  }

  std::string stale_message(const char* what, const ros::Time& stamp) const {
    return fmt::format("the newest {} is stamped {:.3f} s before the newest scan (more than "
                       "~sync_tolerance = {} s: a stale sensor)",
                       what, (cycle_ref() - stamp).toSec(), sync_tolerance_);
  }

  void send_command(double v, double w) {
    rosmsg::Twist t;
    t.linear.x = v;
    t.angular.z = w;
    cmd_pub_.publish(t);
    step_outstanding_ = true;
    ++commands_sent_;
  }
  void stop_robot() {
    if (ros::ok()) send_command(0, 0);
  }

  void fault(std::string message) {
    if (fault_.empty()) fault_ = std::move(message);
  }
  void raise_fault() {
    if (fault_.empty()) return;
    stop_robot();
    throw robot_fault(fmt::format("--robot ros: {}; the robot was stopped", fault_));
  }

  void note_first_reading(const ros::Time& stamp) {
    if (!have_t0_) {
      t0_ = stamp;
      have_t0_ = true;
    }
  }

  // ---- callbacks: convert and store; errors wait for the program's thread ----
  void on_scan(const rosmsg::ptr<rosmsg::LaserScan>& m) {
    rosconv::scan_layout l{m->angle_min, m->angle_increment, m->range_min, m->range_max};
    std::array<double, sonar_count> cm{};
    try {
      rosconv::scan_to_sonar(l, m->ranges, cm, sonar_sub_.getTopic());
    } catch (const error& e) {
      fault(e.what());
      return;
    }
    note_first_reading(m->header.stamp);
    pending_scan_cm_ = cm;
    scan_queue_.push_back({m->header.stamp, cm});
    if (scan_queue_.size() > queue_cap()) scan_queue_.pop_front();
    scan_stamp_ = m->header.stamp;
    ++scan_seq_;
    step_outstanding_ = false;
  }

  void on_odom(const rosmsg::ptr<rosmsg::Odometry>& m) {
    const auto& q = m->pose.pose.orientation;
    const rosconv::planar_pose p{m->pose.pose.position.x, m->pose.pose.position.y,
                                 rosconv::yaw_of(q.x, q.y, q.z, q.w)};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) {
      fault(fmt::format("the odometry on {} is not finite ({}, {}, {})", odom_sub_.getTopic(), p.x,
                        p.y, p.theta));
      return;
    }
    note_first_reading(m->header.stamp);
    if (have_odom_) {
      const rosconv::odometry_increment d = rosconv::odometry_between(odom_pose_, p);
      if (std::fabs(d.transl) > odom_jump_m_ || std::fabs(d.rotation) > odom_jump_rad_) {
        // A jump (a reset of the robot's odometry, or a glitch) is no motion: the increment
        // across it is dropped and the new pose is the reference from now on.
        ++odom_jumps_;
        std::fprintf(stderr,
                     "ces ros: the odometry on %s jumped %.3f m / %.3f rad in one message; the "
                     "jump is not counted as motion\n",
                     odom_sub_.getTopic().c_str(), d.transl, d.rotation);
      } else {
        odom_queue_.push_back({m->header.stamp, d.rotation, d.transl});
        if (odom_queue_.size() > queue_cap()) odom_queue_.pop_front();
        unread_rot_ += d.rotation;
        unread_trans_ += d.transl;
      }
    }
    odom_pose_ = p;
    have_odom_ = true;
    odom_stamp_ = m->header.stamp;
    ++odom_seq_;
  }

  void on_image(const rosmsg::ptr<rosmsg::Image>& m) {
    try {
      rosconv::image_to_grey(m->width, m->height, m->encoding, m->step, m->is_bigendian != 0,
                             m->data, image_, image_sub_.getTopic());
    } catch (const error& e) {
      fault(e.what());
      return;
    }
    note_first_reading(m->header.stamp);
    image_queue_.push_back({m->header.stamp, image_});
    if (image_queue_.size() > queue_cap()) image_queue_.pop_front();
    image_stamp_ = m->header.stamp;
    ++image_seq_;
  }

  std::size_t queue_cap() const { return every_scan_ ? 100000 : 1000; }

  void on_button(const rosmsg::ptr<rosmsg::Empty>&) {
    ++presses_pending_;
    ++presses_;
  }

  void on_truth(const rosmsg::ptr<rosmsg::Odometry>& m) {
    const auto& q = m->pose.pose.orientation;
    truths_.push_back(
        {m->header.stamp,
         {m->pose.pose.position.x, m->pose.pose.position.y, rosconv::yaw_of(q.x, q.y, q.z, q.w)}});
    if (truths_.size() > (every_scan_ ? 100000u : 64u)) truths_.pop_front();
  }

  void on_label(const rosmsg::ptr<rosmsg::Joy>& m) {
    if (m->buttons.size() < 2) {
      fault(fmt::format("the gesture label on {} has {} buttons; 2 are needed (0: the arm on the "
                        "image's left raised, 1: the right)",
                        label_sub_.getTopic(), m->buttons.size()));
      return;
    }
    labels_.push_back({m->header.stamp, m->buttons[0] != 0, m->buttons[1] != 0,
                       m->buttons.size() > 2 ? (m->buttons[2] != 0 ? 1 : 0) : -1});
    if (labels_.size() > (every_scan_ ? 100000u : 64u)) labels_.pop_front();
  }

  void on_report(const rosmsg::ptr<rosmsg::String>& m) {
    nlohmann::json j = nlohmann::json::parse(m->data.begin(), m->data.end(), nullptr, false);
    if (j.is_discarded() || !j.contains("stamp_sec") || !j.contains("report")) return;
    if (j.contains("press_stamps") && j["press_stamps"].is_array()) {
      press_stamps_.clear();
      for (const auto& p : j["press_stamps"])
        press_stamps_.push_back(
            {ros::Time(p.at(0).get<std::uint32_t>(), p.at(1).get<std::uint32_t>()),
             p.size() > 2 && p.at(2).get<bool>()});
    }
    reports_.push_back(
        {ros::Time(j["stamp_sec"].get<std::uint32_t>(), j["stamp_nsec"].get<std::uint32_t>()),
         std::move(j["report"])});
    if (reports_.size() > 8) reports_.pop_front();
  }

  // ---- truths ----
  // The ground truth of the newest scan's cycle. In training mode it is waited for; outside
  // training mode too once the robot has published one (a simulator), otherwise there is none.
  std::optional<rosconv::planar_pose> truth_now() {
    queue_.callAvailable(ros::WallDuration(0));
    if (!opt_.training && truths_.empty() && truth_sub_.getNumPublishers() == 0)
      return std::nullopt;
    auto ready = [&] { return !truths_.empty() && in_cycle(truths_.back().stamp); };
    wait(ready, "ground-truth pose (training mode)", topic(truth_sub_), false, [&] {
      return truths_.empty()
                 ? fmt::format("nothing arrived on {} (GETTARGET's teacher: nav_msgs/Odometry in "
                               "the world frame, as Stage's base_pose_ground_truth)",
                               topic(truth_sub_))
                 : stale_message("ground-truth pose", truths_.back().stamp);
    });
    const ros::Time until = cycle_ref() + ros::Duration(sync_tolerance_);
    for (auto it = truths_.rbegin(); it != truths_.rend(); ++it)
      if (it->stamp <= until) return it->pose;
    return truths_.front().pose;
  }

  // The label of the image GETIMAGE returned last (before any: of the newest scan's cycle).
  std::optional<stamped_label> label_now() {
    queue_.callAvailable(ros::WallDuration(0));
    if (!opt_.training && labels_.empty() && label_sub_.getNumPublishers() == 0)
      return std::nullopt;
    const ros::Time ref = image_read_ ? image_read_stamp_ : scan_stamp_;
    const ros::Duration tol(sync_tolerance_);
    wait([&] { return !labels_.empty() && labels_.back().stamp >= earlier(ref, sync_tolerance_); },
         "gesture label (training mode)", topic(label_sub_), false,
         [&] {
           return fmt::format("no sensor_msgs/Joy on {} stamped within {} s of the image's {:.3f}",
                              topic(label_sub_), sync_tolerance_, ref.toSec());
         });
    for (auto it = labels_.rbegin(); it != labels_.rend(); ++it)
      if (it->stamp <= ref + tol) return *it;
    return labels_.front();
  }

  // ---- scans, the trace and the report ----
  // Delivers the queued scan at `index` (and drops the ones before it), or without an index the
  // newest received.
  void deliver_scan(std::optional<std::size_t> index) {
    ros::Time stamp = scan_stamp_;
    if (index) {
      stamp = scan_queue_[*index].stamp;
      pending_scan_cm_ = scan_queue_[*index].cm;
    }
    const double t = (stamp - t0_).toSec();
    if (opt_.time_limit > 0 && t > opt_.time_limit + 1e-6) {
      is_time_up_ = true;
      throw time_up();
    }
    close_line();
    scan_cm_ = pending_scan_cm_;
    scan_read_ = scan_seq_;
    now_stamp_ = stamp;
    program_time_ = stamp;
    if (!index) scan_queue_.clear();
    if (index) {
      scan_queue_.erase(scan_queue_.begin(), scan_queue_.begin() + static_cast<long>(*index) + 1);
      // Truths and labels older than this cycle's are no longer needed.
      const ros::Time keep = earlier(stamp, sync_tolerance_ + 1.0);
      while (truths_.size() > 1 && truths_[1].stamp <= keep) truths_.pop_front();
      while (labels_.size() > 1 && labels_[1].stamp <= keep) labels_.pop_front();
    }
    ++scans_read_;
    line_open_ = true;
  }

  const nlohmann::json* matching_report() {
    queue_.callAvailable(ros::WallDuration(0));
    for (auto it = reports_.rbegin(); it != reports_.rend(); ++it)
      if (scans_read_ > 0 && it->stamp == now_stamp_) return &it->report;
    return nullptr;
  }

  void open_trace() {
    trace_tmp_ = fmt::format("{}.tmp.{}", opt_.trace_path, static_cast<long>(::getpid()));
    trace_ = std::fopen(trace_tmp_.c_str(), "wb");
    if (!trace_) throw error(fmt::format("cannot write the trace file '{}'", trace_tmp_));
  }

  void close_line() {
    if (!trace_ || !line_open_) return;
    nlohmann::json j;
    j["t"] = time();
    j["scan"] = scans_read_ - 1;
    j["stamp"] = now_stamp_.toSec();
    j["sonar"] = scan_cm_;
    j["odom"] = {line_odom_rot_, line_odom_trans_};
    j["cmd"] = {cmd_v_ * 100, cmd_w_};
    bool have_pose = false;
    for (auto it = truths_.rbegin(); it != truths_.rend() && !have_pose; ++it)
      if (it->stamp == now_stamp_) {
        j["pose"] = {it->pose.x * 100, it->pose.y * 100, rosconv::wrap_2pi(it->pose.theta)};
        have_pose = true;
      }
    if (!have_pose) j["pose"] = nullptr;
    // The gesture class of the cycle's image (docs/simulator.md's trace): -1 when the label
    // says nobody is in view, null without a label.
    j["gesture"] = nullptr;
    const ros::Time ref = image_read_stamp_.isZero() ? now_stamp_ : image_read_stamp_;
    for (auto it = labels_.rbegin(); it != labels_.rend(); ++it)
      if (it->stamp <= ref + ros::Duration(sync_tolerance_)) {
        j["gesture"] = it->person == 0 ? -1 : (it->left ? 1 : 0) + (it->right ? 2 : 0);
        break;
      }
    j["targets"] = line_targets_;
    nlohmann::json est = nlohmann::json::object();
    for (const auto& [k, v] : line_estimates_) est[k] = {v.first, v.second};
    j["estimates"] = est;
    j["values"] = line_values_;
    const std::string line = j.dump() + "\n";
    if (std::fwrite(line.data(), 1, line.size(), trace_) != line.size())
      throw error(fmt::format("cannot write the trace file '{}'", trace_tmp_));
    line_targets_.clear();
    line_estimates_.clear();
    line_values_.clear();
    line_odom_rot_ = line_odom_trans_ = 0;
    line_open_ = false;
  }

  void close_trace() {
    if (!trace_) return;
    close_line();
    const bool ok = std::fflush(trace_) == 0 && ::fsync(::fileno(trace_)) == 0;
    std::fclose(trace_);
    trace_ = nullptr;
    if (!ok || std::rename(trace_tmp_.c_str(), opt_.trace_path.c_str()) != 0) {
      std::remove(trace_tmp_.c_str());
      throw error(fmt::format("cannot write the trace file '{}'", opt_.trace_path));
    }
  }

  std::string report_text(double wall) {
    nlohmann::json r;
    const nlohmann::json* sim = matching_report();
    if (sim) {
      r = *sim;
    } else {
      // A robot without a simulator behind it: what happened in the world is not known here.
      for (const char* k : {"deliveries_requested", "deliveries_completed", "wrong_location",
                            "collisions", "position_rmse_m", "position_error_max_m",
                            "delivery_error_max_m", "orientation_rmse_rad", "gesture_test_examples",
                            "gesture_error_rate", "distance_m", "people_entered"})
        r[k] = nullptr;
      r["sim_seconds"] = time();
      r["scans"] = scans_read_;
      r["horns"] = horns_;
      r["button_presses"] = presses_;
      r["unattributed_train_calls"] = unattributed_;
    }
    // The program's estimates reach the backend, not the simulator: their figures are its own.
    auto rmse = [](double sq, long n) -> nlohmann::json {
      if (n == 0) return nullptr;
      return std::sqrt(sq / static_cast<double>(n));
    };
    if (n_x_ > 0 || n_y_ > 0) {
      r["position_rmse_m"] = std::sqrt((n_x_ ? sq_x_ / n_x_ : 0.0) + (n_y_ ? sq_y_ / n_y_ : 0.0));
      r["position_samples"] = std::max(n_x_, n_y_);
    }
    if (n_theta_ > 0 || n_alpha_ > 0) {
      r["theta_rmse_rad"] = rmse(sq_theta_, n_theta_);
      r["alpha_rmse_rad"] = rmse(sq_alpha_, n_alpha_);
      r["orientation_source"] = n_theta_ > 0 ? "theta" : "alpha";
      r["orientation_rmse_rad"] =
          n_theta_ > 0 ? rmse(sq_theta_, n_theta_) : rmse(sq_alpha_, n_alpha_);
    }
    r["unattributed_train_calls"] = unattributed_;
    r["wall_seconds"] = wall;
    const double sim_s = r["sim_seconds"].is_number() ? r["sim_seconds"].get<double>() : time();
    r["real_time_factor"] = wall > 0 ? sim_s / wall : 0.0;
    r["training"] = opt_.training;
    r["time_limit_s"] = opt_.time_limit;
    r["robot"] = "ros";
    r["ros"] = {
        {"node", ros::this_node::getName()},
        {"simulator_report", sim != nullptr},
        {"scans_read", scans_read_},
        {"scans_received", scan_seq_},
        {"every_scan", every_scan_},
        {"commands_sent", commands_sent_},
        {"odometry_jumps", odom_jumps_},
        {"stops_while_waiting", stops_},
        {"ended_by_timeout", ended_by_timeout_},
        {"horns", horns_},
        {"button_presses", presses_},
    };
    return r.dump(2) + "\n";
  }

  void write(const std::string& path, const std::string& text) {
    if (opt_.write_file) opt_.write_file(path, text);
  }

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

  double sq_x_ = 0, sq_y_ = 0, sq_theta_ = 0, sq_alpha_ = 0;
  long n_x_ = 0, n_y_ = 0, n_theta_ = 0, n_alpha_ = 0;

  std::FILE* trace_ = nullptr;
  std::string trace_tmp_;
  bool line_open_ = false;
  std::map<std::string, double> line_targets_;
  std::map<std::string, std::pair<double, double>> line_estimates_;
  std::map<std::string, std::vector<double>> line_values_;
  double line_odom_rot_ = 0, line_odom_trans_ = 0; // rad, cm
};

} // namespace
} // namespace ces

extern "C" ces::robot* ces_ros_create_robot(int abi, const ces::ros_robot_options* options) {
  if (abi != ces::ros_plugin_abi)
    throw ces::error(fmt::format("libces_ros.so speaks version {} of the runtime's interface, the "
                                 "program version {}: rebuild them together",
                                 ces::ros_plugin_abi, abi));
  if (!options) throw ces::error("ces_ros_create_robot: no options");
  return new ces::ros_robot(*options);
}
