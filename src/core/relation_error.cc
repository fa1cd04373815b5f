#include "rl_slam/core/relation_error.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace rl_slam::core {
namespace {

int64_t MicrosecondKey(double timestamp_seconds) {
  return static_cast<int64_t>(std::llround(timestamp_seconds * 1e6));
}

// Calls parse(values, where) for each non-comment line with its numbers.
template <typename Parse>
void ForEachNumericLine(const std::string& path, size_t min_fields, Parse parse) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open");
  std::string line;
  size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream stream(line);
    std::vector<double> values;
    double value = 0.0;
    while (stream >> value) values.push_back(value);
    const std::string where = path + ":" + std::to_string(line_number);
    if (!stream.eof() || values.size() < min_fields) {
      throw std::runtime_error(where + ": expected at least " + std::to_string(min_fields) +
                               " numbers");
    }
    parse(values);
  }
}

MeanStd Summarize(const std::vector<double>& values) {
  MeanStd result;
  if (values.empty()) return result;
  double sum = 0.0;
  for (double v : values) sum += v;
  result.mean = sum / values.size();
  if (values.size() < 2) return result;
  double squares = 0.0;
  for (double v : values) squares += (v - result.mean) * (v - result.mean);
  result.stddev = std::sqrt(squares / (values.size() - 1));
  return result;
}

}  // namespace

std::vector<TimedPose> ReadTrajectory(const std::string& path) {
  std::vector<TimedPose> trajectory;
  ForEachNumericLine(path, 4, [&](const std::vector<double>& v) {
    trajectory.push_back({v[0], {v[1], v[2], v[3]}});
  });
  return trajectory;
}

std::vector<Relation> ReadRelations(const std::string& path) {
  std::vector<Relation> relations;
  ForEachNumericLine(path, 8, [&](const std::vector<double>& v) {
    relations.push_back({v[0], v[1], {v[2], v[3], v[7]}});
  });
  return relations;
}

RelationError ComputeRelationError(const std::vector<TimedPose>& trajectory,
                                   const std::vector<Relation>& relations) {
  std::unordered_map<int64_t, Pose2d> pose_at;
  for (const TimedPose& timed : trajectory) {
    pose_at.emplace(MicrosecondKey(timed.timestamp_seconds), timed.pose);
  }
  std::vector<double> translation, translation_sq, rotation, rotation_sq;
  RelationError error;
  for (const Relation& relation : relations) {
    const auto first = pose_at.find(MicrosecondKey(relation.timestamp1_seconds));
    const auto second = pose_at.find(MicrosecondKey(relation.timestamp2_seconds));
    if (first == pose_at.end() || second == pose_at.end()) {
      ++error.num_relations_missing;
      continue;
    }
    const Pose2d estimated = Between(first->second, second->second);
    const double t = std::hypot(estimated.x - relation.delta.x, estimated.y - relation.delta.y);
    const double r =
        std::abs(NormalizeAngle(estimated.theta - relation.delta.theta)) * 180.0 / M_PI;
    translation.push_back(t);
    translation_sq.push_back(t * t);
    rotation.push_back(r);
    rotation_sq.push_back(r * r);
    error.max_translation_meters = std::max(error.max_translation_meters, t);
  }
  error.num_relations_used = translation.size();
  error.translation_meters = Summarize(translation);
  error.translation_squared = Summarize(translation_sq);
  error.rotation_degrees = Summarize(rotation);
  error.rotation_squared = Summarize(rotation_sq);
  return error;
}

}  // namespace rl_slam::core
