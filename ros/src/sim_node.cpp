// ces_sim_node: the 24-sonar corridor simulator (ces::simulator, docs/simulator.md) as a ROS
// node, in the spirit of Stage's stageros (docs/ros.md lists its topics and parameters).
//
// The node drives the simulator exactly as a program in the same process would: once per cycle
// it reads the scan, the odometry and the camera (get_sonar, get_odometry, get_image) and
// publishes them with the ground truth, the gesture label, the simulator's report and /clock,
// all stamped with the scan's time. Lock-stepped (~lockstep, the default), it then waits for
// one `cmd_vel` message, applies it and runs the simulator to the next scan; the ROS backend
// sends exactly one command whenever the program waits for a reading it does not have, so the
// simulator sees the same calls in the same order as in one process. Free-running, it steps at
// ~rate times real time with the newest command (recording a guided run with rosbag record).
//
// Over ~400 lines: one class, the node's, whose members share its publishers, subscribers and
// step state; apart, they would need a header for a single user.
#include "convert.hpp"

#include <ces/error.hpp>
#include <ces/robot.hpp>
#include <ces/sim.hpp>

#include "messages.hpp"

#include <ros/callback_queue.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace ces;

extern "C" void on_terminate(int) {
  ros::requestShutdown();
}

struct node_params {
  std::string world_path, guide = "off", report, trace;
  int seed = 1, min_subscribers = 0;
  bool lockstep = true, people = true, dispatcher = true;
  double rate = 1.0, time_limit = 0, start_time = 1.0, start_delay = 0;
  double guide_weave = sim_options{}.guide_weave, guide_turn_every = sim_options{}.guide_turn_every;
};

node_params read_params(ros::NodeHandle& p) {
  node_params n;
  p.param<std::string>("world", n.world_path, "");
  if (n.world_path.empty())
    if (const char* w = std::getenv("CES_WORLD"); w && *w) n.world_path = w;
  p.param("seed", n.seed, 1);
  p.param("lockstep", n.lockstep, true);
  p.param("rate", n.rate, 1.0);
  p.param<std::string>("guide", n.guide, "off");
  p.param("guide_weave", n.guide_weave, n.guide_weave);
  p.param("guide_turn_every", n.guide_turn_every, n.guide_turn_every);
  p.param("time", n.time_limit, 0.0);
  p.param<std::string>("report", n.report, "");
  p.param<std::string>("trace", n.trace, "");
  p.param("people", n.people, true);
  p.param("dispatcher", n.dispatcher, true);
  p.param("start_time", n.start_time, 1.0);
  p.param("min_subscribers", n.min_subscribers, 0);
  p.param("start_delay", n.start_delay, 0.0);
  if (n.seed < 0) throw error(fmt::format("~seed = {}: a seed is >= 0", n.seed));
  if (!(n.rate >= 0))
    throw error(
        fmt::format("~rate = {}: a real-time factor >= 0 (0: as fast as possible)", n.rate));
  if (!(n.time_limit >= 0))
    throw error(fmt::format("~time = {}: seconds >= 0 (0: no limit)", n.time_limit));
  if (!(n.start_delay >= 0))
    throw error(fmt::format("~start_delay = {}: wall seconds >= 0", n.start_delay));
  if (!(n.start_time > 0))
    throw error(
        fmt::format("~start_time = {}: ROS time 0 means 'no clock yet'; use > 0", n.start_time));
  if (n.guide != "off" && n.guide != "on" && n.guide != "hold")
    throw error(fmt::format("~guide = '{}': off, on or hold", n.guide));
  return n;
}

// A nav_msgs/Odometry of base_link in `frame_id`: the planar pose (m, rad) and the twist's
// forward (m/s) and turning (rad/s) speeds. The odometry and the ground truth are both sent so.
rosmsg::Odometry odometry_message(const ros::Time& stamp, const char* frame_id,
                                  const rosconv::planar_pose& pose, double forward_m_s,
                                  double turn_rad_s) {
  rosmsg::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = frame_id;
  m.child_frame_id = "base_link";
  m.pose.pose.position.x = pose.x;
  m.pose.pose.position.y = pose.y;
  const rosconv::quaternion q = rosconv::quaternion_of_yaw(pose.theta);
  m.pose.pose.orientation.x = q.x, m.pose.pose.orientation.y = q.y;
  m.pose.pose.orientation.z = q.z, m.pose.pose.orientation.w = q.w;
  m.twist.twist.linear.x = forward_m_s;
  m.twist.twist.angular.z = turn_rad_s;
  return m;
}

class sim_node {
public:
  explicit sim_node(const node_params& p) : p_(p), sim_(make_world(p), make_options(p)) {
    ros::NodeHandle nh;
    // A program started after this node uses the simulator's clock.
    ros::param::set("/use_sim_time", true);
    const robot_constants c = sim_.constants();
    nh.setParam("robot_constants/home_x", c.xhome / 100);
    nh.setParam("robot_constants/home_y", c.yhome / 100);
    nh.setParam("robot_constants/a_x", c.xa / 100);
    nh.setParam("robot_constants/a_y", c.ya / 100);
    nh.setParam("robot_constants/b_x", c.xb / 100);
    nh.setParam("robot_constants/b_y", c.yb / 100);
    nh.setParam("robot_constants/max_trans_vel", c.max_trans_vel / 100);
    nh.setParam("robot_constants/max_rot_vel", c.max_rot_vel);
    // Queues of 1000: free-running, a recorder that falls behind for a while must not lose
    // messages (lock-stepped, at most one cycle is ever queued).
    clock_pub_ = nh.advertise<rosmsg::Clock>("/clock", 1000);
    sonar_pub_ = nh.advertise<rosmsg::LaserScan>("sonar", 1000, true);
    odom_pub_ = nh.advertise<rosmsg::Odometry>("odom", 1000, true);
    image_pub_ = nh.advertise<rosmsg::Image>("image", 1000, true);
    truth_pub_ = nh.advertise<rosmsg::Odometry>("base_pose_ground_truth", 1000, true);
    label_pub_ = nh.advertise<rosmsg::Joy>("gesture_label", 1000, true);
    button_pub_ = nh.advertise<rosmsg::Empty>("button", 20);
    report_pub_ = nh.advertise<rosmsg::String>("sim_report", 1000, true);
    const auto hints = ros::TransportHints().tcpNoDelay();
    cmd_sub_ = nh.subscribe("cmd_vel", 1000, &sim_node::on_cmd, this, hints);
    horn_sub_ = nh.subscribe("horn", 100, &sim_node::on_horn, this, hints);
  }

  int run() {
    const auto wall_start = std::chrono::steady_clock::now();
    try {
      publish_cycle();
      if (!p_.lockstep) wait_for_subscribers();
      while (ros::ok()) {
        rosmsg::Twist cmd = last_cmd_;
        if (p_.lockstep) {
          while (ros::ok() && commands_.empty())
            ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
          if (!ros::ok()) break;
          cmd = commands_.front();
          commands_.pop_front();
        } else {
          if (p_.rate > 0) {
            const double due = sim_.time() / p_.rate;
            const auto at = wall_start + std::chrono::duration<double>(due);
            while (ros::ok() && std::chrono::steady_clock::now() < at)
              ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.005));
          }
          ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0));
          if (!commands_.empty()) cmd = commands_.back();
          commands_.clear();
        }
        last_cmd_ = cmd;
        // A press before the scan ends the step where it happened (lock-stepped): the program
        // takes it at that instant, and its next command applies from there, as in one process.
        if (step(cmd) || !p_.lockstep) publish_cycle();
      }
    } catch (const time_up&) {
      // ~time is used up: the run ends as a program's does, and says so (someone waiting on
      // the node, a recording, cannot tell otherwise).
      sim_.finish();
      std::printf("ces_sim_node: %g simulated seconds (~time) done%s%s; exiting\n", p_.time_limit,
                  p_.report.empty() ? "" : ", report ", p_.report.c_str());
      std::fflush(stdout);
      return 0;
    }
    sim_.finish();
    return 0;
  }

private:
  static world make_world(const node_params& p) {
    return p.world_path.empty() ? default_world() : load_world(p.world_path);
  }
  static sim_options make_options(const node_params& p) {
    sim_options o;
    o.seed = static_cast<std::uint64_t>(p.seed);
    o.time_limit = p.time_limit;
    o.report_path = p.report;
    o.trace_path = p.trace;
    o.world_path = p.world_path;
    o.people = p.people;
    o.dispatcher = p.dispatcher;
    o.progress = sim_options::progress_mode::never;
    o.guide = p.guide == "on"     ? sim_options::guide_mode::on
              : p.guide == "hold" ? sim_options::guide_mode::hold
                                  : sim_options::guide_mode::off;
    o.guide_weave = p.guide_weave;
    o.guide_turn_every = p.guide_turn_every;
    return o;
  }

  void on_cmd(const rosmsg::ptr<rosmsg::Twist>& m) { commands_.push_back(*m); }
  // A honk is applied when it arrives: callbacks run only while the node waits between steps,
  // so at the simulated instant of the program's call, as in one process. The report then sent
  // (with the cycle's stamp) tells the backend the honk is in, before it asks for a step.
  void on_horn(const rosmsg::ptr<rosmsg::Empty>&) {
    sim_.horn();
    awaiting_press_ = true;
    publish_report(stamp_of(sim_.time()));
  }

  // The report of the simulator at `stamp`, with the button presses so far and `exact`: the
  // readings of this instant as the simulator's doubles (sonar in cm, the odometry reading, the
  // true pose), which the standard messages carry only rounded (LaserScan's float32 ranges, a
  // quaternion's yaw), so that the backend hands the program exactly what it gets in-process.
  void publish_report(const ros::Time& stamp, const std::string& exact = {}) {
    rosmsg::String rep;
    std::string presses;
    for (const auto& [t, at_scan] : press_stamps_)
      presses += fmt::format("{}[{}, {}, {}]", presses.empty() ? "" : ", ", t.sec, t.nsec,
                             at_scan ? "true" : "false");
    const std::string text =
        fmt::format("{{\"stamp_sec\": {}, \"stamp_nsec\": {}, \"press_stamps\": [{}], "
                    "\"exact\": {{{}}}, \"report\": {}}}",
                    stamp.sec, stamp.nsec, presses, exact, sim_.report_json());
    rep.data.assign(text.begin(), text.end());
    report_pub_.publish(rep);
  }

  // Free-running, the first step waits until ~min_subscribers subscribers (a recorder) are
  // connected to each topic a recording needs, /clock included (a recorder on the simulator's
  // clock drops what arrives before its first /clock).
  void wait_for_subscribers() {
    auto enough = [&] {
      for (const ros::Publisher* p :
           {&clock_pub_, &sonar_pub_, &odom_pub_, &image_pub_, &truth_pub_, &label_pub_})
        if (static_cast<int>(p->getNumSubscribers()) < p_.min_subscribers) return false;
      return true;
    };
    while (ros::ok() && !enough()) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
      publish_clock(sim_.time());
    }
    // Then ~start_delay wall seconds more: a recorder that has just subscribed may take a while
    // before its callbacks run (rosbag record opens its bag), and it would record the first
    // cycles late, all at one time.
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(p_.start_delay);
    while (ros::ok() && std::chrono::steady_clock::now() < until) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
      publish_clock(sim_.time());
    }
  }

  ros::Time stamp_of(double t) const { return ros::Time(p_.start_time + t); }

  void publish_clock(double t) {
    rosmsg::Clock c;
    c.clock = stamp_of(t);
    clock_pub_.publish(c);
  }

  // The command of one cycle, then simulated time to the next scan. After a honk, time goes
  // tick by tick (GETBUTTON's poll) until the button is pressed, each press published (with
  // its time in the report). Returns false when a press came before the next scan's time.
  bool step(const rosmsg::Twist& cmd) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0));
    if (!std::isfinite(cmd.linear.x) || !std::isfinite(cmd.angular.z)) {
      std::fprintf(stderr,
                   "ces_sim_node: a cmd_vel that is not finite (%g, %g) is read as a stop\n",
                   cmd.linear.x, cmd.angular.z);
      sim_.set_velocity(0, 0);
    } else {
      sim_.set_velocity(cmd.linear.x * 100, cmd.angular.z);
    }
    const double period = sim_.get_world().timing.scan_period;
    const double tick = sim_.get_world().timing.tick;
    const double next = static_cast<double>(cycle_ + 1) * period;
    while (awaiting_press_ && sim_.time() + tick / 2 < next) {
      const bool pressed = sim_.get_button();
      publish_clock(sim_.time());
      if (pressed) {
        // The program's GETTARGET after the press reads the truth of the press's instant (in
        // one process: the pose at the current tick).
        const ros::Time at = stamp_of(sim_.time());
        press_stamps_.push_back({at, sim_.time() + tick / 2 >= next});
        const pose2 truth = sim_.true_pose();
        const vec2 v = sim_.true_velocity();
        truth_pub_.publish(
            odometry_message(at, "world", {truth.x, truth.y, truth.theta}, v.x, v.y));
        publish_report(at, exact_truth(truth));
        button_pub_.publish(rosmsg::Empty());
        awaiting_press_ = false;
        if (sim_.time() + tick / 2 < next) return false;
      }
    }
    return true;
  }

  void publish_cycle() {
    std::array<double, sonar_count> scan{};
    sim_.get_sonar(scan);
    const odometry_reading o = sim_.get_odometry();
    std::array<double, image_pixels> px{};
    sim_.get_image(px);
    const double t = sim_.time();
    cycle_ = std::llround(t / sim_.get_world().timing.scan_period);
    const ros::Time stamp = stamp_of(t);
    publish_clock(t);

    odom_pose_ = rosconv::integrate_odometry(odom_pose_, o.rotation, o.transl / 100);
    const double period = sim_.get_world().timing.scan_period;
    odom_pub_.publish(
        odometry_message(stamp, "odom", odom_pose_, o.transl / 100 / period, o.rotation / period));

    rosmsg::Image im;
    im.header.stamp = stamp;
    im.header.frame_id = "camera";
    im.width = image_width;
    im.height = image_height;
    im.encoding = "64FC1";
    im.is_bigendian = 0;
    im.step = image_width * sizeof(double);
    im.data.resize(image_pixels * sizeof(double));
    std::memcpy(im.data.data(), px.data(), im.data.size());
    image_pub_.publish(im);

    const pose2 truth = sim_.true_pose();
    const vec2 v = sim_.true_velocity(); // m/s, rad/s
    truth_pub_.publish(odometry_message(stamp, "world", {truth.x, truth.y, truth.theta}, v.x, v.y));

    rosmsg::Joy label;
    label.header.stamp = stamp;
    label.buttons = {sim_.target(target_channel::gesture_left) > 0.5 ? 1 : 0,
                     sim_.target(target_channel::gesture_right) > 0.5 ? 1 : 0,
                     sim_.visible_gesture() >= 0 ? 1 : 0};
    label_pub_.publish(label);

    std::string exact = "\"sonar_cm\": [";
    for (std::size_t k = 0; k < sonar_count; ++k)
      exact += fmt::format("{}{}", k ? ", " : "", scan[k]);
    exact += fmt::format("], \"odom\": [{}, {}], {}", o.rotation, o.transl, exact_truth(truth));
    publish_report(stamp, exact);

    rosmsg::LaserScan ls;
    ls.header.stamp = stamp;
    ls.header.frame_id = "base_link";
    ls.angle_min = 0;
    ls.angle_increment = static_cast<float>(rosconv::sonar_spacing);
    ls.angle_max = static_cast<float>(rosconv::sonar_spacing * (sonar_count - 1));
    ls.time_increment = 0;
    ls.scan_time = static_cast<float>(period);
    ls.range_min = static_cast<float>(sim_.get_world().sonar.min_range);
    ls.range_max = static_cast<float>(sim_.get_world().sonar.max_range);
    const auto r = rosconv::sonar_to_scan_ranges(scan);
    ls.ranges.assign(r.begin(), r.end());
    sonar_pub_.publish(ls);
  }

  // fmt's "{}" writes a double's shortest exact representation: it is read back bit for bit.
  static std::string exact_truth(const pose2& truth) {
    return fmt::format("\"truth\": [{}, {}, {}]", truth.x, truth.y, truth.theta);
  }

  node_params p_;
  simulator sim_;
  ros::Publisher clock_pub_, sonar_pub_, odom_pub_, image_pub_, truth_pub_, label_pub_, button_pub_,
      report_pub_;
  ros::Subscriber cmd_sub_, horn_sub_;
  std::deque<rosmsg::Twist> commands_;
  rosmsg::Twist last_cmd_;
  bool awaiting_press_ = false;
  // When each button press was made, and whether at a scan's time (the scan is then published
  // right after it), for the reports.
  std::vector<std::pair<ros::Time, bool>> press_stamps_;
  long long cycle_ = 0;
  rosconv::planar_pose odom_pose_;
};

// The node's private parameters (read_params), each `_name:=value` on the command line.
constexpr const char* param_names[] = {"world",
                                       "seed",
                                       "lockstep",
                                       "rate",
                                       "guide",
                                       "guide_weave",
                                       "guide_turn_every",
                                       "time",
                                       "report",
                                       "trace",
                                       "people",
                                       "dispatcher",
                                       "start_time",
                                       "min_subscribers",
                                       "start_delay",
                                       "keep_params"};

constexpr const char* usage =
    R"(usage: ces_sim_node [_name:=value ...] [ROS remappings, __name:=..., __ns:=...]
The 24-sonar corridor simulator as a ROS node (docs/ros.md). Private parameters:
  _seed:=N               the simulator's seed (1)
  _lockstep:=true|false  step once per cmd_vel of the program (true), or free-running
  _rate:=R               free-running: R times real time, 0 as fast as possible (1)
  _time:=S               simulated seconds, then the report is written and the node exits (0: none)
  _guide:=off|on|hold    the guided operator (docs/simulator.md); _guide_weave, _guide_turn_every
  _world:=FILE           a world file (CES_WORLD, else the built-in corridor)
  _people, _dispatcher   true|false (true)
  _report:=FILE, _trace:=FILE   the simulator's own report and trace
  _min_subscribers:=N, _start_delay:=S   free-running: wait for a recorder, then S wall seconds
  _start_time:=S         ROS time of simulated time 0 (1)
  _keep_params:=true     use private parameters already on the master (a launch file's); by
                         default a parameter this command line does not set is deleted from the
                         master first, so that a run depends only on its command line
)";

// `_name:=value` arguments of the command line (what ros::init sets on the master).
std::vector<std::string> command_line_params(int argc, char** argv) {
  std::vector<std::string> given;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto p = a.find(":=");
    if (p != std::string::npos && a.size() > 1 && a[0] == '_' && a[1] != '_')
      given.push_back(a.substr(1, p - 1));
  }
  return given;
}

// rosrun's `_name:=value` stays on the master after the node ends: the next run of a node of
// the same name would read it. Unless the command line says _keep_params:=true, each private
// parameter it does not set is deleted first, and the deletion is said.
void reset_leftover_params(ros::NodeHandle& pnh, const std::vector<std::string>& given) {
  auto on_line = [&](const char* n) {
    return std::find(given.begin(), given.end(), n) != given.end();
  };
  if (on_line("keep_params")) {
    bool keep = false;
    pnh.getParam("keep_params", keep);
    if (keep) return;
  }
  std::string removed;
  for (const char* n : param_names)
    if (!on_line(n) && pnh.hasParam(n)) {
      pnh.deleteParam(n);
      removed += fmt::format("{}{}", removed.empty() ? "" : ", ", n);
    }
  if (!removed.empty())
    std::fprintf(stderr,
                 "ces_sim_node: deleted the private parameters left on the master by an earlier "
                 "run and not set on this command line: %s (_keep_params:=true keeps them)\n",
                 removed.c_str());
}

} // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(usage, stdout);
      return 0;
    }
  const std::vector<std::string> given = command_line_params(argc, argv);
  ros::init(argc, argv, "ces_sim_node");
  std::signal(SIGTERM, on_terminate);
  try {
    ros::NodeHandle pnh("~");
    reset_leftover_params(pnh, given);
    const node_params p = read_params(pnh);
    sim_node node(p);
    return node.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ces_sim_node: error: %s\n", e.what());
    return 1;
  }
}
