// rbpf_offline's bag input: scans with their laser pose in odom from the bag's tf, no master.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include "bag_log.h"

namespace rl_slam::ros_glue {
namespace {

geometry_msgs::TransformStamped Transform(double t, const std::string& parent, const std::string& child, double x,
                                          double yaw) {
  geometry_msgs::TransformStamped msg;
  msg.header.stamp = ros::Time(t);
  msg.header.frame_id = parent;
  msg.child_frame_id = child;
  msg.transform.translation.x = x;
  msg.transform.rotation.z = std::sin(yaw / 2);
  msg.transform.rotation.w = std::cos(yaw / 2);
  return msg;
}

sensor_msgs::LaserScan Scan(double t) {
  sensor_msgs::LaserScan scan;
  scan.header.stamp = ros::Time(t);
  scan.header.frame_id = "laser";
  scan.angle_min = -1.5f;
  scan.angle_increment = 0.01f;
  scan.range_min = 0.1f;
  scan.range_max = 10.0f;
  scan.ranges.assign(300, 2.0f);
  return scan;
}

class BagLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "/bag_log_test.bag";
    rosbag::Bag bag(path_, rosbag::bagmode::Write);
    tf2_msgs::TFMessage mount;
    mount.transforms.push_back(Transform(1.0, "base_link", "laser", 0.1, 0.0));
    bag.write("/tf_static", ros::Time(1.0), mount);
    bag.write("/scan", ros::Time(1.5), Scan(1.5));  // before any odometry: skipped
    for (int i = 0; i <= 10; ++i) {
      tf2_msgs::TFMessage odom;
      odom.transforms.push_back(Transform(2.0 + i * 0.1, "odom", "base_link", 0.05 * i, 0.02 * i));
      bag.write("/tf", ros::Time(2.0 + i * 0.1), odom);
    }
    bag.write("/scan", ros::Time(2.25), Scan(2.25));  // between two odometry stamps
    bag.write("/scan", ros::Time(2.9), Scan(2.9));
  }
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_;
};

TEST_F(BagLogTest, ScansGetTheirLaserPoseInOdomAtTheirStamp) {
  size_t skipped = 0;
  const core::CarmenLog log = ReadBagLog(path_, "/scan", "odom", &skipped);
  EXPECT_EQ(skipped, 1u);
  ASSERT_EQ(log.laser_readings.size(), 2u);
  const core::CarmenLaserReading& first = log.laser_readings[0];
  EXPECT_DOUBLE_EQ(first.scan.timestamp_seconds, 2.25);
  EXPECT_EQ(first.scan.ranges_meters.size(), 300u);
  // Interpolated half-way between x = 0.10, yaw = 0.04 and x = 0.15, yaw = 0.06, plus the 0.1 m mount.
  EXPECT_NEAR(first.laser_pose.theta, 0.05, 1e-6);
  EXPECT_NEAR(first.laser_pose.x, 0.125 + 0.1 * std::cos(0.05), 1e-6);
  EXPECT_NEAR(first.laser_pose.y, 0.1 * std::sin(0.05), 1e-6);
}

TEST_F(BagLogTest, MissingTopicOrFileIsAClearError) {
  size_t skipped = 0;
  EXPECT_THROW(ReadBagLog(path_, "/other_scan", "odom", &skipped), std::runtime_error);
  EXPECT_THROW(ReadBagLog(path_ + ".missing", "/scan", "odom", &skipped), std::runtime_error);
}

}  // namespace
}  // namespace rl_slam::ros_glue
