// The mapper on 300 real scans of the Intel Research Lab log (every 3rd
// FLASER line of a 900-scan stretch, see data/intel_excerpt.clf), scored with
// the relation-based metric against the log's own ground-truth relations.

#include <algorithm>
#include <string>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "rl_slam/core/carmen_log.h"
#include "rl_slam/core/rbpf_mapper.h"
#include "rl_slam/core/relation_error.h"
#include "rl_slam/core/trajectory_fill.h"
#include "test_helpers.h"

namespace rl_slam::core {
namespace {

// Timed poses of every scan, as rbpf_offline writes them.
std::vector<TimedPose> PosesOfAllScans(const CarmenLog& log,
                                       const std::vector<TrajectoryPose>& trajectory) {
  const size_t n = log.laser_readings.size();
  std::vector<bool> has_pose(n, false);
  std::vector<Pose2d> poses(n), odometry(n);
  for (const TrajectoryPose& pose : trajectory) {
    has_pose[pose.scan_sequence] = true;
    poses[pose.scan_sequence] = pose.pose;
  }
  for (size_t i = 0; i < n; ++i) odometry[i] = log.laser_readings[i].laser_pose;
  const std::vector<Pose2d> filled = FillPosesByOdometry(has_pose, poses, odometry);
  std::vector<TimedPose> timed;
  for (size_t i = 0; i < n; ++i) {
    timed.push_back({log.laser_readings[i].scan.timestamp_seconds, filled[i]});
  }
  return timed;
}

TEST(RealDataTest, IntelExcerptErrorFarBelowOdometry) {
  const std::string data = testing::TestDataDirectory();
  const CarmenLog log = ReadCarmenLog(data + "/intel_excerpt.clf");
  const std::vector<Relation> relations = ReadRelations(data + "/intel_excerpt.relations");
  ASSERT_EQ(log.laser_readings.size(), 300u);
  ASSERT_GT(relations.size(), 50u);

  MapperOptions options;  // defaults, as rbpf_offline on the full log
  options.max_range_meters = 81.82;  // 81.83 m means "no return" in this log
  options.max_usable_range_meters = 81.82;
  RbpfMapper mapper(options);
  int integrated = 0;
  for (const CarmenLaserReading& reading : log.laser_readings) {
    integrated += IsIntegrated(mapper.AddScan(reading.scan, reading.laser_pose));
  }
  EXPECT_GT(integrated, 50);

  std::vector<TimedPose> odometry;
  for (const CarmenLaserReading& reading : log.laser_readings) {
    odometry.push_back({reading.scan.timestamp_seconds, reading.laser_pose});
  }
  const RelationError odometry_error = ComputeRelationError(odometry, relations);
  const RelationError final_error =
      ComputeRelationError(PosesOfAllScans(log, mapper.BestTrajectory()), relations);
  const RelationError online_error =
      ComputeRelationError(PosesOfAllScans(log, mapper.OnlineTrajectory()), relations);
  ASSERT_EQ(final_error.num_relations_missing, 0u);
  RecordProperty("odometry_error_m", std::to_string(odometry_error.translation_meters.mean));
  RecordProperty("final_error_m", std::to_string(final_error.translation_meters.mean));
  EXPECT_GT(odometry_error.translation_meters.mean, 0.12);
  EXPECT_LT(final_error.translation_meters.mean, 0.4 * odometry_error.translation_meters.mean);
  EXPECT_LT(final_error.translation_meters.mean, 0.04);
  EXPECT_LT(online_error.translation_meters.mean, 0.6 * odometry_error.translation_meters.mean);
  EXPECT_LT(final_error.rotation_degrees.mean, 0.5 * odometry_error.rotation_degrees.mean);
  const MapperStats stats = mapper.Stats();
  EXPECT_GT(stats.map_confidence, 0.8);
  // Bounded memory: resampled particles and unchanged tiles share storage.
  const size_t best_map_tiles = mapper.BestMap().NumAllocatedTiles();
  RecordProperty("tiles_all_particles", std::to_string(stats.num_allocated_tiles));
  RecordProperty("tiles_best_map", std::to_string(best_map_tiles));
  EXPECT_LT(stats.num_allocated_tiles, 0.75 * options.num_particles * best_map_tiles);
}

}  // namespace
}  // namespace rl_slam::core
