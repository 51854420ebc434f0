// ros_robot (ros_robot.hpp): construction, the ROS set-up, the ces::robot calls and the waiting.
#include "ros_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <unistd.h>

namespace ces::ros_backend {

double seconds_since(steady::time_point t) {
  return std::chrono::duration<double>(steady::now() - t).count();
}

ros::Time earlier(const ros::Time& t, double seconds) {
  return t.toSec() > seconds ? t - ros::Duration(seconds) : ros::Time(0, 0);
}

namespace {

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

// The simulator's wraps (runtime/src/sim/simulator_state.hpp), so that the errors are the ones
// of a run in one process bit for bit.
double sim_wrap_pi(double a) { // (-pi, pi]
  a = std::fmod(a, 2 * rosconv::pi);
  if (a <= -rosconv::pi) a += 2 * rosconv::pi;
  if (a > rosconv::pi) a -= 2 * rosconv::pi;
  return a;
}
double sim_wrap_half(double a) { // (-pi/2, pi/2]
  a = std::fmod(a, rosconv::pi);
  if (a <= -rosconv::pi / 2) a += rosconv::pi;
  if (a > rosconv::pi / 2) a -= rosconv::pi;
  return a;
}

} // namespace

ros_robot::ros_robot(const ros_robot_options& o) : opt_(o) {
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

ros_robot::~ros_robot() {
  try {
    if (!finished_) finish();
  } catch (...) {
  }
}

void ros_robot::get_sonar(std::span<double, sonar_count> ranges_cm) {
  check_time();
  if (!connections_awaited_) await_publisher_connections();
  queue_.callAvailable(ros::WallDuration(0));
  if (stamp_matched()) {
    // With a simulator behind the topics, also its report of the scan to be delivered (its
    // exact readings; deliver_scan).
    auto ready = [&] {
      if (scan_queue_.empty() || !(scan_due_.isZero() || scan_queue_.back().stamp >= scan_due_))
        return false;
      if (!simulator_present()) return true;
      return exact_at(scan_queue_[every_scan_ ? 0 : scan_at_program_time()].stamp) != nullptr;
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

odometry_reading ros_robot::odometry_of_delivered_scan() {
  wait([&] { return odom_seq_ > 0 && in_cycle(odom_stamp_); }, "odometry", topic(odom_sub_), false,
       [&] { return no_reading_or_stale("odometry", odom_seq_, odom_stamp_, topic(odom_sub_)); });
  const ros::Time until = cycle_ref() + ros::Duration(sync_tolerance_);
  odometry_reading r;
  unread_rot_ = unread_trans_ = 0;
  while (!odom_queue_.empty() && odom_queue_.front().stamp <= until) {
    // The simulator's reading itself when its report gives it (the pose's round trip through
    // ROS rounds it). One cycle's reading is then the one-process reading bit for bit; a sum
    // of several moving cycles' may differ from the simulator's in the last bit (it sums in
    // metres).
    const exact_instant* x = exact_at(odom_queue_.front().stamp);
    if (x && x->odom) {
      r.rotation += x->odom->first;
      r.transl += x->odom->second;
    } else {
      r.rotation += odom_queue_.front().rotation;
      r.transl += odom_queue_.front().transl * 100;
    }
    odom_queue_.pop_front();
  }
  line_odom_rot_ += r.rotation;
  line_odom_trans_ += r.transl;
  return r;
}

odometry_reading ros_robot::get_odometry() {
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

void ros_robot::image_of_delivered_scan(std::span<double, image_pixels> pixels) {
  wait([&] { return image_seq_ > 0 && in_cycle(image_stamp_); }, "camera image", topic(image_sub_),
       false,
       [&] { return no_reading_or_stale("image", image_seq_, image_stamp_, topic(image_sub_)); });
  flush_gesture();
  const ros::Time until = cycle_ref() + ros::Duration(sync_tolerance_);
  while (image_queue_.size() > 1 && image_queue_[1].stamp <= until) image_queue_.pop_front();
  image_read_ = image_seq_;
  image_read_stamp_ = image_queue_.front().stamp;
  std::copy(image_queue_.front().pixels.begin(), image_queue_.front().pixels.end(), pixels.begin());
}

void ros_robot::get_image(std::span<double, image_pixels> pixels) {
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
  flush_gesture();
  image_read_ = image_seq_;
  image_read_stamp_ = image_stamp_;
  std::copy(image_.begin(), image_.end(), pixels.begin());
}

void ros_robot::set_velocity(double trans_cm_s, double rot_rad_s) {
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

void ros_robot::horn() {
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

bool ros_robot::cycle_settled() const {
  if (reports_.empty() && report_sub_.getNumPublishers() == 0) return true;
  for (auto it = reports_.rbegin(); it != reports_.rend(); ++it)
    if (it->stamp.toNSec() ==
        scan_stamp_.toNSec()) { // (TimeBase::operator== is ambiguous under C++20)
      const nlohmann::json& r = it->report;
      return !r.contains("button_presses") || !r["button_presses"].is_number() ||
             presses_ >= r["button_presses"].get<long>();
    }
  return false;
}

long ros_robot::simulator_horns() const {
  if (reports_.empty()) return -1;
  const nlohmann::json& r = reports_.back().report;
  return r.contains("horns") && r["horns"].is_number() ? r["horns"].get<long>() : -1;
}

bool ros_robot::get_button() {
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

double ros_robot::target(target_channel c) {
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

robot_constants ros_robot::constants() const {
  if (!constants_read_) const_cast<ros_robot*>(this)->read_constants();
  if (!constants_ok_)
    throw error(fmt::format("--robot ros: the robot's constants are ROS parameters in metres "
                            "(m/s, rad/s) and {} {} not set (ces_sim_node sets them; for a "
                            "real robot `rosparam set`, docs/ros.md)",
                            missing_constants_, missing_count_ == 1 ? "is" : "are"));
  return constants_;
}

void ros_robot::note_target(std::string_view name, target_channel, double value) {
  if (trace_) line_targets_[std::string(name)] = value;
}

void ros_robot::note_estimate(target_channel c, double estimate, double truth) {
  if (!std::isfinite(truth) || !std::isfinite(estimate)) return;
  switch (c) {
  case target_channel::x: {
    const double e = (estimate - truth) / 100;
    sq_x_ += e * e, ++n_x_;
    note_position_error(0, e);
    break;
  }
  case target_channel::y: {
    const double e = (estimate - truth) / 100;
    sq_y_ += e * e, ++n_y_;
    note_position_error(1, e);
    break;
  }
  case target_channel::theta: {
    const double e = sim_wrap_pi(estimate - truth);
    sq_theta_ += e * e, ++n_theta_;
    break;
  }
  case target_channel::alpha: {
    const double e = sim_wrap_half(estimate - truth);
    sq_alpha_ += e * e, ++n_alpha_;
    break;
  }
  case target_channel::gesture_left:
  case target_channel::gesture_right:
  case target_channel::gesture: {
    // As the simulator scores them: per image, wrong when any gesture estimate of it is on the
    // wrong side; an image with a person in view is a test example, one without a blank one.
    const bool wrong = c == target_channel::gesture ? std::lround(estimate) != std::lround(truth)
                                                    : (estimate > 0.5) != (truth > 0.5);
    const std::optional<stamped_label> l = current_label();
    if (!l) break;
    gacc_.any = true;
    gacc_.wrong = gacc_.wrong || wrong;
    gacc_.person = l->person >= 0 ? l->person == 1 : (l->left || l->right);
    break;
  }
  }
  if (trace_) line_estimates_[channel_key(c)] = {estimate, truth};
}

void ros_robot::note_position_error(int axis, double e) {
  // The cycle and the time of the program's instant: the simulator's own figures when it
  // reports them, else the delivered scan's.
  const exact_instant* x = exact_at(program_time_);
  const long cycle = x && x->scans >= 0 ? x->scans : scans_read_;
  const double now = x ? x->sim_seconds : (program_time_ - t0_).toSec();
  if (position_scan_ != cycle) {
    position_scan_ = cycle;
    position_have_[0] = position_have_[1] = false;
  }
  position_error_[axis] = e;
  position_have_[axis] = true;
  if (position_have_[0] && position_have_[1] && now > 10.0)
    position_error_max_m_ =
        std::max(position_error_max_m_, std::hypot(position_error_[0], position_error_[1]));
}

void ros_robot::flush_gesture() {
  if (!gacc_.any) return;
  if (gacc_.person) {
    ++gesture_examples_;
    gesture_errors_ += gacc_.wrong;
  } else {
    ++gesture_blank_examples_;
    gesture_blank_errors_ += gacc_.wrong;
  }
  gacc_ = {};
}

void ros_robot::note_trace_values(std::string_view name, std::span<const double> values) {
  if (trace_) line_values_[std::string(name)].assign(values.begin(), values.end());
}

void ros_robot::finish() {
  if (finished_) return;
  finished_ = true;
  flush_gesture();
  const double wall = seconds_since(wall_start_);
  if (ros::ok()) {
    stop_robot();
    // The simulator's report of the instant the run ended at, when a simulator sends one.
    const auto start = steady::now();
    if (report_sub_.getNumPublishers() > 0 || !reports_.empty())
      while (!matching_report(true) && seconds_since(start) < 2.0 && ros::ok())
        queue_.callAvailable(ros::WallDuration(0.01));
  }
  close_trace();
  if (!opt_.report_path.empty()) write(opt_.report_path, report_text(wall));
}

void ros_robot::init_ros(const ros_robot_options& o) {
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

void ros_robot::wait_for_master(double seconds) {
  const auto start = steady::now();
  while (!ros::master::check()) {
    if (seconds_since(start) >= seconds)
      throw robot_fault(fmt::format(
          "--robot ros: no ROS master at {} (ROS_MASTER_URI) after {} s; start one (roscore, "
          "or rosmaster --core) or point ROS_MASTER_URI at the robot's master",
          ros::master::getURI(), seconds));
    ::usleep(100000);
  }
}

// Before the first cycle, every subscription whose topic has a publisher on the master is
// connected to it, up to ~subscriber_wait wall seconds: a message published before its
// connection is made is lost (test mode does not wait for truths it may never get), so without
// this a lock-stepped run's first cycle could go without its ground truth one time and with it
// the next. The simulator's topics are latched, so the first cycle's messages still arrive.
void ros_robot::await_publisher_connections() {
  connections_awaited_ = true;
  ros::master::V_TopicInfo advertised;
  if (!ros::master::getTopics(advertised)) return;
  std::vector<const ros::Subscriber*> wanted;
  for (const ros::Subscriber* s :
       {&sonar_sub_, &odom_sub_, &image_sub_, &button_sub_, &truth_sub_, &label_sub_, &report_sub_})
    if (std::any_of(advertised.begin(), advertised.end(),
                    [&](const ros::master::TopicInfo& t) { return t.name == s->getTopic(); }))
      wanted.push_back(s);
  const auto start = steady::now();
  while (ros::ok() && seconds_since(start) < subscriber_wait_ &&
         std::any_of(wanted.begin(), wanted.end(),
                     [](const ros::Subscriber* s) { return s->getNumPublishers() == 0; }))
    queue_.callAvailable(ros::WallDuration(0.01));
}

void ros_robot::read_constants() {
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

ros::Time ros_robot::cycle_ref() const {
  return stamp_matched() && scans_read_ > 0 ? now_stamp_ : scan_stamp_;
}

std::size_t ros_robot::scan_at_program_time() const {
  std::size_t pick = 0;
  for (std::size_t i = 0; i < scan_queue_.size(); ++i)
    if (scan_queue_[i].stamp <= program_time_) pick = i;
  return pick;
}

bool ros_robot::in_cycle(const ros::Time& stamp) const {
  if (scan_seq_ == 0) return true;
  return (stamp - cycle_ref()).toSec() >= -sync_tolerance_;
}

std::string ros_robot::no_reading_or_stale(const char* what, long seq, const ros::Time& stamp,
                                           const std::string& topic_name) const {
  if (seq == 0)
    return fmt::format("nothing arrived on {}; is the robot's driver (or ces_sim_node) "
                       "running, and the topic remapped to its name?",
                       topic_name);
  if (!in_cycle(stamp)) return stale_message(what, stamp);
  return fmt::format("no new message on {}", topic_name);
}

std::string ros_robot::stale_message(const char* what, const ros::Time& stamp) const {
  return fmt::format("the newest {} is stamped {:.3f} s before the newest scan (more than "
                     "~sync_tolerance = {} s: a stale sensor)",
                     what, (cycle_ref() - stamp).toSec(), sync_tolerance_);
}

void ros_robot::send_command(double v, double w) {
  rosmsg::Twist t;
  t.linear.x = v;
  t.angular.z = w;
  cmd_pub_.publish(t);
  step_outstanding_ = true;
  ++commands_sent_;
}

void ros_robot::stop_robot() {
  if (ros::ok()) send_command(0, 0);
}

void ros_robot::raise_fault() {
  if (fault_.empty()) return;
  stop_robot();
  throw robot_fault(fmt::format("--robot ros: {}; the robot was stopped", fault_));
}

} // namespace ces::ros_backend

extern "C" ces::robot* ces_ros_create_robot(int abi, const ces::ros_robot_options* options) {
  if (abi != ces::ros_plugin_abi)
    throw ces::error(fmt::format("libces_ros.so speaks version {} of the runtime's interface, the "
                                 "program version {}: rebuild them together",
                                 ces::ros_plugin_abi, abi));
  if (!options) throw ces::error("ces_ros_create_robot: no options");
  return new ces::ros_backend::ros_robot(*options);
}
