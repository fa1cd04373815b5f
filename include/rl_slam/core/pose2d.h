#ifndef RL_SLAM_CORE_POSE2D_H_
#define RL_SLAM_CORE_POSE2D_H_

#include <cmath>

namespace rl_slam::core {

// Wraps an angle to [-pi, pi).
inline double NormalizeAngle(double angle_radians) {
  const double two_pi = 2.0 * M_PI;
  double wrapped = std::fmod(angle_radians + M_PI, two_pi);
  if (wrapped < 0.0) wrapped += two_pi;
  return wrapped - M_PI;
}

// A planar rigid transform / pose: translation in metres, heading in radians.
struct Pose2d {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  bool IsFinite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta);
  }
};

// a ⊕ b: b expressed in a's frame, returned in a's parent frame.
inline Pose2d Compose(const Pose2d& a, const Pose2d& b) {
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
          NormalizeAngle(a.theta + b.theta)};
}

// a⁻¹ ⊕ b: the pose of b expressed in the frame of a.
inline Pose2d Between(const Pose2d& a, const Pose2d& b) {
  const double c = std::cos(a.theta);
  const double s = std::sin(a.theta);
  const double dx = b.x - a.x;
  const double dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, NormalizeAngle(b.theta - a.theta)};
}

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_POSE2D_H_
