#include "msg_conversion.h"

#include <cmath>
#include <limits>

#include "rl_slam/core/map_posterior.h"

namespace rl_slam::ros_glue {

bool ToRangeScan(const sensor_msgs::LaserScan& msg, core::RangeScan* scan, std::string* error) {
  if (msg.ranges.empty()) {
    *error = "empty scan (no ranges)";
    return false;
  }
  if (!std::isfinite(msg.angle_min) || !std::isfinite(msg.angle_increment) || msg.angle_increment == 0.0f) {
    *error = "scan has a non-finite or zero angle_min / angle_increment";
    return false;
  }
  scan->timestamp_seconds = msg.header.stamp.toSec();
  scan->angle_min_radians = msg.angle_min;
  scan->angle_increment_radians = msg.angle_increment;
  scan->ranges_meters.resize(msg.ranges.size());
  const float invalid = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < msg.ranges.size(); ++i) {
    const float r = msg.ranges[i];
    scan->ranges_meters[i] = (std::isfinite(r) && r >= msg.range_min && r <= msg.range_max) ? r : invalid;
  }
  return true;
}

namespace {

double Yaw(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

}  // namespace

core::Pose2d ToPose2d(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y, Yaw(t.rotation)};
}

core::Pose2d ToPose2d(const geometry_msgs::Pose& pose) {
  return {pose.position.x, pose.position.y, Yaw(pose.orientation)};
}

geometry_msgs::Transform ToTransform(const core::Pose2d& pose) {
  geometry_msgs::Transform t;
  t.translation.x = pose.x;
  t.translation.y = pose.y;
  t.rotation.z = std::sin(pose.theta / 2.0);
  t.rotation.w = std::cos(pose.theta / 2.0);
  return t;
}

nav_msgs::OccupancyGrid ToOccupancyGrid(const core::DenseGrid& grid, const std::string& frame,
                                        const ros::Time& stamp) {
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.info.map_load_time = stamp;
  msg.info.resolution = static_cast<float>(grid.resolution_meters);
  msg.info.width = static_cast<uint32_t>(grid.width);
  msg.info.height = static_cast<uint32_t>(grid.height);
  msg.info.origin.position.x = grid.origin_x_meters;
  msg.info.origin.position.y = grid.origin_y_meters;
  msg.info.origin.orientation.w = 1.0;
  msg.data.assign(grid.occupancy.begin(), grid.occupancy.end());
  return msg;
}

MapPosterior ToMapPosterior(const core::DenseGrid& grid, double map_confidence, const std::string& frame,
                            const ros::Time& stamp) {
  MapPosterior msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.map_confidence = static_cast<float>(map_confidence);
  msg.resolution = static_cast<float>(grid.resolution_meters);
  for (const core::CellCentre& centre : core::OccupiedCellCentres(grid)) {
    msg.occupied_x.push_back(static_cast<float>(centre.x));
    msg.occupied_y.push_back(static_cast<float>(centre.y));
  }
  return msg;
}

}  // namespace rl_slam::ros_glue
