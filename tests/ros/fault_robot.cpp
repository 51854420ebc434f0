// A lock-stepped stand-in robot for the ROS backend's fault tests (tests/ros/faults.sh): it
// answers each cmd_vel with one cycle, as ces_sim_node does, and from cycle ~fault_cycle on
// misbehaves as ~fault says:
//   sonar_size   the scan has 23 ranges
//   odom_jump    the odometry jumps 5 m forward once (at that cycle), then moves on smoothly
//   stale_image  the image's stamp stops advancing (a camera that hangs)
//   none         nothing
// The robot drives straight along +x at the commanded speed; the ground truth is its pose.
#include "convert.hpp"
#include "messages.hpp"

#include <ros/callback_queue.h>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  using namespace ces;
  ros::init(argc, argv, "fault_robot");
  ros::NodeHandle nh, pnh("~");
  std::string fault = "none";
  int fault_cycle = 4;
  pnh.param<std::string>("fault", fault, "none");
  pnh.param("fault_cycle", fault_cycle, 4);
  if (fault != "none" && fault != "sonar_size" && fault != "odom_jump" && fault != "stale_image") {
    std::fprintf(stderr, "fault_robot: unknown ~fault '%s'\n", fault.c_str());
    return 2;
  }
  for (const char* k : {"home_x", "home_y", "a_x", "a_y", "b_x", "b_y"})
    nh.setParam(std::string("robot_constants/") + k, 1.0);
  nh.setParam("robot_constants/max_trans_vel", 0.4);
  nh.setParam("robot_constants/max_rot_vel", 0.5);
  auto sonar = nh.advertise<rosmsg::LaserScan>("sonar", 10, true);
  auto odom = nh.advertise<rosmsg::Odometry>("odom", 10, true);
  auto image = nh.advertise<rosmsg::Image>("image", 10, true);
  auto truth = nh.advertise<rosmsg::Odometry>("base_pose_ground_truth", 10, true);
  auto label = nh.advertise<rosmsg::Joy>("gesture_label", 10, true);
  long commands = 0;
  double v = 0, w = 0;
  auto sub = nh.subscribe<rosmsg::Twist>("cmd_vel", 100, [&](const rosmsg::ptr<rosmsg::Twist>& m) {
    ++commands;
    v = m->linear.x;
    w = m->angular.z;
  });
  double x = 1.0, odom_x = 0.0;
  ros::Time image_stamp;
  for (long cycle = 0, answered = 0; ros::ok(); ++cycle) {
    const ros::Time stamp(1.0 + 0.5 * static_cast<double>(cycle));
    const bool faulty = cycle >= fault_cycle;
    rosmsg::Odometry o;
    o.header.stamp = stamp;
    o.pose.pose.position.x = odom_x + (fault == "odom_jump" && faulty ? 5.0 : 0.0);
    o.pose.pose.orientation.w = 1;
    odom.publish(o);
    rosmsg::Odometry t = o;
    t.pose.pose.position.x = x;
    truth.publish(t);
    if (!(fault == "stale_image" && faulty)) image_stamp = stamp;
    rosmsg::Image im;
    im.header.stamp = image_stamp;
    im.width = 40, im.height = 30, im.encoding = "mono8", im.step = 40;
    im.data.assign(40 * 30, static_cast<std::uint8_t>(cycle % 2 ? 200 : 50));
    image.publish(im);
    rosmsg::Joy j;
    j.header.stamp = stamp;
    j.buttons = {static_cast<int>(cycle % 2), 0};
    label.publish(j);
    rosmsg::LaserScan s;
    s.header.stamp = stamp;
    s.angle_min = 0;
    s.angle_increment = static_cast<float>(rosconv::sonar_spacing);
    s.range_min = 0.08f, s.range_max = 8.0f;
    s.ranges.assign(fault == "sonar_size" && faulty ? 23 : 24, 1.5f);
    sonar.publish(s);
    while (ros::ok() && commands == answered)
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    ++answered;
    x += v * 0.5;
    odom_x += v * 0.5;
  }
  std::printf("fault_robot: %ld commands, the last %g m/s %g rad/s\n", commands, v, w);
}
