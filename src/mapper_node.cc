// mapper_node: RBPF grid mapper, a drop-in for slam_gmapping (same topics, frames and parameter names).
#include <stdexcept>

#include <ros/ros.h>

#include "mapper_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "mapper_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try {
    rl_slam::ros_glue::MapperRos mapper(nh, private_nh);
    ros::spin();
  } catch (const std::invalid_argument& e) {
    ROS_FATAL("mapper_node: %s", e.what());
    return 1;
  }
  return 0;
}
