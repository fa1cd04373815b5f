#ifndef RL_SLAM_ROS_BAG_LOG_H_
#define RL_SLAM_ROS_BAG_LOG_H_

#include <string>

#include "rl_slam/core/carmen_log.h"

namespace rl_slam::ros_glue {

// Reads a rosbag as rbpf_offline reads a CARMEN log, without a ROS master: every sensor_msgs/LaserScan on
// `scan_topic`, with the laser's pose in `odom_frame` at the scan's stamp from the bag's /tf and /tf_static
// (interpolated, as tf does online). Scans for which tf has no transform are left out and counted in
// *skipped_scans. Throws std::runtime_error with the reason for an unreadable bag or one without scans.
core::CarmenLog ReadBagLog(const std::string& path, const std::string& scan_topic, const std::string& odom_frame,
                           size_t* skipped_scans);

}  // namespace rl_slam::ros_glue

#endif  // RL_SLAM_ROS_BAG_LOG_H_
