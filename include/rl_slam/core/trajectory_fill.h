#ifndef RL_SLAM_CORE_TRAJECTORY_FILL_H_
#define RL_SLAM_CORE_TRAJECTORY_FILL_H_

#include <vector>

#include "rl_slam/core/pose2d.h"

namespace rl_slam::core {

// A pose for every scan of a log, as rbpf_offline writes them: scan i with
// has_pose[i] keeps poses[i]; any other scan gets the pose of the last such
// scan before it composed with the odometry since; scans before the first
// get their odometry pose (the map frame is the odometry frame there).
// All three vectors have one entry per scan.
std::vector<Pose2d> FillPosesByOdometry(const std::vector<bool>& has_pose,
                                        const std::vector<Pose2d>& poses,
                                        const std::vector<Pose2d>& odometry);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_TRAJECTORY_FILL_H_
