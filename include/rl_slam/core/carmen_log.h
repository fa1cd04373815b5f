#ifndef RL_SLAM_CORE_CARMEN_LOG_H_
#define RL_SLAM_CORE_CARMEN_LOG_H_

#include <cstddef>
#include <string>
#include <vector>

#include "rl_slam/core/pose2d.h"
#include "rl_slam/core/range_scan.h"

namespace rl_slam::core {

// One laser line of a CARMEN log, in file order.
struct CarmenLaserReading {
  RangeScan scan;     // timestamp = the line's ipc timestamp
  Pose2d laser_pose;  // the laser's pose in the odometry frame
  double sensor_max_range_meters = 0.0;  // ROBOTLASER1's field; 0 for FLASER
  std::string type;   // "FLASER" or "ROBOTLASER1"
};

struct CarmenLog {
  std::vector<CarmenLaserReading> laser_readings;
  size_t num_odometry_lines = 0;  // ODOM lines: counted; the laser lines
                                  // carry their own odometry
  size_t num_other_lines = 0;     // PARAM, comments and other messages
};

// Beam geometry CARMEN implies for an FLASER line (no FOV field): 180 degrees
// starting at -90 degrees; 180/360 beams stop one step short of +90.
void SetFlaserGeometry(RangeScan* scan);

// Reads FLASER, ROBOTLASER1 and ODOM lines. Throws std::runtime_error with
// "path:line: reason" on a malformed line or an unreadable file.
CarmenLog ReadCarmenLog(const std::string& path);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_CARMEN_LOG_H_
