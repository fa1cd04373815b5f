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
  const double end_x = end_point.x(), end_y = end_point.y();
  const Eigen::Vector2i hit_cell = map.WorldToCell(end_point);
  const Eigen::Vector2i free_shift = map.WorldToCell(free_point) - hit_cell;
  const int k = options_.kernel_size;
  constexpr int kMask = GridMap::kTileSize - 1;
  const int local_x = hit_cell.x() & kMask, local_y = hit_cell.y() & kMask;
  // Fast path: the whole window lies in one tile (most beams), so one
  // lookup serves all its cells.
  const bool window_in_one_tile =
      local_x >= k && local_y >= k && local_x + k <= kMask && local_y + k <= kMask;
  const GridCell* tile_cells = window_in_one_tile ? map.FindTileCells(hit_cell.x(), hit_cell.y())
                                                  : nullptr;
  if (window_in_one_tile && tile_cells == nullptr) return -1.0;  // unknown area
  double best = -1.0;
  for (int dy = -k; dy <= k; ++dy) {
    for (int dx = -k; dx <= k; ++dx) {
      const int ix = hit_cell.x() + dx, iy = hit_cell.y() + dy;
      const GridCell* cell =
          tile_cells != nullptr
              ? &tile_cells[((local_y + dy) << GridMap::kTileBits) + local_x + dx]
              : map.FindCell(ix, iy);
      if (!CanMatch(cell)) continue;
      const int free_x = local_x + dx + free_shift.x(), free_y = local_y + dy + free_shift.y();
      const bool free_in_tile = tile_cells != nullptr && free_x >= 0 && free_y >= 0 &&
                                free_x <= kMask && free_y <= kMask;
      const GridCell* free_cell =
          free_in_tile ? &tile_cells[(free_y << GridMap::kTileBits) + free_x]
                       : map.FindCell(ix + free_shift.x(), iy + free_shift.y());
      if (CanMatch(free_cell)) continue;
      // In scalars: Eigen's packed subtraction of the freshly built 2-vector stalled on store-to-load forwarding
      // (perf annotate: a third of this function's samples). The same result to the bit; README "mapper_node".
      const Eigen::Vector2d mean = map.HitMean(*cell, ix, iy);
      const double error_x = end_x - mean.x(), error_y = end_y - mean.y();
      const double distance_squared = error_x * error_x + error_y * error_y;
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
  // Index of the move that produced the current pose; its opposite leads
  // back to a pose known to score lower, so it is not evaluated again.
  int last_move = -1;
  do {
    if (previous_score >= current_score) {
      ++refinements;
      linear_step *= 0.5;
      angular_step *= 0.5;
      last_move = -1;
    }
    previous_score = current_score;
    Pose2d best_neighbour = current;
    int best_move = -1;
    // Opposite moves are paired: move ^ 1 undoes move.
    const Pose2d moves[6] = {{linear_step, 0, 0}, {-linear_step, 0, 0},
                             {0, linear_step, 0}, {0, -linear_step, 0},
                             {0, 0, angular_step}, {0, 0, -angular_step}};
    for (int m = 0; m < 6; ++m) {
      if (last_move >= 0 && m == (last_move ^ 1)) continue;
      const Pose2d candidate{current.x + moves[m].x, current.y + moves[m].y,
                             NormalizeAngle(current.theta + moves[m].theta)};
      const double candidate_score = Score(map, candidate, points);
      if (candidate_score > current_score) {
        current_score = candidate_score;
        best_neighbour = candidate;
        best_move = m;
      }
    }
    current = best_neighbour;
    last_move = best_move;
  } while (current_score > previous_score || refinements < options_.iterations);

  MatchResult result;
  result.score = current_score;
  result.accepted = current_score > options_.minimum_score;
  result.pose = result.accepted ? current : initial_pose;
  return result;
}

}  // namespace rl_slam::core
