// The ROS 1 message types CES uses, for C++20 code.
//
// Debian 12's generated message headers (std_msgs, sensor_msgs, ...) name their fields' types
// through ContainerAllocator::rebind, which std::allocator<void> no longer has in C++20. The
// aliases below instantiate the same message templates over ros_allocator, std::allocator
// with rebind kept. A message's type name, MD5 sum and serialisation do not depend on the
// allocator, so these are the standard messages on the wire; only the C++ string and vector
// types of their fields carry ros_allocator.
#pragma once

#include <memory>

namespace ces::rosmsg {

template <class T>
struct ros_allocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = ros_allocator<U>;
  };
  ros_allocator() = default;
  template <class U>
  ros_allocator(const ros_allocator<U>&) noexcept {}
};

} // namespace ces::rosmsg

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Joy.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Empty.h>
#include <std_msgs/String.h>

namespace ces::rosmsg {

using alloc = ros_allocator<void>;
using LaserScan = sensor_msgs::LaserScan_<alloc>;
using Image = sensor_msgs::Image_<alloc>;
using Joy = sensor_msgs::Joy_<alloc>;
using Odometry = nav_msgs::Odometry_<alloc>;
using Twist = geometry_msgs::Twist_<alloc>;
using Empty = std_msgs::Empty_<alloc>;
using String = std_msgs::String_<alloc>;
using Clock = rosgraph_msgs::Clock_<alloc>;

template <class M>
using ptr = boost::shared_ptr<const M>;

} // namespace ces::rosmsg
