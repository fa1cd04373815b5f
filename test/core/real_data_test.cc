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
#include "test_helpers.h"

namespace rl_slam::core {
namespace {

// Pose of every scan: integrated ones from the trajectory, the others by
// odometry from the last integrated scan (what rbpf_offline writes).
std::vector<TimedPose> PosesOfAllScans(const CarmenLog& log,
                                       const std::vector<TrajectoryPose>& trajectory) {
  std::vector<TimedPose> poses;
  size_t next = 0;
  int anchor = -1;
  Pose2d anchor_pose;
  for (size_t i = 0; i < log.laser_readings.size(); ++i) {
    const CarmenLaserReading& reading = log.laser_readings[i];
    if (next < trajectory.size() && trajectory[next].scan_sequence == static_cast<int64_t>(i)) {
      anchor = static_cast<int>(i);
      anchor_pose = trajectory[next++].pose;
      poses.push_back({reading.scan.timestamp_seconds, anchor_pose});
    } else if (anchor < 0) {
      poses.push_back({reading.scan.timestamp_seconds, reading.laser_pose});
    } else {
      poses.push_back({reading.scan.timestamp_seconds,
                       Compose(anchor_pose, Between(log.laser_readings[anchor].laser_pose,
                                                    reading.laser_pose))});
    }
  }
  return poses;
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
  std::vector<TrajectoryPose> online = mapper.OnlineTrajectory();
  const RelationError online_error = ComputeRelationError(PosesOfAllScans(log, online), relations);
  ASSERT_EQ(final_error.num_relations_missing, 0u);
  RecordProperty("odometry_error_m", std::to_string(odometry_error.translation_meters.mean));
  RecordProperty("final_error_m", std::to_string(final_error.translation_meters.mean));
  EXPECT_GT(odometry_error.translation_meters.mean, 0.12);
  EXPECT_LT(final_error.translation_meters.mean, 0.4 * odometry_error.translation_meters.mean);
  EXPECT_LT(final_error.translation_meters.mean, 0.06);
  EXPECT_LT(online_error.translation_meters.mean, 0.6 * odometry_error.translation_meters.mean);
  EXPECT_LT(final_error.rotation_degrees.mean, 0.5 * odometry_error.rotation_degrees.mean);
  const MapperStats stats = mapper.Stats();
  EXPECT_GT(stats.map_confidence, 0.8);
  // Bounded memory: tiles out of view stay shared between particles.
  const size_t best_map_tiles = mapper.BestMap().NumAllocatedTiles();
  RecordProperty("tiles_all_particles", std::to_string(stats.num_allocated_tiles));
  RecordProperty("tiles_best_map", std::to_string(best_map_tiles));
  EXPECT_LT(stats.num_allocated_tiles, options.num_particles / 4 * best_map_tiles);
}

}  // namespace
}  // namespace rl_slam::core
