// ros_robot (ros_robot.hpp): the subscriptions' callbacks and the lookups of truths and labels.
#include "ros_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace ces::ros_backend {

void ros_robot::fault(std::string message) {
  if (fault_.empty()) fault_ = std::move(message);
}

void ros_robot::note_first_reading(const ros::Time& stamp) {
  if (!have_t0_) {
    t0_ = stamp;
    have_t0_ = true;
  }
}

void ros_robot::on_scan(const rosmsg::ptr<rosmsg::LaserScan>& m) {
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

void ros_robot::on_odom(const rosmsg::ptr<rosmsg::Odometry>& m) {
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

void ros_robot::on_image(const rosmsg::ptr<rosmsg::Image>& m) {
  try {
    rosconv::image_to_grey(m->width, m->height, m->encoding, m->step, m->is_bigendian != 0, m->data,
                           image_, image_sub_.getTopic());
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

void ros_robot::on_button(const rosmsg::ptr<rosmsg::Empty>&) {
  ++presses_pending_;
  ++presses_;
}

void ros_robot::on_truth(const rosmsg::ptr<rosmsg::Odometry>& m) {
  const auto& q = m->pose.pose.orientation;
  truths_.push_back(
      {m->header.stamp,
       {m->pose.pose.position.x, m->pose.pose.position.y, rosconv::yaw_of(q.x, q.y, q.z, q.w)}});
  if (truths_.size() > (every_scan_ ? 100000u : 64u)) truths_.pop_front();
}

void ros_robot::on_label(const rosmsg::ptr<rosmsg::Joy>& m) {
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

void ros_robot::on_report(const rosmsg::ptr<rosmsg::String>& m) {
  nlohmann::json j = nlohmann::json::parse(m->data.begin(), m->data.end(), nullptr, false);
  if (j.is_discarded() || !j.contains("stamp_sec") || !j.contains("report")) return;
  if (j.contains("press_stamps") && j["press_stamps"].is_array()) {
    press_stamps_.clear();
    for (const auto& p : j["press_stamps"])
      press_stamps_.push_back(
          {ros::Time(p.at(0).get<std::uint32_t>(), p.at(1).get<std::uint32_t>()),
           p.size() > 2 && p.at(2).get<bool>()});
  }
  const ros::Time stamp(j["stamp_sec"].get<std::uint32_t>(), j["stamp_nsec"].get<std::uint32_t>());
  exact_instant& x = exact_[stamp];
  const nlohmann::json& rep = j["report"];
  if (rep.contains("scans") && rep["scans"].is_number()) x.scans = rep["scans"].get<long>();
  if (rep.contains("sim_seconds") && rep["sim_seconds"].is_number())
    x.sim_seconds = rep["sim_seconds"].get<double>();
  if (j.contains("exact") && j["exact"].is_object()) {
    const nlohmann::json& e = j["exact"];
    if (e.contains("sonar_cm") && e["sonar_cm"].is_array() && e["sonar_cm"].size() == sonar_count) {
      std::array<double, sonar_count> cm{};
      for (std::size_t k = 0; k < sonar_count; ++k) cm[k] = e["sonar_cm"][k].get<double>();
      x.sonar_cm = cm;
    }
    if (e.contains("odom") && e["odom"].is_array() && e["odom"].size() == 2)
      x.odom = {e["odom"][0].get<double>(), e["odom"][1].get<double>()};
    if (e.contains("truth") && e["truth"].is_array() && e["truth"].size() == 3)
      x.truth = rosconv::planar_pose{e["truth"][0].get<double>(), e["truth"][1].get<double>(),
                                     e["truth"][2].get<double>()};
  }
  reports_.push_back({stamp, std::move(j["report"])});
  // Enough for the cycles of a button wait (a person presses 2-8 s after a honk): the report
  // of the instant the run ends at is among them (matching_report).
  if (reports_.size() > 64) reports_.pop_front();
}

std::optional<rosconv::planar_pose> ros_robot::truth_now() {
  queue_.callAvailable(ros::WallDuration(0));
  if (!opt_.training && truths_.empty() && truth_sub_.getNumPublishers() == 0) return std::nullopt;
  if (simulator_present() && scans_read_ > 0) {
    // The truth of the program's instant (the delivered scan's, or a button press's after it),
    // as in one process, where GETTARGET reads the pose at the current tick; the simulator
    // sends both with that stamp, the exact one in its report.
    auto ready = [&] {
      const exact_instant* x = exact_at(program_time_);
      return x && x->truth &&
             std::any_of(truths_.begin(), truths_.end(), [&](const stamped_pose& p) {
               return p.stamp.toNSec() == program_time_.toNSec();
             });
    };
    wait(ready, "ground-truth pose", topic(truth_sub_), false, [&] {
      return fmt::format("no ground truth and simulator's report stamped {:.3f} (the program's "
                         "time) arrived on {} and {}",
                         program_time_.toSec(), topic(truth_sub_), topic(report_sub_));
    });
    return *exact_at(program_time_)->truth;
  }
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

std::optional<stamped_label> ros_robot::current_label() const {
  if (labels_.empty()) return std::nullopt;
  const ros::Time ref = image_read_ ? image_read_stamp_ : scan_stamp_;
  for (auto it = labels_.rbegin(); it != labels_.rend(); ++it)
    if (it->stamp <= ref + ros::Duration(sync_tolerance_)) return *it;
  return labels_.front();
}

std::optional<stamped_label> ros_robot::label_now() {
  queue_.callAvailable(ros::WallDuration(0));
  if (!opt_.training && labels_.empty() && label_sub_.getNumPublishers() == 0) return std::nullopt;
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

} // namespace ces::ros_backend
