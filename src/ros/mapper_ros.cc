#include "mapper_ros.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

#include <geometry_msgs/TransformStamped.h>
#include <std_msgs/Float64.h>
#include <tf2/exceptions.h>

#include "msg_conversion.h"
#include "node_constants.h"
#include "rl_slam/MapCorrection.h"
#include "rl_slam/MapPosterior.h"

namespace rl_slam::ros_glue {
namespace {

constexpr double kWarnPeriodSeconds = 5.0;
// How long a scan waits for its odometry on tf, in wall time (simulated time may stand still meanwhile). A plain
// wait, not a tf2_ros::MessageFilter: a filter can hold a scan until the next transform arrives, which never comes
// while a lockstep simulator waits for this scan's result.
constexpr double kTransformWaitSeconds = 1.0;

}  // namespace

MapperRos::MapperRos(ros::NodeHandle nh, ros::NodeHandle private_nh)
    : nh_(nh), private_nh_(private_nh), tf_listener_(tf_buffer_) {
  LoadOptions(private_nh_, &mapper_options_, &options_);
  mapper_ = std::make_unique<core::RbpfMapper>(mapper_options_);

  map_publisher_ = nh_.advertise<nav_msgs::OccupancyGrid>(kMapTopic, 1, /*latch=*/true);
  map_metadata_publisher_ = nh_.advertise<nav_msgs::MapMetaData>(kMapMetadataTopic, 1, /*latch=*/true);
  entropy_publisher_ = private_nh_.advertise<std_msgs::Float64>(kEntropyTopic, 1, /*latch=*/true);
  posterior_publisher_ = private_nh_.advertise<MapPosterior>(kPosteriorTopic, 1, /*latch=*/true);
  correction_publisher_ = private_nh_.advertise<MapCorrection>(kCorrectionTopic, 10);
  initial_pose_subscriber_ = nh_.subscribe(kInitialPoseTopic, 5, &MapperRos::OnInitialPose, this);
  dynamic_map_service_ = nh_.advertiseService(kDynamicMapService, &MapperRos::OnDynamicMap, this);
  reset_service_ = private_nh_.advertiseService(kResetService, &MapperRos::OnReset, this);
  set_initial_pose_service_ =
      private_nh_.advertiseService(kSetInitialPoseService, &MapperRos::OnSetInitialPose, this);
  get_state_service_ = private_nh_.advertiseService(kGetStateService, &MapperRos::OnGetState, this);
  set_state_service_ = private_nh_.advertiseService(kSetStateService, &MapperRos::OnSetState, this);

  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<MapperConfig>>(private_nh_);
  reconfigure_server_->setCallback(
      [this](MapperConfig& config, uint32_t level) { OnReconfigure(config, level); });

  scan_subscriber_ = nh_.subscribe(kScanTopic, 5, &MapperRos::OnScan, this, ros::TransportHints().tcpNoDelay());
  ROS_INFO("mapper_node: %d particles, %.3f m cells, seed %llu; waiting for '%s' in frame %s",
           mapper_options_.num_particles, mapper_options_.grid.resolution_meters,
           static_cast<unsigned long long>(mapper_options_.seed), scan_subscriber_.getTopic().c_str(),
           options_.odom_frame.c_str());
}

void MapperRos::OnInitialPose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg) {
  std::string error;
  if (!SetPendingInitialPose(*msg, &error)) ROS_WARN("mapper_node: initial pose ignored: %s", error.c_str());
}

bool MapperRos::OnSetInitialPose(SetInitialPose::Request& request, SetInitialPose::Response& response) {
  response.success = SetPendingInitialPose(request.pose, &response.message);
  if (response.success) response.message = "applied at the first scan at or after its stamp";
  return true;
}

bool MapperRos::SetPendingInitialPose(const geometry_msgs::PoseWithCovarianceStamped& pose, std::string* error) {
  if (pose.header.frame_id != options_.map_frame) {
    *error = "frame '" + pose.header.frame_id + "': it must be in '" + options_.map_frame + "'";
    return false;
  }
  const core::Pose2d base_in_map = ToPose2d(pose.pose.pose);
  const geometry_msgs::Quaternion& q = pose.pose.pose.orientation;
  const double squared_norm = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!base_in_map.IsFinite() || !(squared_norm > 1e-12)) {  // NaN fails the comparison too
    *error = "non-finite position or orientation, or a zero quaternion";
    return false;
  }
  if (!pose.header.stamp.isZero() && pose.header.stamp <= last_scan_stamp_) {
    ROS_WARN("mapper_node: initial pose at %.3f came after the scan at %.3f: applied at the next scan",
             pose.header.stamp.toSec(), last_scan_stamp_.toSec());
  }
  pending_initial_pose_ = InitialPose{pose.header.stamp, base_in_map};
  return true;
}

void MapperRos::RelocalizeBefore(const sensor_msgs::LaserScan& scan, const core::Pose2d& laser_in_odom) {
  if (!pending_initial_pose_ || scan.header.stamp < pending_initial_pose_->stamp) return;
  const InitialPose initial = *pending_initial_pose_;
  pending_initial_pose_.reset();
  // The pose is the base's at its stamp; the scan's laser pose follows by the odometry since then.
  const ros::Time at = initial.stamp.isZero() ? scan.header.stamp : initial.stamp;
  core::Pose2d base_in_odom;
  try {
    base_in_odom = ToPose2d(tf_buffer_.lookupTransform(options_.odom_frame, options_.base_frame, at).transform);
  } catch (const tf2::TransformException& e) {
    ROS_WARN("mapper_node: initial pose dropped: %s", e.what());
    return;
  }
  const core::Pose2d map_to_odom = core::Compose(initial.base_in_map, core::Between(base_in_odom, core::Pose2d{}));
  mapper_->Relocalize(core::Compose(map_to_odom, laser_in_odom));
  ROS_DEBUG("mapper_node: relocalized at (%.3f, %.3f, %.3f) in %s", initial.base_in_map.x, initial.base_in_map.y,
            initial.base_in_map.theta, options_.map_frame.c_str());
}

void MapperRos::WaitForOdometry(const sensor_msgs::LaserScan& scan) {
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kTransformWaitSeconds);
  while (!tf_buffer_.canTransform(options_.odom_frame, scan.header.frame_id, scan.header.stamp) &&
         ros::WallTime::now() < deadline && ros::ok()) {
    try {  // odometry newer than the scan is there: the scan's has been dropped from the buffer, or never comes
      if (tf_buffer_.lookupTransform(options_.odom_frame, scan.header.frame_id, ros::Time(0)).header.stamp >=
          scan.header.stamp) {
        return;
      }
    } catch (const tf2::TransformException&) {  // none yet
    }
    ros::WallDuration(0.0002).sleep();  // the tf listener fills the buffer on its own thread meanwhile
  }
}

void MapperRos::OnScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  last_scan_stamp_ = msg->header.stamp;
  last_scan_frame_ = msg->header.frame_id;
  if (++scans_received_ % options_.throttle_scans != 0) {
    PublishMapToOdom(msg->header.stamp, false);
    return;
  }
  core::RangeScan scan;
  std::string error;
  if (!ToRangeScan(*msg, &scan, &error)) {
    ROS_WARN_THROTTLE(kWarnPeriodSeconds, "mapper_node: %s: scan skipped", error.c_str());
    PublishMapToOdom(msg->header.stamp, false);
    return;
  }
  WaitForOdometry(*msg);
  core::Pose2d laser_in_odom;
  try {
    laser_in_odom = ToPose2d(tf_buffer_.lookupTransform(options_.odom_frame, msg->header.frame_id,
                                                        msg->header.stamp).transform);
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(kWarnPeriodSeconds, "mapper_node: %s: scan skipped", e.what());
    PublishMapToOdom(msg->header.stamp, false);
    return;
  }
  RelocalizeBefore(*msg, laser_in_odom);
  const core::AddScanStatus status = mapper_->AddScan(scan, laser_in_odom);
  if (status == core::AddScanStatus::kIntegratedAfterReset) {
    ROS_WARN("mapper_node: time went back by more than %.1f s (a restarted bag?): started a new map",
             mapper_options_.backward_time_reset_seconds);
    map_published_ = false;
    posterior_sequence_ = 0;
    posterior_filter_.Reset();
  } else if (!core::IsIntegrated(status) && status != core::AddScanStatus::kBelowUpdateThresholds) {
    ROS_WARN_THROTTLE(kWarnPeriodSeconds, "mapper_node: scan not used: %s", core::ToString(status));
  }
  if (core::IsIntegrated(status)) {
    map_to_odom_ = core::Compose(mapper_->BestPose(), core::Between(laser_in_odom, core::Pose2d{}));
    const core::MapperStats stats = mapper_->Stats();
    std_msgs::Float64 entropy;
    entropy.data = stats.pose_entropy;
    entropy_publisher_.publish(entropy);
    const core::DenseGrid grid = mapper_->BestMap().ToDenseGrid();
    PublishPosteriorIfChanged(grid, stats, msg->header.stamp);
    if (!map_published_ || (msg->header.stamp - published_map_.header.stamp).toSec() >= options_.map_update_interval_seconds) {
      PublishMap(grid, msg->header.stamp);
    }
  }
  PublishMapToOdom(msg->header.stamp, core::IsIntegrated(status));
}

void MapperRos::PublishMapToOdom(const ros::Time& scan_stamp, bool integrated) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = scan_stamp + ros::Duration(options_.transform_tolerance_seconds);
  t.header.frame_id = options_.map_frame;
  t.child_frame_id = options_.odom_frame;
  t.transform = ToTransform(map_to_odom_);
  tf_broadcaster_.sendTransform(t);

  MapCorrection correction;
  correction.header.stamp = scan_stamp;
  correction.header.frame_id = options_.map_frame;
  correction.child_frame_id = options_.odom_frame;
  correction.map_to_odom.x = map_to_odom_.x;
  correction.map_to_odom.y = map_to_odom_.y;
  correction.map_to_odom.theta = map_to_odom_.theta;
  correction.posterior_sequence = posterior_sequence_;
  correction.integrated = integrated;
  correction_publisher_.publish(correction);
}

void MapperRos::PublishMap(const core::DenseGrid& grid, const ros::Time& stamp) {
  published_map_ = ToOccupancyGrid(grid, options_.map_frame, stamp);
  map_publisher_.publish(published_map_);
  map_metadata_publisher_.publish(published_map_.info);
  map_published_ = true;
}

void MapperRos::PublishPosteriorIfChanged(const core::DenseGrid& grid, const core::MapperStats& stats,
                                          const ros::Time& stamp) {
  if (!posterior_filter_.Passes(grid, stats.map_confidence, options_.posterior_update_threshold,
                                options_.occupied_change_threshold)) {
    return;
  }
  MapPosterior posterior = ToMapPosterior(grid, stats.map_confidence, options_.map_frame, stamp);
  posterior.sequence = ++posterior_sequence_;
  posterior.pose_entropy = stats.pose_entropy;
  posterior.effective_sample_size = stats.effective_sample_size;
  posterior_publisher_.publish(posterior);
}

void MapperRos::OnReconfigure(MapperConfig& config, uint32_t) {
  core::MapperOptions mapper_options = mapper_options_;
  NodeOptions node_options = options_;
  ApplyConfig(config, &mapper_options, &node_options);
  try {
    mapper_->UpdateTunableOptions(mapper_options);
  } catch (const std::invalid_argument& e) {
    ROS_WARN("mapper_node: reconfiguration refused, keeping the previous values: %s", e.what());
    return;
  }
  mapper_options_ = mapper_options;
  options_ = node_options;
}

bool MapperRos::OnDynamicMap(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& response) {
  if (!map_published_) {
    ROS_WARN("mapper_node: dynamic_map requested before the first map");
    return false;
  }
  // As gmapping: the map last published on the topic, so that both always agree.
  response.map = published_map_;
  return true;
}

bool MapperRos::OnReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  mapper_->Reset();
  pending_initial_pose_.reset();
  map_to_odom_ = core::Pose2d{};
  map_published_ = false;
  posterior_sequence_ = 0;
  posterior_filter_.Reset();
  response.success = true;
  response.message = "map and particles dropped; the next scan starts a new map";
  ROS_INFO("mapper_node: reset");
  return true;
}

bool MapperRos::OnGetState(GetMapperState::Request&, GetMapperState::Response& response) {
  try {
    const std::string state = mapper_->SaveState();
    response.state.assign(state.begin(), state.end());
    response.success = true;
  } catch (const std::exception& e) {  // memory, in practice
    response.message = e.what();
  }
  return true;
}

bool MapperRos::OnSetState(SetMapperState::Request& request, SetMapperState::Response& response) {
  try {
    mapper_->LoadState(std::string_view(reinterpret_cast<const char*>(request.state.data()), request.state.size()));
  } catch (const std::exception& e) {
    response.message = e.what();
    ROS_WARN("mapper_node: state refused, keeping the map: %s", e.what());
    return true;
  }
  // Until the next integrated scan the robot is taken to be where the state left it (LoadState's assumption).
  if (!last_scan_frame_.empty()) {
    try {
      const core::Pose2d laser_in_odom =
          ToPose2d(tf_buffer_.lookupTransform(options_.odom_frame, last_scan_frame_, ros::Time(0)).transform);
      map_to_odom_ = core::Compose(mapper_->BestPose(), core::Between(laser_in_odom, core::Pose2d{}));
    } catch (const tf2::TransformException&) {  // the next integrated scan sets it
    }
  }
  // Subscribers get the loaded map now, not at the next scan that changes it enough.
  const core::MapperStats stats = mapper_->Stats();
  posterior_filter_.Reset();
  map_published_ = false;
  if (stats.num_scans_integrated > 0) {
    const ros::Time stamp = last_scan_stamp_.isZero() ? ros::Time::now() : last_scan_stamp_;
    const core::DenseGrid grid = mapper_->BestMap().ToDenseGrid();
    PublishPosteriorIfChanged(grid, stats, stamp);
    PublishMap(grid, stamp);
  }
  response.success = true;
  response.message = "loaded: " + std::to_string(stats.num_scans_integrated) + " scans integrated, P " +
                     std::to_string(stats.map_confidence);
  ROS_INFO("mapper_node: state %s", response.message.c_str());
  return true;
}

}  // namespace rl_slam::ros_glue
