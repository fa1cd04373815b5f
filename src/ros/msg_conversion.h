#ifndef RL_SLAM_ROS_MSG_CONVERSION_H_
#define RL_SLAM_ROS_MSG_CONVERSION_H_

#include <string>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/time.h>
#include <sensor_msgs/LaserScan.h>

#include "rl_slam/MapPosterior.h"
#include "rl_slam/core/grid_map.h"
#include "rl_slam/core/pose2d.h"
#include "rl_slam/core/range_scan.h"

namespace rl_slam::ros_glue {

// The core's scan from a LaserScan. Readings that are not finite or lie outside [range_min, range_max]
// become NaN, which the core skips beam by beam (REP 117: -inf too close, +inf no return, NaN invalid).
// Returns false, with the reason in *error, for a scan that cannot be used at all (no beams, bad angles).
bool ToRangeScan(const sensor_msgs::LaserScan& msg, core::RangeScan* scan, std::string* error);

core::Pose2d ToPose2d(const geometry_msgs::Transform& transform);
core::Pose2d ToPose2d(const geometry_msgs::Pose& pose);
geometry_msgs::Transform ToTransform(const core::Pose2d& pose);

// map_server / nav_msgs layout: row-major from the lowest y, -1 unknown, 0 free, 100 occupied.
nav_msgs::OccupancyGrid ToOccupancyGrid(const core::DenseGrid& grid, const std::string& frame,
                                        const ros::Time& stamp);

// The occupied cells' centres and the confidence; the caller sets sequence and the filter statistics.
MapPosterior ToMapPosterior(const core::DenseGrid& grid, double map_confidence, const std::string& frame,
                            const ros::Time& stamp);

}  // namespace rl_slam::ros_glue

#endif  // RL_SLAM_ROS_MSG_CONVERSION_H_
