// ros_robot (ros_robot.hpp): the ces::robot calls (sonar, odometry, image, velocity, horn,
// button, truths) and the waiting for the cycle a call reads.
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
