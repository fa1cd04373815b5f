// ROS message <-> core conversions: ROS headers, no roscore.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "msg_conversion.h"

namespace rl_slam::ros_glue {
namespace {

sensor_msgs::LaserScan Scan() {
  sensor_msgs::LaserScan msg;
  msg.header.stamp = ros::Time(12, 500000000);
  msg.angle_min = -1.0f;
  msg.angle_increment = 0.5f;
  msg.range_min = 0.2f;
  msg.range_max = 8.0f;
  const float inf = std::numeric_limits<float>::infinity();
  msg.ranges = {1.0f, inf, -inf, std::nanf(""), 0.1f, 9.0f, 7.9f};
  return msg;
}

TEST(MsgConversionTest, InvalidReadingsBecomeNaNAndTheRestIsKept) {
  core::RangeScan scan;
  std::string error;
  ASSERT_TRUE(ToRangeScan(Scan(), &scan, &error));
  EXPECT_DOUBLE_EQ(scan.timestamp_seconds, 12.5);
  EXPECT_DOUBLE_EQ(scan.angle_min_radians, -1.0);
  EXPECT_DOUBLE_EQ(scan.angle_increment_radians, 0.5);
  ASSERT_EQ(scan.ranges_meters.size(), 7u);
  EXPECT_FLOAT_EQ(scan.ranges_meters[0], 1.0f);
  for (int i : {1, 2, 3, 4, 5}) EXPECT_TRUE(std::isnan(scan.ranges_meters[i])) << i;
  EXPECT_FLOAT_EQ(scan.ranges_meters[6], 7.9f);
}

TEST(MsgConversionTest, UnusableScansAreRefusedWithAReason) {
  core::RangeScan scan;
  std::string error;
  sensor_msgs::LaserScan empty = Scan();
  empty.ranges.clear();
  EXPECT_FALSE(ToRangeScan(empty, &scan, &error));
  EXPECT_NE(error.find("empty"), std::string::npos);
  sensor_msgs::LaserScan bad_angles = Scan();
  bad_angles.angle_increment = std::nanf("");
  EXPECT_FALSE(ToRangeScan(bad_angles, &scan, &error));
  EXPECT_NE(error.find("angle"), std::string::npos);
}

TEST(MsgConversionTest, PoseRoundTrip) {
  const core::Pose2d pose{1.5, -2.0, 2.9};
  const core::Pose2d back = ToPose2d(ToTransform(pose));
  EXPECT_NEAR(back.x, 1.5, 1e-12);
  EXPECT_NEAR(back.y, -2.0, 1e-12);
  EXPECT_NEAR(back.theta, 2.9, 1e-12);
}

core::DenseGrid Grid() {
  core::DenseGrid grid;
  grid.width = 3;
  grid.height = 2;
  grid.resolution_meters = 0.1;
  grid.origin_x_meters = -0.2;
  grid.origin_y_meters = 0.3;
  grid.occupancy = {-1, 0, 100, 100, 0, -1};  // row 0 (lowest y) first
  grid.probabilities = {-1.f, 0.2f, 0.9f, 0.8f, 0.1f, -1.f};
  return grid;
}

TEST(MsgConversionTest, OccupancyGridKeepsMapServerLayout) {
  const nav_msgs::OccupancyGrid msg = ToOccupancyGrid(Grid(), "map", ros::Time(3));
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.info.width, 3u);
  EXPECT_EQ(msg.info.height, 2u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 0.1f);
  EXPECT_DOUBLE_EQ(msg.info.origin.position.x, -0.2);
  EXPECT_DOUBLE_EQ(msg.info.origin.position.y, 0.3);
  EXPECT_EQ(std::vector<int8_t>(msg.data.begin(), msg.data.end()), Grid().occupancy);
}

TEST(MsgConversionTest, PosteriorListsOccupiedCellCentres) {
  const MapPosterior msg = ToMapPosterior(Grid(), 0.8, "map", ros::Time(3));
  EXPECT_FLOAT_EQ(msg.map_confidence, 0.8f);
  ASSERT_EQ(msg.occupied_x.size(), 2u);
  EXPECT_NEAR(msg.occupied_x[0], 0.05, 1e-6);  // column 2 of row 0
  EXPECT_NEAR(msg.occupied_y[0], 0.35, 1e-6);
  EXPECT_NEAR(msg.occupied_x[1], -0.15, 1e-6);  // column 0 of row 1
  EXPECT_NEAR(msg.occupied_y[1], 0.45, 1e-6);
}

}  // namespace
}  // namespace rl_slam::ros_glue
