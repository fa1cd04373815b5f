#ifndef RL_SLAM_ROS_PARAM_LOADING_H_
#define RL_SLAM_ROS_PARAM_LOADING_H_

#include <string>

#include <ros/node_handle.h>

#include "rl_slam/MapperConfig.h"
#include "rl_slam/core/mapper_options.h"

namespace rl_slam::ros_glue {

// What mapper_node needs beyond the core's options.
struct NodeOptions {
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string map_frame = "map";
  double map_update_interval_seconds = 5.0;      // map_update_interval
  double transform_tolerance_seconds = 0.1;      // map -> odom is stamped this far ahead of the scan
  int throttle_scans = 1;                        // process every n-th scan
  double posterior_update_threshold = 0.25;      // publish ~map_posterior when |dP| exceeds this ...
  double occupied_change_threshold = 0.25;       // ... or this fraction of the occupied cells changed
};

// Reads slam_gmapping's parameters (same names, same meanings) from the private node handle into the core's
// options, plus this node's own. Throws std::invalid_argument naming a bad parameter.
void LoadOptions(const ros::NodeHandle& private_nh, core::MapperOptions* mapper, NodeOptions* node);

// The live-tunable subset (cfg/Mapper.cfg) applied to options loaded by LoadOptions; the core never sees the
// generated config type.
void ApplyConfig(const MapperConfig& config, core::MapperOptions* mapper, NodeOptions* node);

}  // namespace rl_slam::ros_glue

#endif  // RL_SLAM_ROS_PARAM_LOADING_H_
