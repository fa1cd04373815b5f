#ifndef RL_SLAM_CORE_RANGE_SCAN_H_
#define RL_SLAM_CORE_RANGE_SCAN_H_

#include <vector>

namespace rl_slam::core {

// One planar laser scan in the laser's own frame (x forward, y left).
// Beam i points at angle_min_radians + i * angle_increment_radians.
// Readings that are NaN, infinite, non-positive, below the mapper's
// min_range_meters or above its max_range_meters are ignored beam by beam.
struct RangeScan {
  double timestamp_seconds = 0.0;
  double angle_min_radians = 0.0;
  double angle_increment_radians = 0.0;
  std::vector<float> ranges_meters;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_RANGE_SCAN_H_
