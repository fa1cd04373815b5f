#include "rl_slam/core/scan_matcher.h"

#include <cmath>

namespace rl_slam::core {
namespace {

// Cells with more evidence of occupancy than of free space can match a beam.
bool CanMatch(const GridCell* cell) { return cell != nullptr && cell->log_odds > 0.0f; }

Eigen::Vector2d Transform(const Pose2d& pose, double cos_theta, double sin_theta,
                          const Eigen::Vector2d& point) {
  return {pose.x + cos_theta * point.x() - sin_theta * point.y(),
          pose.y + sin_theta * point.x() + cos_theta * point.y()};
}

}  // namespace

ScanMatcher::ScanMatcher(const ScanMatcherOptions& options)
    : options_(options),
      inverse_score_sigma_(1.0 / options.score_sigma),
      inverse_likelihood_sigma_(1.0 / options.likelihood_sigma) {
  options_.Validate();
}

MatchPoints ScanMatcher::MakeMatchPoints(const std::vector<double>& beam_angles_radians,
                                         const std::vector<double>& ranges_meters,
                                         double resolution_meters, int beam_skip) {
  const double free_offset = std::sqrt(2.0) * resolution_meters;
  MatchPoints points;
  for (size_t i = 0; i < ranges_meters.size(); i += beam_skip + 1) {
    const double range = ranges_meters[i];
    if (!std::isfinite(range) || range <= 0.0) continue;
    const Eigen::Vector2d direction(std::cos(beam_angles_radians[i]),
                                    std::sin(beam_angles_radians[i]));
    points.end_points.push_back(range * direction);
    points.free_points.push_back(std::max(0.0, range - free_offset) * direction);
  }
  return points;
}

double ScanMatcher::CorrespondenceDistanceSquared(const GridMap& map,
                                                  const Eigen::Vector2d& end_point,
                                                  const Eigen::Vector2d& free_point) const {
  const Eigen::Vector2i hit_cell = map.WorldToCell(end_point);
  const Eigen::Vector2i free_shift = map.WorldToCell(free_point) - hit_cell;
  const int k = options_.kernel_size;
  double best = -1.0;
  for (int dy = -k; dy <= k; ++dy) {
    for (int dx = -k; dx <= k; ++dx) {
      const int ix = hit_cell.x() + dx, iy = hit_cell.y() + dy;
      const GridCell* cell = map.FindCell(ix, iy);
      if (!CanMatch(cell)) continue;
      if (CanMatch(map.FindCell(ix + free_shift.x(), iy + free_shift.y()))) continue;
      const double distance_squared = (end_point - map.HitMean(*cell, ix, iy)).squaredNorm();
      if (best < 0.0 || distance_squared < best) best = distance_squared;
    }
  }
  return best;
}

double ScanMatcher::Score(const GridMap& map, const Pose2d& laser_pose,
                          const MatchPoints& points) const {
  const double c = std::cos(laser_pose.theta), s = std::sin(laser_pose.theta);
  double score = 0.0;
  for (size_t i = 0; i < points.end_points.size(); ++i) {
    const double d2 = CorrespondenceDistanceSquared(
        map, Transform(laser_pose, c, s, points.end_points[i]),
        Transform(laser_pose, c, s, points.free_points[i]));
    if (d2 >= 0.0) score += std::exp(-d2 * inverse_score_sigma_);
  }
  return score;
}

ScoreAndLikelihood ScanMatcher::Evaluate(const GridMap& map, const Pose2d& laser_pose,
                                         const MatchPoints& points) const {
  const double c = std::cos(laser_pose.theta), s = std::sin(laser_pose.theta);
  ScoreAndLikelihood result;
  for (size_t i = 0; i < points.end_points.size(); ++i) {
    const double d2 = CorrespondenceDistanceSquared(
        map, Transform(laser_pose, c, s, points.end_points[i]),
        Transform(laser_pose, c, s, points.free_points[i]));
    if (d2 >= 0.0) {
      result.score += std::exp(-d2 * inverse_score_sigma_);
      result.log_likelihood -= d2 * inverse_likelihood_sigma_;
      ++result.num_matched;
    } else {
      result.log_likelihood += kNullLikelihood * inverse_likelihood_sigma_;
    }
  }
  return result;
}

MatchResult ScanMatcher::Optimize(const GridMap& map, const Pose2d& initial_pose,
                                  const MatchPoints& points) const {
  Pose2d current = initial_pose;
  double current_score = Score(map, current, points);
  double linear_step = options_.linear_step_meters;
  double angular_step = options_.angular_step_radians;
  int refinements = 0;
  double previous_score = -1.0;
  do {
    if (previous_score >= current_score) {
      ++refinements;
      linear_step *= 0.5;
      angular_step *= 0.5;
    }
    previous_score = current_score;
    Pose2d best_neighbour = current;
    const Pose2d moves[6] = {{linear_step, 0, 0}, {-linear_step, 0, 0},
                             {0, linear_step, 0}, {0, -linear_step, 0},
                             {0, 0, angular_step}, {0, 0, -angular_step}};
    for (const Pose2d& move : moves) {
      const Pose2d candidate{current.x + move.x, current.y + move.y,
                             NormalizeAngle(current.theta + move.theta)};
      const double candidate_score = Score(map, candidate, points);
      if (candidate_score > current_score) {
        current_score = candidate_score;
        best_neighbour = candidate;
      }
    }
    current = best_neighbour;
  } while (current_score > previous_score || refinements < options_.iterations);

  MatchResult result;
  result.score = current_score;
  result.accepted = current_score > options_.minimum_score;
  result.pose = result.accepted ? current : initial_pose;
  return result;
}

}  // namespace rl_slam::core
