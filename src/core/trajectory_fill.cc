#include "rl_slam/core/trajectory_fill.h"

#include <stdexcept>

namespace rl_slam::core {

std::vector<Pose2d> FillPosesByOdometry(const std::vector<bool>& has_pose,
                                        const std::vector<Pose2d>& poses,
                                        const std::vector<Pose2d>& odometry) {
  if (has_pose.size() != odometry.size() || poses.size() != odometry.size()) {
    throw std::invalid_argument("FillPosesByOdometry: inputs differ in length");
  }
  std::vector<Pose2d> filled(odometry.size());
  int anchor = -1;
  for (size_t i = 0; i < odometry.size(); ++i) {
    if (has_pose[i]) {
      anchor = static_cast<int>(i);
      filled[i] = poses[i];
    } else if (anchor < 0) {
      filled[i] = odometry[i];
    } else {
      filled[i] = Compose(poses[anchor], Between(odometry[anchor], odometry[i]));
    }
  }
  return filled;
}

}  // namespace rl_slam::core
