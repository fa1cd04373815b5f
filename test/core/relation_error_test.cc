#include "rl_slam/core/relation_error.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "rl_slam/core/carmen_log.h"
#include "rl_slam/core/map_io.h"
#include "rl_slam/core/trajectory_fill.h"

namespace rl_slam::core {
namespace {

std::string WriteTempFile(const std::string& name, const std::string& contents) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << contents;
  return path;
}

TEST(RelationErrorTest, MatchesHandComputedValues) {
  // Estimated: 1 m straight ahead, then turn 90 deg in place.
  const std::vector<TimedPose> trajectory = {
      {10.000001, {0.0, 0.0, 0.0}}, {11.5, {1.0, 0.0, 0.0}}, {12.0, {1.0, 0.0, M_PI / 2}}};
  const std::vector<Relation> relations = {
      {10.000001, 11.5, {1.1, 0.0, 0.0}},            // t = 0.1, r = 0
      {11.5, 12.0, {0.0, 0.3, M_PI / 2 - 0.1}},      // t = 0.3, r = 0.1 rad
      {11.5, 99.0, {0.0, 0.0, 0.0}},                 // not in the trajectory
  };
  const RelationError error = ComputeRelationError(trajectory, relations);
  EXPECT_EQ(error.num_relations_used, 2u);
  EXPECT_EQ(error.num_relations_missing, 1u);
  EXPECT_NEAR(error.translation_meters.mean, 0.2, 1e-12);
  EXPECT_NEAR(error.translation_meters.stddev, std::sqrt(0.02), 1e-12);  // N - 1
  EXPECT_NEAR(error.translation_squared.mean, (0.01 + 0.09) / 2, 1e-12);
  EXPECT_NEAR(error.rotation_degrees.mean, 0.05 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(error.max_translation_meters, 0.3, 1e-12);
}

TEST(TrajectoryFillTest, ComposesOdometryFromTheLastAnchor) {
  const std::vector<Pose2d> odometry = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, M_PI / 2}};
  // Scan 1 was corrected to (1, 1) facing +y; scan 0 has no estimate.
  const std::vector<Pose2d> poses = {{}, {1, 1, M_PI / 2}, {}, {}};
  const std::vector<Pose2d> filled =
      FillPosesByOdometry({false, true, false, false}, poses, odometry);
  EXPECT_DOUBLE_EQ(filled[0].x, 0.0);  // before any anchor: odometry
  EXPECT_DOUBLE_EQ(filled[1].y, 1.0);
  // 1 m forward in the anchor's frame: +y in the map.
  EXPECT_NEAR(filled[2].x, 1.0, 1e-12);
  EXPECT_NEAR(filled[2].y, 2.0, 1e-12);
  EXPECT_NEAR(filled[3].x, 0.0, 1e-12);
  EXPECT_NEAR(filled[3].y, 2.0, 1e-12);
  EXPECT_NEAR(NormalizeAngle(filled[3].theta - M_PI), 0.0, 1e-12);
  EXPECT_THROW(FillPosesByOdometry({true}, poses, odometry), std::invalid_argument);
}

TEST(RelationErrorTest, ReadsFilesAndReportsBadLines) {
  const std::string trajectory = WriteTempFile("trajectory.txt", "# comment\n1.0 0 0 0\n2.0 1 0 0\n");
  const std::string relations = WriteTempFile("good.relations", "1.0 2.0 1 0 0 0 0 0\n");
  const RelationError error =
      ComputeRelationError(ReadTrajectory(trajectory), ReadRelations(relations));
  EXPECT_EQ(error.num_relations_used, 1u);
  EXPECT_NEAR(error.translation_meters.mean, 0.0, 1e-12);
  const std::string bad = WriteTempFile("bad.relations", "1.0 2.0 1 zero 0 0 0 0\n");
  try {
    ReadRelations(bad);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.relations:1"), std::string::npos) << e.what();
  }
}

TEST(CarmenLogTest, ParsesFlaserRobotLaserAndOdom) {
  const std::string log = WriteTempFile(
      "test.clf",
      "# comment\n"
      "PARAM robot_width 0.5\n"
      "ODOM 1.0 2.0 0.1 0 0 0 5.0 host 5.0\n"
      "FLASER 3 1.0 nan 2.5 0.5 0.6 0.7 0.5 0.6 0.7 5.25 host 5.25\n"
      "ROBOTLASER1 0 -1.5 3.0 1.5 30.0 0.01 0 3 1.0 2.0 3.0 0 0.1 0.2 0.3 0.0 0.0 0.0 0 0 "
      "0 0 0 6.5 host 6.5\n");
  const CarmenLog parsed = ReadCarmenLog(log);
  ASSERT_EQ(parsed.laser_readings.size(), 2u);
  EXPECT_EQ(parsed.num_odometry_lines, 1u);
  EXPECT_EQ(parsed.num_other_lines, 2u);
  const CarmenLaserReading& flaser = parsed.laser_readings[0];
  EXPECT_EQ(flaser.type, "FLASER");
  ASSERT_EQ(flaser.scan.ranges_meters.size(), 3u);
  EXPECT_TRUE(std::isnan(flaser.scan.ranges_meters[1]));
  EXPECT_DOUBLE_EQ(flaser.scan.timestamp_seconds, 5.25);
  EXPECT_DOUBLE_EQ(flaser.laser_pose.theta, 0.7);
  EXPECT_DOUBLE_EQ(flaser.scan.angle_min_radians, -M_PI / 2);
  EXPECT_DOUBLE_EQ(flaser.scan.angle_increment_radians, M_PI / 2);  // 3 beams span 180 deg
  const CarmenLaserReading& robot = parsed.laser_readings[1];
  EXPECT_DOUBLE_EQ(robot.scan.angle_min_radians, -1.5);
  EXPECT_DOUBLE_EQ(robot.scan.angle_increment_radians, 1.5);
  EXPECT_DOUBLE_EQ(robot.sensor_max_range_meters, 30.0);
  EXPECT_DOUBLE_EQ(robot.laser_pose.x, 0.1);
  EXPECT_DOUBLE_EQ(robot.scan.timestamp_seconds, 6.5);
}

TEST(CarmenLogTest, FlaserGeometryFollowsBeamCount) {
  RangeScan scan;
  scan.ranges_meters.assign(180, 1.0f);
  SetFlaserGeometry(&scan);
  EXPECT_NEAR(scan.angle_increment_radians, M_PI / 180, 1e-15);  // -90 .. +89 deg
  scan.ranges_meters.assign(361, 1.0f);
  SetFlaserGeometry(&scan);
  EXPECT_NEAR(scan.angle_increment_radians, M_PI / 360, 1e-15);  // -90 .. +90 deg
}

TEST(CarmenLogTest, MalformedLineNamesFileAndLine) {
  const std::string log = WriteTempFile("bad.clf", "ODOM 0 0 0 0 0 0 1 h 1\nFLASER 3 1.0 2.0\n");
  try {
    ReadCarmenLog(log);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.clf:2"), std::string::npos) << e.what();
  }
}

TEST(MapIoTest, WritesMapServerPgmAndYaml) {
  DenseGrid grid;
  grid.width = 2;
  grid.height = 2;
  grid.resolution_meters = 0.05;
  grid.origin_x_meters = -1.0;
  grid.origin_y_meters = 2.0;
  grid.occupancy = {100, 0, -1, 0};  // row 0 (lowest y) first
  grid.probabilities = {0.9f, 0.1f, -1.0f, 0.2f};
  WriteMapServerFiles(grid, ::testing::TempDir(), "map_io_test");
  std::ifstream pgm(::testing::TempDir() + "/map_io_test.pgm", std::ios::binary);
  std::string magic, comment, size, max_value;
  std::getline(pgm, magic);
  std::getline(pgm, comment);
  std::getline(pgm, size);
  std::getline(pgm, max_value);
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(size, "2 2");
  std::string pixels(4, '\0');
  pgm.read(&pixels[0], 4);
  // Top image row is the highest y: unknown, free; then occupied, free.
  EXPECT_EQ(static_cast<unsigned char>(pixels[0]), 205);
  EXPECT_EQ(static_cast<unsigned char>(pixels[1]), 254);
  EXPECT_EQ(static_cast<unsigned char>(pixels[2]), 0);
  EXPECT_EQ(static_cast<unsigned char>(pixels[3]), 254);
  std::ifstream yaml(::testing::TempDir() + "/map_io_test.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: map_io_test.pgm"), std::string::npos);
  EXPECT_NE(text.find("origin: [-1, 2, 0.0]"), std::string::npos);
  EXPECT_NE(text.find("resolution: 0.05"), std::string::npos);
}

}  // namespace
}  // namespace rl_slam::core
