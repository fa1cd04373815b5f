#ifndef RL_SLAM_CORE_MOTION_MODEL_H_
#define RL_SLAM_CORE_MOTION_MODEL_H_

#include <random>

#include "rl_slam/core/mapper_options.h"
#include "rl_slam/core/pose2d.h"

namespace rl_slam::core {

// Standard deviations of the noise added to one odometry increment.
struct MotionNoise {
  double x_stddev = 0.0;
  double y_stddev = 0.0;
  double theta_stddev = 0.0;
};

// GMapping's odometry motion model: the increment between two odometry poses,
// expressed in the robot frame, is perturbed by independent Gaussians whose
// standard deviations grow with the translation and rotation of the increment,
// then composed onto the particle pose.
class MotionModel {
 public:
  explicit MotionModel(const MotionModelOptions& options);

  MotionNoise NoiseFor(const Pose2d& odometry_increment) const;

  // Samples the particle's new pose given the odometry poses before and after.
  Pose2d Sample(const Pose2d& particle_pose, const Pose2d& odometry_before,
                const Pose2d& odometry_after, std::mt19937_64& rng) const;

 private:
  MotionModelOptions options_;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_MOTION_MODEL_H_
