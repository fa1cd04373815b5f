#include "rl_slam/core/scan_matcher.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "test_helpers.h"

namespace rl_slam::core {
namespace {

MatchPoints PointsOf(const RangeScan& scan, double resolution) {
  std::vector<double> angles, ranges;
  for (size_t i = 0; i < scan.ranges_meters.size(); ++i) {
    angles.push_back(scan.angle_min_radians + i * scan.angle_increment_radians);
    ranges.push_back(scan.ranges_meters[i]);
  }
  return ScanMatcher::MakeMatchPoints(angles, ranges, resolution, 0);
}

// Maps the room from several known poses, as the mapper would.
GridMap MapRoom(const std::vector<testing::Segment>& room) {
  GridMap map(GridOptions{});
  for (const Pose2d& pose : {Pose2d{0.0, 0.0, 0.0}, Pose2d{0.5, 0.3, 1.6},
                             Pose2d{3.0, 1.0, 3.0}, Pose2d{1.0, 3.0, -1.2}}) {
    const RangeScan scan = testing::SimulateScan(room, pose, 0.0);
    std::vector<Eigen::Vector2d> end_points;
    std::vector<uint8_t> hits;
    for (size_t i = 0; i < scan.ranges_meters.size(); ++i) {
      if (!std::isfinite(scan.ranges_meters[i])) continue;
      const double angle = pose.theta + scan.angle_min_radians + i * scan.angle_increment_radians;
      end_points.emplace_back(pose.x + scan.ranges_meters[i] * std::cos(angle),
                              pose.y + scan.ranges_meters[i] * std::sin(angle));
      hits.push_back(1);
    }
    map.IntegrateRays({pose.x, pose.y}, end_points, hits);
  }
  return map;
}

TEST(ScanMatcherTest, RecoversPerturbedPose) {
  const auto room = testing::SyntheticRoom();
  const GridMap map = MapRoom(room);
  const Pose2d truth{1.2, 0.6, 0.4};
  const MatchPoints points = PointsOf(testing::SimulateScan(room, truth, 0.0), 0.05);
  const ScanMatcher matcher(ScanMatcherOptions{});
  // Offsets about twice what the motion model draws between two integrated
  // scans on real logs (a few cm, a few degrees).
  for (const Pose2d& offset : {Pose2d{0.08, -0.05, 0.05}, Pose2d{-0.06, 0.08, -0.06},
                               Pose2d{0.0, 0.1, 0.0}, Pose2d{0.0, 0.0, 0.12}}) {
    const Pose2d start{truth.x + offset.x, truth.y + offset.y, truth.theta + offset.theta};
    const MatchResult result = matcher.Optimize(map, start, points);
    ASSERT_TRUE(result.accepted);
    EXPECT_NEAR(result.pose.x, truth.x, 0.02);
    EXPECT_NEAR(result.pose.y, truth.y, 0.02);
    EXPECT_NEAR(result.pose.theta, truth.theta, 0.01);
    EXPECT_GT(result.score, matcher.Score(map, start, points));
  }
}

TEST(ScanMatcherTest, LikelihoodPeaksAtTruthAndCountsUnmatchedBeams) {
  const auto room = testing::SyntheticRoom();
  const GridMap map = MapRoom(room);
  const Pose2d truth{2.0, 2.0, -0.3};
  const MatchPoints points = PointsOf(testing::SimulateScan(room, truth, 0.0), 0.05);
  ScanMatcherOptions options;
  const ScanMatcher matcher(options);
  const ScoreAndLikelihood at_truth = matcher.Evaluate(map, truth, points);
  const ScoreAndLikelihood off = matcher.Evaluate(map, {2.1, 2.0, -0.3}, points);
  EXPECT_GT(at_truth.log_likelihood, off.log_likelihood);
  EXPECT_GT(at_truth.num_matched, static_cast<int>(0.85 * points.end_points.size()));

  const GridMap empty(GridOptions{});
  const ScoreAndLikelihood nothing = matcher.Evaluate(empty, truth, points);
  EXPECT_EQ(nothing.num_matched, 0);
  EXPECT_DOUBLE_EQ(nothing.score, 0.0);
  EXPECT_NEAR(nothing.log_likelihood,
              points.end_points.size() * ScanMatcher::kNullLikelihood / options.likelihood_sigma,
              1e-9);
}

TEST(ScanMatcherTest, MinimumScoreRejectsMatchAndKeepsInitialPose) {
  const auto room = testing::SyntheticRoom();
  const GridMap map = MapRoom(room);
  const Pose2d truth{1.2, 0.6, 0.4};
  const MatchPoints points = PointsOf(testing::SimulateScan(room, truth, 0.0), 0.05);
  ScanMatcherOptions options;
  options.minimum_score = 1e6;
  const Pose2d start{1.3, 0.6, 0.4};
  const MatchResult result = ScanMatcher(options).Optimize(map, start, points);
  EXPECT_FALSE(result.accepted);
  EXPECT_EQ(result.pose.x, start.x);
}

TEST(ScanMatcherTest, SkipsNonFiniteBeamsAndAppliesBeamSkip) {
  const MatchPoints points = ScanMatcher::MakeMatchPoints(
      {0.0, 0.1, 0.2, 0.3}, {1.0, std::nan(""), INFINITY, 2.0}, 0.05, 0);
  EXPECT_EQ(points.end_points.size(), 2u);
  const MatchPoints skipped =
      ScanMatcher::MakeMatchPoints({0.0, 0.1, 0.2, 0.3}, {1.0, 1.0, 1.0, 1.0}, 0.05, 1);
  EXPECT_EQ(skipped.end_points.size(), 2u);
  EXPECT_NEAR((points.end_points[0] - points.free_points[0]).norm(), std::sqrt(2.0) * 0.05,
              1e-12);
}

}  // namespace
}  // namespace rl_slam::core
