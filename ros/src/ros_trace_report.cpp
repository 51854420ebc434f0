// ros_robot (ros_robot.hpp): the delivered scan, what the program records against the truth
// (targets, estimates, trace values), the trace file and the report.
#include "ros_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unistd.h>

namespace ces::ros_backend {

namespace {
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
  if (trace_) line_estimates_[std::string(channel_name(c))] = {estimate, truth};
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

void ros_robot::deliver_scan(std::optional<std::size_t> index) {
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
  if (const exact_instant* x = exact_at(stamp); x && x->sonar_cm) {
    // The simulator's doubles, which the LaserScan carries as float32 metres: they must agree
    // to float32's precision, or the two are not of the same scan.
    for (std::size_t k = 0; k < sonar_count; ++k)
      if (!(std::fabs((*x->sonar_cm)[k] - scan_cm_[k]) <= 1e-6 * std::max(1.0, scan_cm_[k])))
        throw robot_fault(fmt::format(
            "--robot ros: the simulator's report stamped {:.3f} gives sonar {} as {} cm, its scan "
            "on {} as {} cm",
            stamp.toSec(), k, (*x->sonar_cm)[k], topic(sonar_sub_), scan_cm_[k]));
    scan_cm_ = *x->sonar_cm;
  }
  exact_.erase(exact_.begin(), exact_.lower_bound(earlier(stamp, 30.0)));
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

ros::Time ros_robot::end_instant() const {
  if (is_time_up_ && !ended_by_timeout_ && opt_.time_limit > 0 && have_t0_)
    return t0_ + ros::Duration(opt_.time_limit);
  return program_time_;
}

const nlohmann::json* ros_robot::matching_report(bool exact) {
  queue_.callAvailable(ros::WallDuration(0));
  if (scans_read_ == 0) return nullptr;
  // Stamps are the simulator's times through ros::Time's nanoseconds: within 1 us is the same
  // instant.
  const ros::Time end = end_instant() + ros::Duration(1e-6);
  // A report after the instant says that none of it is still on its way (one topic, in order).
  const bool later = !reports_.empty() && reports_.back().stamp > end;
  for (auto it = reports_.rbegin(); it != reports_.rend(); ++it)
    if (it->stamp <= end) {
      if (exact && !later && (end - it->stamp).toSec() > 2e-6) return nullptr;
      return &it->report;
    }
  return nullptr;
}

// The trace's temporary is created at the start (an unwritable path fails before the run) and
// put in place when the run ends (the runtime's atomic-write helper).
void ros_robot::open_trace() {
  trace_ = std::make_unique<detail::atomic_file>(
      opt_.trace_path, fmt::format("cannot write the trace file '{}'", opt_.trace_path),
      "trace file");
}

void ros_robot::close_line() {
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
    if (it->stamp.toNSec() ==
        now_stamp_.toNSec()) { // (TimeBase::operator== is ambiguous under C++20)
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
  trace_->sink().buffer() += j.dump() + "\n";
  trace_->sink().maybe_flush();
  line_targets_.clear();
  line_estimates_.clear();
  line_values_.clear();
  line_odom_rot_ = line_odom_trans_ = 0;
  line_open_ = false;
}

void ros_robot::close_trace() {
  if (!trace_) return;
  close_line();
  // Once closed the run has no trace, also when putting it in place fails.
  const std::unique_ptr<detail::atomic_file> file = std::move(trace_);
  file->commit();
}

std::string ros_robot::report_text(double wall) {
  nlohmann::json r;
  const nlohmann::json* sim = matching_report();
  if (sim) {
    r = *sim;
  } else {
    // A robot without a simulator behind it: what happened in the world is not known here.
    for (const char* k :
         {"deliveries_requested", "deliveries_completed", "wrong_location", "collisions",
          "position_rmse_m", "position_error_max_m", "delivery_error_max_m", "orientation_rmse_rad",
          "gesture_test_examples", "gesture_error_rate", "distance_m", "people_entered"})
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
  if (sim)
    r["position_error_max_m"] = position_error_max_m_ >= 0 ? nlohmann::json(position_error_max_m_)
                                                           : nlohmann::json(nullptr);
  // The gestures' figures: the backend's own (the simulator never sees the estimates); on a
  // real robot only when labels came with the images.
  if (sim || gesture_examples_ + gesture_blank_examples_ > 0) {
    r["gesture_test_examples"] = gesture_examples_;
    r["gesture_error_rate"] =
        gesture_examples_ > 0 ? nlohmann::json(double(gesture_errors_) / double(gesture_examples_))
                              : nlohmann::json(nullptr);
    r["gesture_errors"] = gesture_errors_;
    r["gesture_blank_examples"] = gesture_blank_examples_;
    r["gesture_blank_errors"] = gesture_blank_errors_;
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

void ros_robot::write(const std::string& path, const std::string& text) {
  if (opt_.write_file) opt_.write_file(path, text);
}

} // namespace ces::ros_backend
