#ifndef RL_SLAM_ROS_MAPPER_ROS_H_
#define RL_SLAM_ROS_MAPPER_ROS_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "param_loading.h"
#include "rl_slam/GetMapperState.h"
#include "rl_slam/SetInitialPose.h"
#include "rl_slam/SetMapperState.h"
#include "rl_slam/core/map_posterior.h"
#include "rl_slam/core/rbpf_mapper.h"

namespace rl_slam::ros_glue {

// mapper_node's ROS side: tf and message conversion around core::RbpfMapper. All callbacks run on one
// spinner thread; the core parallelises inside AddScan.
class MapperRos {
 public:
  // Throws std::invalid_argument naming a bad parameter.
  MapperRos(ros::NodeHandle nh, ros::NodeHandle private_nh);

 private:
  void OnScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  // Waits (wall time, bounded) for the scan's odometry on tf, unless it can no longer come.
  void WaitForOdometry(const sensor_msgs::LaserScan& scan);
  void OnInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  bool OnSetInitialPose(SetInitialPose::Request& request, SetInitialPose::Response& response);
  // Makes `pose` the pending initial pose; false, with why, for a pose the mapper cannot use.
  bool SetPendingInitialPose(const geometry_msgs::PoseWithCovarianceStamped& pose, std::string* error);
  // Hands a pending initial pose to the core if `scan` is the first scan at or after its stamp.
  void RelocalizeBefore(const sensor_msgs::LaserScan& scan, const core::Pose2d& laser_in_odom);
  bool OnDynamicMap(nav_msgs::GetMap::Request& request, nav_msgs::GetMap::Response& response);
  bool OnReset(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool OnGetState(GetMapperState::Request& request, GetMapperState::Response& response);
  bool OnSetState(SetMapperState::Request& request, SetMapperState::Response& response);
  void OnReconfigure(MapperConfig& config, uint32_t level);

  // map -> odom on tf and ~map_correction: once for every scan received, whatever became of it.
  void PublishMapToOdom(const ros::Time& scan_stamp, bool integrated);
  void PublishMap(const core::DenseGrid& grid, const ros::Time& stamp);
  void PublishPosteriorIfChanged(const core::DenseGrid& grid, const core::MapperStats& stats,
                                 const ros::Time& stamp);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  core::MapperOptions mapper_options_;
  NodeOptions options_;
  std::unique_ptr<core::RbpfMapper> mapper_;

  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Subscriber scan_subscriber_;

  ros::Publisher map_publisher_;
  ros::Publisher map_metadata_publisher_;
  ros::Publisher entropy_publisher_;
  ros::Publisher posterior_publisher_;
  ros::Publisher correction_publisher_;
  ros::Subscriber initial_pose_subscriber_;
  ros::ServiceServer dynamic_map_service_;
  ros::ServiceServer reset_service_;
  ros::ServiceServer set_initial_pose_service_;
  ros::ServiceServer get_state_service_;
  ros::ServiceServer set_state_service_;
  std::unique_ptr<dynamic_reconfigure::Server<MapperConfig>> reconfigure_server_;

  core::Pose2d map_to_odom_;  // identity until the first integrated scan
  struct InitialPose {
    ros::Time stamp;          // zero: the next scan, whenever it was taken
    core::Pose2d base_in_map;
  };
  std::optional<InitialPose> pending_initial_pose_;
  int64_t scans_received_ = 0;
  ros::Time last_scan_stamp_;
  std::string last_scan_frame_;
  nav_msgs::OccupancyGrid published_map_;  // the last map on the topic, answered by dynamic_map
  bool map_published_ = false;
  uint32_t posterior_sequence_ = 0;
  core::PosteriorChangeFilter posterior_filter_;  // holds the last ~map_posterior for comparison
};

}  // namespace rl_slam::ros_glue

#endif  // RL_SLAM_ROS_MAPPER_ROS_H_
