#include "rl_slam/core/motion_model.h"

#include <cmath>

namespace rl_slam::core {

MotionModel::MotionModel(const MotionModelOptions& options) : options_(options) {
  options_.Validate();
}

MotionNoise MotionModel::NoiseFor(const Pose2d& increment) const {
  const double abs_x = std::abs(increment.x);
  const double abs_y = std::abs(increment.y);
  const double abs_theta = std::abs(increment.theta);
  const double translation = std::hypot(increment.x, increment.y);
  MotionNoise noise;
  noise.x_stddev = options_.srr * abs_x + options_.str * abs_theta + 0.3 * options_.srr * abs_y;
  noise.y_stddev = options_.srr * abs_y + options_.str * abs_theta + 0.3 * options_.srr * abs_x;
  noise.theta_stddev = options_.stt * abs_theta + options_.srt * translation;
  return noise;
}

Pose2d MotionModel::Sample(const Pose2d& particle_pose, const Pose2d& odometry_before,
                           const Pose2d& odometry_after, std::mt19937_64& rng) const {
  const Pose2d increment = Between(odometry_before, odometry_after);
  const MotionNoise noise = NoiseFor(increment);
  // Always draw three samples so the random stream does not depend on motion.
  std::normal_distribution<double> standard_normal(0.0, 1.0);
  const double noise_x = standard_normal(rng);
  const double noise_y = standard_normal(rng);
  const double noise_theta = standard_normal(rng);
  const Pose2d noisy_increment{increment.x + noise.x_stddev * noise_x,
                               increment.y + noise.y_stddev * noise_y,
                               increment.theta + noise.theta_stddev * noise_theta};
  return Compose(particle_pose, noisy_increment);
}

}  // namespace rl_slam::core
