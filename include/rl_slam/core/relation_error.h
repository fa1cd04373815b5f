#ifndef RL_SLAM_CORE_RELATION_ERROR_H_
#define RL_SLAM_CORE_RELATION_ERROR_H_

#include <cstddef>
#include <string>
#include <vector>

#include "rl_slam/core/pose2d.h"

namespace rl_slam::core {

struct TimedPose {
  double timestamp_seconds = 0.0;
  Pose2d pose;
};

// Ground truth of Kümmerle et al. 2009: the true pose at timestamp2 in the
// frame of the pose at timestamp1.
struct Relation {
  double timestamp1_seconds = 0.0;
  double timestamp2_seconds = 0.0;
  Pose2d delta;
};

struct MeanStd {
  double mean = 0.0;
  double stddev = 0.0;  // sample standard deviation (N - 1)
};

struct RelationError {
  size_t num_relations_used = 0;
  size_t num_relations_missing = 0;  // a timestamp absent from the trajectory
  MeanStd translation_meters;
  MeanStd translation_squared;
  MeanStd rotation_degrees;
  MeanStd rotation_squared;
  double max_translation_meters = 0.0;
};

// "timestamp x y theta" per line; '#' lines and blank lines skipped.
// Throws std::runtime_error("path:line: reason").
std::vector<TimedPose> ReadTrajectory(const std::string& path);
// "timestamp1 timestamp2 x y z roll pitch yaw" per line.
std::vector<Relation> ReadRelations(const std::string& path);

// The relation-based metric of shared/data/slam/README.md. Timestamps are
// matched to the microsecond (the logs' 6 decimals); if a trajectory repeats
// a timestamp, its first pose is used.
RelationError ComputeRelationError(const std::vector<TimedPose>& trajectory,
                                   const std::vector<Relation>& relations);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_RELATION_ERROR_H_
