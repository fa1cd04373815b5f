#ifndef RL_SLAM_CORE_SCAN_MATCHER_H_
#define RL_SLAM_CORE_SCAN_MATCHER_H_

#include <vector>

#include <Eigen/Core>

#include "rl_slam/core/grid_map.h"
#include "rl_slam/core/mapper_options.h"
#include "rl_slam/core/pose2d.h"

namespace rl_slam::core {

// The beams a scan matcher uses, in the laser frame: each end point and the
// point sqrt(2) cells before it along the beam, which must not be occupied
// for a cell to count as the beam's hit (a wall seen from the wrong side is
// no match).
struct MatchPoints {
  std::vector<Eigen::Vector2d> end_points;
  std::vector<Eigen::Vector2d> free_points;
};

struct ScoreAndLikelihood {
  double score = 0.0;           // sum of exp(-d^2 / score_sigma)
  double log_likelihood = 0.0;  // sum of -d^2 / likelihood_sigma, or the
                                // null term for beams with no match
  int num_matched = 0;
};

struct MatchResult {
  Pose2d pose;         // the optimum, or the initial pose if not accepted
  double score = 0.0;  // at the optimum
  bool accepted = false;  // score > minimum_score
};

// GMapping's scan matcher, written from its description: the correspondence
// of a beam is the occupied cell of a (2k+1)^2 window around its end point
// whose mean hit position is closest; optimisation is hill climbing in x, y
// and theta with step halving. Stateless: safe to share between threads.
class ScanMatcher {
 public:
  // Log-likelihood of a beam with no correspondence, before 1/likelihood_sigma.
  static constexpr double kNullLikelihood = -0.5;

  explicit ScanMatcher(const ScanMatcherOptions& options);

  // Every (beam_skip+1)-th beam with a finite positive range; callers mark
  // the beams they do not want matched (e.g. beyond max usable range) NaN.
  static MatchPoints MakeMatchPoints(const std::vector<double>& beam_angles_radians,
                                     const std::vector<double>& ranges_meters,
                                     double resolution_meters, int beam_skip);

  double Score(const GridMap& map, const Pose2d& laser_pose, const MatchPoints& points) const;
  ScoreAndLikelihood Evaluate(const GridMap& map, const Pose2d& laser_pose,
                              const MatchPoints& points) const;
  MatchResult Optimize(const GridMap& map, const Pose2d& initial_pose,
                       const MatchPoints& points) const;

 private:
  // Squared distance from the end point to its correspondence, or a negative
  // value if it has none.
  double CorrespondenceDistanceSquared(const GridMap& map, const Eigen::Vector2d& end_point,
                                       const Eigen::Vector2d& free_point) const;

  ScanMatcherOptions options_;
  double inverse_score_sigma_;
  double inverse_likelihood_sigma_;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_SCAN_MATCHER_H_
