#ifndef RL_SLAM_TEST_CORE_TEST_HELPERS_H_
#define RL_SLAM_TEST_CORE_TEST_HELPERS_H_

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rl_slam/core/pose2d.h"
#include "rl_slam/core/range_scan.h"

namespace rl_slam::core::testing {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// An asymmetric 10 m x 7 m room with a few obstacles, so that every pose in
// it is well constrained for scan matching.
inline std::vector<Segment> SyntheticRoom() {
  std::vector<Segment> walls;
  auto box = [&](double x0, double y0, double x1, double y1) {
    walls.push_back({{x0, y0}, {x1, y0}});
    walls.push_back({{x1, y0}, {x1, y1}});
    walls.push_back({{x1, y1}, {x0, y1}});
    walls.push_back({{x0, y1}, {x0, y0}});
  };
  box(-2.0, -2.0, 8.0, 5.0);
  box(1.0, 1.0, 1.6, 1.4);
  box(5.0, -0.5, 5.3, 2.5);
  walls.push_back({{-2.0, 3.5}, {0.0, 5.0}});  // a diagonal corner
  box(3.0, 3.6, 3.8, 4.2);
  return walls;
}

// Ray-casts the room from a laser pose: 181 beams over 180 degrees.
inline RangeScan SimulateScan(const std::vector<Segment>& walls, const Pose2d& laser_pose,
                              double timestamp_seconds, double max_range = 20.0) {
  RangeScan scan;
  scan.timestamp_seconds = timestamp_seconds;
  scan.angle_min_radians = -M_PI / 2.0;
  scan.angle_increment_radians = M_PI / 180.0;
  for (int i = 0; i < 181; ++i) {
    const double angle = laser_pose.theta + scan.angle_min_radians + i * scan.angle_increment_radians;
    const Eigen::Vector2d origin(laser_pose.x, laser_pose.y);
    const Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
    double nearest = std::numeric_limits<double>::infinity();
    for (const Segment& wall : walls) {
      const Eigen::Vector2d edge = wall.b - wall.a;
      const double denominator = direction.x() * edge.y() - direction.y() * edge.x();
      if (std::abs(denominator) < 1e-12) continue;
      const Eigen::Vector2d to_a = wall.a - origin;
      const double t = (to_a.x() * edge.y() - to_a.y() * edge.x()) / denominator;
      const double u = (to_a.x() * direction.y() - to_a.y() * direction.x()) / denominator;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) nearest = std::min(nearest, t);
    }
    scan.ranges_meters.push_back(nearest <= max_range ? static_cast<float>(nearest)
                                                      : std::numeric_limits<float>::infinity());
  }
  return scan;
}

// Directory of this test's data files (sources are compiled by absolute path).
inline std::string TestDataDirectory() {
  const std::string file = __FILE__;
  return file.substr(0, file.find_last_of('/')) + "/data";
}

}  // namespace rl_slam::core::testing

#endif  // RL_SLAM_TEST_CORE_TEST_HELPERS_H_
