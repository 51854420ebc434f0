// A program linked to the installed ces::ros component creates the ROS robot itself
// (ces/ros.hpp names no ROS type). Without a master it must get the backend's robot_fault.
#include <ces/ros.hpp>

#include <cstdio>
#include <string>

int main() {
  try {
    ces::set_robot(ces::make_ros_robot({.node_name = "consumer", .ros_args = {"_timeout:=1"}}));
  } catch (const ces::robot_fault& e) {
    const std::string m = e.what();
    if (m.find("no ROS master at http://127.0.0.1:9") != std::string::npos) {
      std::printf("refused as expected: %s\n", e.what());
      return 0;
    }
    std::printf("unexpected message: %s\n", e.what());
    return 1;
  }
  std::printf("a ROS robot was created without a master\n");
  return 1;
}
