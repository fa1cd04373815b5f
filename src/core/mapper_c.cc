#include "rl_slam/mapper_c.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rl_slam/core/byte_stream.h"
#include "rl_slam/core/map_posterior.h"
#include "rl_slam/core/mapper_options.h"
#include "rl_slam/core/rbpf_mapper.h"

namespace core = rl_slam::core;

struct rl_slam_mapper {
  explicit rl_slam_mapper(const core::MapperOptions& options) : mapper(options) {}
  core::RbpfMapper mapper;
  core::PosteriorChangeFilter posterior_filter;
  std::vector<core::CellCentre> occupied;  // of the last passed posterior
  // Of the last rl_slam_mapper_save_state, in its parts: rl_slam_mapper_copy_state lays them out in the caller's
  // buffer, so the filter's bytes are copied once.
  std::string saved_filter;
  std::string saved_change_filter;
};

namespace {

void WriteError(const std::string& message, char* error, size_t error_size) {
  if (error == nullptr || error_size == 0) return;
  const size_t length = std::min(message.size(), error_size - 1);
  std::memcpy(error, message.data(), length);
  error[length] = '\0';
}

// rl_slam_mapper_find_filter's kinds of state.
constexpr int kNotAState = 0;
constexpr int kFilterAlone = 1;
constexpr int kFilterAndChangeFilter = 2;

bool IsFilter(const char* bytes, size_t size) {
  return core::RbpfMapper::IsSavedState(std::string_view(bytes, size));
}

}  // namespace

extern "C" {

rl_slam_mapper* rl_slam_mapper_create(const char* const* names, const double* values, int count, char* error,
                                      size_t error_size) {
  try {
    core::MapperOptions options;
    for (int i = 0; i < count; ++i) core::SetNamedOption(names[i], values[i], &options);
    options.Validate();
    return new rl_slam_mapper(options);
  } catch (const std::exception& e) {
    WriteError(e.what(), error, error_size);
    return nullptr;
  }
}

void rl_slam_mapper_destroy(rl_slam_mapper* mapper) { delete mapper; }

const char* rl_slam_mapper_option_name(int i) {
  const std::vector<core::NamedOption>& options = core::NamedOptions();
  return i >= 0 && i < static_cast<int>(options.size()) ? options[i].name : nullptr;
}

int rl_slam_mapper_add_scan(rl_slam_mapper* mapper, double timestamp, double angle_min, double angle_increment,
                            const float* ranges, int num_ranges, double odom_x, double odom_y, double odom_theta) {
  try {
    core::RangeScan scan;
    scan.timestamp_seconds = timestamp;
    scan.angle_min_radians = angle_min;
    scan.angle_increment_radians = angle_increment;
    scan.ranges_meters.assign(ranges, ranges + std::max(num_ranges, 0));
    return static_cast<int>(mapper->mapper.AddScan(scan, core::Pose2d{odom_x, odom_y, odom_theta}));
  } catch (const std::exception&) {
    return -1;
  }
}

const char* rl_slam_mapper_status_name(int status) {
  if (status < 0 || status > static_cast<int>(core::AddScanStatus::kRejectedInvalidInput)) return "internal error";
  return core::ToString(static_cast<core::AddScanStatus>(status));
}

int rl_slam_mapper_relocalize(rl_slam_mapper* mapper, double x, double y, double theta) {
  const core::Pose2d pose{x, y, theta};
  if (!pose.IsFinite()) return -1;
  mapper->mapper.Relocalize(pose);
  return 0;
}

void rl_slam_mapper_reset(rl_slam_mapper* mapper) {
  mapper->mapper.Reset();
  mapper->posterior_filter.Reset();
  mapper->occupied.clear();
}

size_t rl_slam_mapper_save_state(rl_slam_mapper* mapper) {
  try {
    mapper->saved_filter = mapper->mapper.SaveState();
    core::ByteWriter change_filter;
    mapper->posterior_filter.Save(&change_filter);
    mapper->saved_change_filter = change_filter.Release();
    return sizeof(uint64_t) + mapper->saved_filter.size() + mapper->saved_change_filter.size();
  } catch (const std::exception&) {
    mapper->saved_filter.clear();
    mapper->saved_change_filter.clear();
    return 0;
  }
}

void rl_slam_mapper_copy_state(const rl_slam_mapper* mapper, char* bytes, size_t capacity) {
  // The layout of ByteWriter::PutString(filter) followed by the change filter (rl_slam_mapper_find_filter).
  const uint64_t filter_length = mapper->saved_filter.size();
  const std::string_view parts[] = {
      std::string_view(reinterpret_cast<const char*>(&filter_length), sizeof(filter_length)),
      mapper->saved_filter, mapper->saved_change_filter};
  size_t written = 0;
  for (const std::string_view part : parts) {
    const size_t length = std::min(capacity - written, part.size());
    std::memcpy(bytes + written, part.data(), length);
    written += length;
  }
}

int rl_slam_mapper_load_state(rl_slam_mapper* mapper, const char* bytes, size_t size, char* error,
                              size_t error_size) {
  try {
    size_t filter_offset = 0, filter_length = 0;
    const int kind = rl_slam_mapper_find_filter(bytes, size, &filter_offset, &filter_length);
    if (kind == kNotAState) throw std::runtime_error("not a saved mapper state");
    core::PosteriorChangeFilter posterior_filter;  // none in a filter alone: the next posterior passes
    if (kind == kFilterAndChangeFilter) {
      const size_t end = filter_offset + filter_length;
      core::ByteReader in(std::string_view(bytes + end, size - end));
      posterior_filter.Load(&in);
      if (in.Remaining() != 0) throw std::runtime_error("damaged mapper state (trailing bytes)");
    }
    mapper->mapper.LoadState(std::string_view(bytes + filter_offset, filter_length));
    mapper->posterior_filter = std::move(posterior_filter);
  } catch (const std::exception& e) {
    WriteError(e.what(), error, error_size);
    return -1;
  }
  mapper->occupied.clear();
  return 0;
}

int rl_slam_mapper_find_filter(const char* bytes, size_t size, size_t* offset, size_t* length) {
  if (bytes == nullptr) return kNotAState;
  if (IsFilter(bytes, size)) {
    *offset = 0;
    *length = size;
    return kFilterAlone;
  }
  // rl_slam_mapper_save_state's layout: the filter as ByteWriter::PutString writes it (its length first), then
  // the change filter.
  uint64_t filter_length = 0;
  if (size < sizeof(filter_length)) return kNotAState;
  std::memcpy(&filter_length, bytes, sizeof(filter_length));
  if (filter_length > size - sizeof(filter_length) || !IsFilter(bytes + sizeof(filter_length), filter_length)) {
    return kNotAState;
  }
  *offset = sizeof(filter_length);
  *length = filter_length;
  return kFilterAndChangeFilter;
}

void rl_slam_mapper_best_pose(const rl_slam_mapper* mapper, double* pose) {
  const core::Pose2d best = mapper->mapper.BestPose();
  pose[0] = best.x;
  pose[1] = best.y;
  pose[2] = best.theta;
}

long long rl_slam_mapper_scans_integrated(const rl_slam_mapper* mapper) {
  return mapper->mapper.num_scans_integrated();
}

int rl_slam_mapper_update_posterior(rl_slam_mapper* mapper, double confidence_threshold,
                                    double occupied_change_threshold, double* confidence, int* num_occupied) {
  try {
    const core::GridMap& best_map = mapper->mapper.BestMap();
    const double map_confidence = best_map.MapConfidence();
    const core::DenseGrid grid = best_map.ToDenseGrid();
    if (!mapper->posterior_filter.Passes(grid, map_confidence, confidence_threshold, occupied_change_threshold)) {
      return 0;
    }
    mapper->occupied = core::OccupiedCellCentres(grid);
    *confidence = map_confidence;
    *num_occupied = static_cast<int>(mapper->occupied.size());
    return 1;
  } catch (const std::exception&) {
    return -1;
  }
}

void rl_slam_mapper_copy_occupied(const rl_slam_mapper* mapper, double* xy, int capacity) {
  const size_t count = std::min(mapper->occupied.size(), static_cast<size_t>(std::max(capacity, 0)));
  for (size_t i = 0; i < count; ++i) {
    xy[2 * i] = mapper->occupied[i].x;
    xy[2 * i + 1] = mapper->occupied[i].y;
  }
}

}  // extern "C"
