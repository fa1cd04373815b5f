#ifndef RL_SLAM_ROS_NODE_CONSTANTS_H_
#define RL_SLAM_ROS_NODE_CONSTANTS_H_

namespace rl_slam::ros_glue {

// Topic and service names of mapper_node, relative (remappable) as slam_gmapping's.
constexpr char kScanTopic[] = "scan";
constexpr char kMapTopic[] = "map";
constexpr char kMapMetadataTopic[] = "map_metadata";
constexpr char kDynamicMapService[] = "dynamic_map";
// As amcl and slam_toolbox (RViz's "2D Pose Estimate").
constexpr char kInitialPoseTopic[] = "initialpose";
// Private (~) names.
constexpr char kEntropyTopic[] = "entropy";
constexpr char kPosteriorTopic[] = "map_posterior";
constexpr char kCorrectionTopic[] = "map_correction";
constexpr char kResetService[] = "reset";
constexpr char kSetInitialPoseService[] = "set_initial_pose";
constexpr char kGetStateService[] = "get_state";
constexpr char kSetStateService[] = "set_state";

}  // namespace rl_slam::ros_glue

#endif  // RL_SLAM_ROS_NODE_CONSTANTS_H_
