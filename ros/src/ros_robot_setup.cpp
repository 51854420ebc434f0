// ros_robot (ros_robot.hpp): construction from the options and the node's private arguments,
// the ROS set-up (init, the master, the publishers' connections, the simulator's constants),
// and the plugin's entry point.
#include "ros_robot.hpp"

#include <cmath>
#include <cstdlib>
#include <unistd.h>

namespace ces::ros_backend {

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

void ros_robot::init_ros(const ros_robot_options& o) {
  // ros::init may run once per process.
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

} // namespace ces::ros_backend

extern "C" ces::robot* ces_ros_create_robot(int abi, const ces::ros_robot_options* options) {
  if (abi != ces::ros_plugin_abi)
    throw ces::error(fmt::format("libces_ros.so speaks version {} of the runtime's interface, the "
                                 "program version {}: rebuild them together",
                                 ces::ros_plugin_abi, abi));
  if (!options) throw ces::error("ces_ros_create_robot: no options");
  return new ces::ros_backend::ros_robot(*options);
}
