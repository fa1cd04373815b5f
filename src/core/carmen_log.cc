#include "rl_slam/core/carmen_log.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rl_slam::core {
namespace {

class LineTokens {
 public:
  LineTokens(const std::string& line, const std::string& where) : stream_(line), where_(where) {}

  double NextDouble(const char* field) {
    std::string token;
    if (!(stream_ >> token)) Fail(std::string("missing field ") + field);
    size_t consumed = 0;
    double value = 0.0;
    try {
      value = std::stod(token, &consumed);
    } catch (const std::exception&) {
      consumed = 0;
    }
    // "nan"/"inf" readings are kept: the mapper ignores them per beam.
    if (consumed != token.size()) Fail(std::string("bad number '") + token + "' for " + field);
    return value;
  }

  int NextCount(const char* field) {
    const double value = NextDouble(field);
    if (!(value >= 0.0 && value <= 100000.0) || value != std::floor(value)) {
      Fail(std::string("bad count for ") + field);
    }
    return static_cast<int>(value);
  }

  [[noreturn]] void Fail(const std::string& reason) const {
    throw std::runtime_error(where_ + ": " + reason);
  }

 private:
  std::istringstream stream_;
  std::string where_;
};

void ReadRanges(LineTokens* tokens, int count, RangeScan* scan) {
  scan->ranges_meters.resize(count);
  for (int i = 0; i < count; ++i) {
    scan->ranges_meters[i] = static_cast<float>(tokens->NextDouble("range"));
  }
}

Pose2d ReadPose(LineTokens* tokens) {
  Pose2d pose;
  pose.x = tokens->NextDouble("x");
  pose.y = tokens->NextDouble("y");
  pose.theta = tokens->NextDouble("theta");
  return pose;
}

CarmenLaserReading ParseFlaser(LineTokens* tokens) {
  CarmenLaserReading reading;
  reading.type = "FLASER";
  ReadRanges(tokens, tokens->NextCount("num_readings"), &reading.scan);
  if (reading.scan.ranges_meters.empty()) tokens->Fail("FLASER with no readings");
  SetFlaserGeometry(&reading.scan);
  reading.laser_pose = ReadPose(tokens);
  ReadPose(tokens);  // robot odometry pose: the laser pose is what we need
  reading.scan.timestamp_seconds = tokens->NextDouble("ipc_timestamp");
  return reading;
}

CarmenLaserReading ParseRobotLaser(LineTokens* tokens) {
  CarmenLaserReading reading;
  reading.type = "ROBOTLASER1";
  tokens->NextDouble("laser_type");
  reading.scan.angle_min_radians = tokens->NextDouble("start_angle");
  tokens->NextDouble("fov");
  reading.scan.angle_increment_radians = tokens->NextDouble("angular_resolution");
  reading.sensor_max_range_meters = tokens->NextDouble("max_range");
  tokens->NextDouble("accuracy");
  tokens->NextDouble("remission_mode");
  ReadRanges(tokens, tokens->NextCount("num_readings"), &reading.scan);
  const int num_remissions = tokens->NextCount("num_remissions");
  for (int i = 0; i < num_remissions; ++i) tokens->NextDouble("remission");
  reading.laser_pose = ReadPose(tokens);
  ReadPose(tokens);  // robot pose
  for (const char* field : {"tv", "rv", "forward_safety", "side_safety", "turn_axis"}) {
    tokens->NextDouble(field);
  }
  reading.scan.timestamp_seconds = tokens->NextDouble("ipc_timestamp");
  return reading;
}

}  // namespace

void SetFlaserGeometry(RangeScan* scan) {
  const size_t n = scan->ranges_meters.size();
  // 181/361 beams include both ends of the half circle, 180/360 only -90.
  const size_t steps = (n % 2 == 1) ? n - 1 : n;
  scan->angle_min_radians = -M_PI / 2.0;
  scan->angle_increment_radians = steps == 0 ? 0.0 : M_PI / static_cast<double>(steps);
}

CarmenLog ReadCarmenLog(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open");
  CarmenLog log;
  std::string line;
  size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    std::istringstream head(line);
    std::string type;
    head >> type;
    const std::string rest = line.substr(std::min(line.size(), line.find(type) + type.size()));
    LineTokens tokens(rest, path + ":" + std::to_string(line_number));
    if (type == "FLASER") {
      log.laser_readings.push_back(ParseFlaser(&tokens));
    } else if (type == "ROBOTLASER1") {
      log.laser_readings.push_back(ParseRobotLaser(&tokens));
    } else if (type == "ODOM") {
      ++log.num_odometry_lines;
    } else {
      ++log.num_other_lines;
    }
  }
  if (file.bad()) throw std::runtime_error(path + ": read error");
  return log;
}

}  // namespace rl_slam::core
