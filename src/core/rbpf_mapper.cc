#include "rl_slam/core/rbpf_mapper.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include <Eigen/Dense>

#include "parallel_executor.h"
#include "rl_slam/core/byte_stream.h"
#include "rl_slam/core/particle_weights.h"

namespace rl_slam::core {

// One node per particle per integrated scan; resampling shares parents, so a
// particle's lineage is its chain of parents.
struct RbpfMapper::TrajectoryNode {
  TrajectoryPose pose;
  std::shared_ptr<TrajectoryNode> parent;

  TrajectoryNode(const TrajectoryPose& node_pose, std::shared_ptr<TrajectoryNode> node_parent)
      : pose(node_pose), parent(std::move(node_parent)) {}
  // Unlinks the chain iteratively: a recursive release of thousands of
  // nodes could overflow the stack.
  ~TrajectoryNode() {
    std::shared_ptr<TrajectoryNode> next = std::move(parent);
    while (next && next.use_count() == 1) next = std::move(next->parent);
  }
};

struct RbpfMapper::PreparedScan {
  MatchPoints match_points;
  std::vector<Eigen::Vector2d> map_end_points;  // laser frame
  std::vector<uint8_t> map_hits;
};

const char* ToString(AddScanStatus status) {
  switch (status) {
    case AddScanStatus::kIntegrated:
      return "integrated";
    case AddScanStatus::kIntegratedAfterReset:
      return "integrated after a reset (time went backwards)";
    case AddScanStatus::kBelowUpdateThresholds:
      return "below the update thresholds";
    case AddScanStatus::kNoUsableBeams:
      return "no usable beams";
    case AddScanStatus::kRejectedEmptyScan:
      return "rejected: empty scan";
    case AddScanStatus::kRejectedBeamCountChanged:
      return "rejected: beam count differs from the first scan";
    case AddScanStatus::kRejectedInvalidInput:
      return "rejected: non-finite or out-of-range (> 10 km) odometry, timestamp or beam angles";
  }
  return "unknown status";
}

namespace {

const MapperOptions& Validated(const MapperOptions& options) {
  options.Validate();
  return options;
}

// Options that shape the particles and their maps: a filter's state only fits a filter that has the same.
bool SameFilterShape(const MapperOptions& a, const MapperOptions& b) {
  return a.num_particles == b.num_particles && a.min_range_meters == b.min_range_meters &&
         a.max_range_meters == b.max_range_meters && a.max_usable_range_meters == b.max_usable_range_meters &&
         a.grid.resolution_meters == b.grid.resolution_meters && a.grid.hit_probability == b.grid.hit_probability &&
         a.grid.miss_probability == b.grid.miss_probability && a.grid.min_log_odds == b.grid.min_log_odds &&
         a.grid.max_log_odds == b.grid.max_log_odds && a.grid.occupied_probability == b.grid.occupied_probability;
}

int ResolveThreadCount(int requested) {
  if (requested > 0) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace

RbpfMapper::RbpfMapper(const MapperOptions& options)
    : options_(Validated(options)),
      motion_model_(options.motion),
      scan_matcher_(options.matcher),
      rng_(options.seed),
      executor_(std::make_unique<ParallelExecutor>(ResolveThreadCount(options.num_threads))) {}

RbpfMapper::~RbpfMapper() = default;

void RbpfMapper::UpdateTunableOptions(const MapperOptions& options) {
  options.Validate();
  if (!SameFilterShape(options, options_) || options.seed != options_.seed ||
      options.num_threads != options_.num_threads) {
    throw std::invalid_argument(
        "particles, seed, threads, grid and range options need a new mapper; only update thresholds, resampling, "
        "motion noise and scan matcher options change while mapping");
  }
  options_ = options;
  motion_model_ = MotionModel(options_.motion);
  scan_matcher_ = ScanMatcher(options_.matcher);
}

void RbpfMapper::Reset() {
  previous_segment_trajectory_ = BestTrajectory();
  particles_.clear();
  online_trajectory_.clear();
  has_first_scan_ = false;
  pending_relocalization_.reset();
  clock_may_restart_ = false;
  beam_count_ = 0;
  best_particle_ = 0;
  linear_distance_since_update_ = 0.0;
  angular_distance_since_update_ = 0.0;
  num_scans_integrated_ = 0;
  num_resamplings_ = 0;
  last_neff_ = 0.0;
  last_weight_entropy_ = 0.0;
  ++num_resets_;
}

void RbpfMapper::Relocalize(const Pose2d& laser_pose_in_map) {
  pending_relocalization_ = laser_pose_in_map;
}

RbpfMapper::PreparedScan RbpfMapper::PrepareScan(const RangeScan& scan) const {
  PreparedScan prepared;
  const size_t num_beams = scan.ranges_meters.size();
  std::vector<double> angles(num_beams), match_ranges(num_beams);
  for (size_t i = 0; i < num_beams; ++i) {
    angles[i] = scan.angle_min_radians + static_cast<double>(i) * scan.angle_increment_radians;
    const double range = scan.ranges_meters[i];
    match_ranges[i] = std::numeric_limits<double>::quiet_NaN();
    // NaN fails every comparison below, so it is dropped with the rest.
    if (!(range > 0.0 && range >= options_.min_range_meters &&
          range <= options_.max_range_meters)) {
      continue;
    }
    const Eigen::Vector2d direction(std::cos(angles[i]), std::sin(angles[i]));
    if (range <= options_.max_usable_range_meters) {
      match_ranges[i] = range;
      prepared.map_end_points.push_back(range * direction);
      prepared.map_hits.push_back(1);
    } else {
      // Too far to trust its end point, still evidence of free space.
      prepared.map_end_points.push_back(options_.max_usable_range_meters * direction);
      prepared.map_hits.push_back(0);
    }
  }
  prepared.match_points = ScanMatcher::MakeMatchPoints(
      angles, match_ranges, options_.grid.resolution_meters, options_.matcher.beam_skip);
  return prepared;
}

std::vector<double> RbpfMapper::NormalizedWeights() const {
  std::vector<double> log_weights;
  log_weights.reserve(particles_.size());
  for (const Particle& particle : particles_) log_weights.push_back(particle.log_weight);
  // gmapping's smoothing: the log-likelihood is divided by ogain * N.
  return NormalizeLogWeights(log_weights,
                             1.0 / (options_.observation_gain * particles_.size()));
}

void RbpfMapper::IntegrateIntoMaps(const PreparedScan& prepared) {
  executor_->ParallelFor(static_cast<int>(particles_.size()), [&](int i) {
    Particle& particle = particles_[i];
    const double c = std::cos(particle.pose.theta), s = std::sin(particle.pose.theta);
    std::vector<Eigen::Vector2d> world_end_points;
    world_end_points.reserve(prepared.map_end_points.size());
    for (const Eigen::Vector2d& point : prepared.map_end_points) {
      world_end_points.emplace_back(particle.pose.x + c * point.x() - s * point.y(),
                                    particle.pose.y + s * point.x() + c * point.y());
    }
    particle.map.IntegrateRays({particle.pose.x, particle.pose.y}, world_end_points,
                               prepared.map_hits);
  });
}

void RbpfMapper::AppendTrajectory(const RangeScan& scan) {
  for (Particle& particle : particles_) {
    TrajectoryPose pose{num_scans_received_ - 1, scan.timestamp_seconds, particle.pose};
    particle.trajectory = std::make_shared<TrajectoryNode>(pose, std::move(particle.trajectory));
  }
}

void RbpfMapper::SelectBestParticle() {
  best_particle_ = 0;
  for (size_t i = 1; i < particles_.size(); ++i) {
    if (particles_[i].total_log_weight > particles_[best_particle_].total_log_weight) {
      best_particle_ = static_cast<int>(i);
    }
  }
}

void RbpfMapper::ResampleIfNeeded(const std::vector<double>& weights) {
  const size_t n = particles_.size();
  if (last_neff_ >= options_.resample_threshold * static_cast<double>(n)) return;
  std::uniform_real_distribution<double> offset_distribution(0.0, 1.0);
  std::vector<Particle> resampled;
  resampled.reserve(n);
  for (int source : SystematicResampleIndices(weights, offset_distribution(rng_))) {
    resampled.push_back(particles_[source]);
    resampled.back().log_weight = 0.0;
  }
  particles_ = std::move(resampled);
  ++num_resamplings_;
}

AddScanStatus RbpfMapper::AddScan(const RangeScan& scan, const Pose2d& odom_pose) {
  ++num_scans_received_;
  if (scan.ranges_meters.empty()) return AddScanStatus::kRejectedEmptyScan;
  // Coordinates beyond kMaxOdometryMeters are treated as corrupt: cell
  // indices must fit an int and the dense block index must stay small.
  constexpr double kMaxOdometryMeters = 1e4;
  if (!odom_pose.IsFinite() || std::abs(odom_pose.x) > kMaxOdometryMeters ||
      std::abs(odom_pose.y) > kMaxOdometryMeters || !std::isfinite(scan.timestamp_seconds) ||
      !std::isfinite(scan.angle_min_radians) || !std::isfinite(scan.angle_increment_radians)) {
    return AddScanStatus::kRejectedInvalidInput;
  }
  if (has_first_scan_ && scan.ranges_meters.size() != beam_count_) {
    return AddScanStatus::kRejectedBeamCountChanged;
  }
  if (clock_may_restart_) {  // the first scan after LoadState: an input that started anew re-anchors, no reset
    clock_may_restart_ = false;
    if (scan.timestamp_seconds < newest_time_ - options_.backward_time_reset_seconds) {
      last_update_time_ = scan.timestamp_seconds - (newest_time_ - last_update_time_);
      newest_time_ = scan.timestamp_seconds;
      last_odom_pose_ = odom_pose;
    }
  }
  bool was_reset = false;
  if (has_first_scan_ &&
      scan.timestamp_seconds < newest_time_ - options_.backward_time_reset_seconds) {
    Reset();
    was_reset = true;
  }

  const PreparedScan prepared = PrepareScan(scan);
  const bool has_usable_beams = !prepared.map_end_points.empty();

  if (!has_first_scan_) {
    if (!has_usable_beams) return AddScanStatus::kNoUsableBeams;
    Particle first{pending_relocalization_.value_or(odom_pose), GridMap(options_.grid), 0.0, 0.0, nullptr};
    pending_relocalization_.reset();
    particles_.assign(1, first);
    IntegrateIntoMaps(prepared);
    particles_.resize(options_.num_particles, particles_[0]);  // all share one map
    AppendTrajectory(scan);
    has_first_scan_ = true;
    beam_count_ = scan.ranges_meters.size();
    last_odom_pose_ = odom_pose;
    last_update_time_ = newest_time_ = scan.timestamp_seconds;
    num_scans_integrated_ = 1;
    last_neff_ = options_.num_particles;
    best_particle_ = 0;
    online_trajectory_.push_back(particles_[0].trajectory->pose);
    return was_reset ? AddScanStatus::kIntegratedAfterReset : AddScanStatus::kIntegrated;
  }

  const bool relocalized = pending_relocalization_.has_value();
  if (relocalized) {
    for (Particle& particle : particles_) particle.pose = *pending_relocalization_;
    pending_relocalization_.reset();
  } else {
    // Motion on every accepted reading, as gmapping: the noise follows each
    // odometry increment. Drawn sequentially so the stream is thread-independent.
    for (Particle& particle : particles_) {
      particle.pose = motion_model_.Sample(particle.pose, last_odom_pose_, odom_pose, rng_);
    }
    const Pose2d increment = Between(last_odom_pose_, odom_pose);
    linear_distance_since_update_ += std::hypot(increment.x, increment.y);
    angular_distance_since_update_ += std::abs(increment.theta);
  }
  last_odom_pose_ = odom_pose;
  newest_time_ = std::max(newest_time_, scan.timestamp_seconds);
  if (!has_usable_beams) return AddScanStatus::kNoUsableBeams;

  const bool moved_enough = linear_distance_since_update_ >= options_.linear_update_meters ||
                            angular_distance_since_update_ >= options_.angular_update_radians;
  const bool waited_enough = options_.temporal_update_seconds >= 0.0 &&
                             scan.timestamp_seconds - last_update_time_ >
                                 options_.temporal_update_seconds;
  if (!moved_enough && !waited_enough && !relocalized) return AddScanStatus::kBelowUpdateThresholds;

  executor_->ParallelFor(static_cast<int>(particles_.size()), [&](int i) {
    Particle& particle = particles_[i];
    const MatchResult match =
        scan_matcher_.Optimize(particle.map, particle.pose, prepared.match_points);
    particle.pose = match.pose;
    const ScoreAndLikelihood evaluation =
        scan_matcher_.Evaluate(particle.map, particle.pose, prepared.match_points);
    particle.log_weight += evaluation.log_likelihood;
    particle.total_log_weight += evaluation.log_likelihood;
  });

  const std::vector<double> weights = NormalizedWeights();
  last_neff_ = EffectiveSampleSize(weights);
  last_weight_entropy_ = WeightEntropy(weights);

  // Mapping before resampling: duplicated particles then share the new tiles
  // instead of each copying them again.
  IntegrateIntoMaps(prepared);
  AppendTrajectory(scan);
  ResampleIfNeeded(weights);
  SelectBestParticle();
  online_trajectory_.push_back(particles_[best_particle_].trajectory->pose);

  linear_distance_since_update_ = 0.0;
  angular_distance_since_update_ = 0.0;
  last_update_time_ = scan.timestamp_seconds;
  ++num_scans_integrated_;
  return was_reset ? AddScanStatus::kIntegratedAfterReset : AddScanStatus::kIntegrated;
}

namespace {

constexpr char kStateMagic[8] = {'R', 'L', 'S', 'R', 'B', 'P', 'F', '\0'};
constexpr uint32_t kStateVersion = 1;

uint64_t Fnv1a(const char* data, size_t size) {
  uint64_t hash = 1469598103934665603ull;
  for (size_t i = 0; i < size; ++i) {
    hash ^= static_cast<unsigned char>(data[i]);
    hash *= 1099511628211ull;
  }
  return hash;
}

void PutTrajectory(const std::vector<TrajectoryPose>& trajectory, ByteWriter* out) {
  out->Put<uint64_t>(trajectory.size());
  out->PutBytes(trajectory.data(), trajectory.size() * sizeof(TrajectoryPose));
}

std::vector<TrajectoryPose> GetTrajectory(ByteReader* in) {
  std::vector<TrajectoryPose> trajectory(in->GetCount(sizeof(TrajectoryPose)));
  in->GetBytes(trajectory.data(), trajectory.size() * sizeof(TrajectoryPose));
  return trajectory;
}

}  // namespace

std::string RbpfMapper::SaveState() const {
  ByteWriter out;
  out.PutBytes(kStateMagic, sizeof(kStateMagic));
  out.Put(kStateVersion);
  const GridOptions& grid = options_.grid;
  out.Put<int32_t>(options_.num_particles);
  for (double value : {options_.min_range_meters, options_.max_range_meters, options_.max_usable_range_meters,
                       grid.resolution_meters, grid.hit_probability, grid.miss_probability, grid.min_log_odds,
                       grid.max_log_odds, grid.occupied_probability}) {
    out.Put(value);
  }
  std::ostringstream rng_text;
  rng_text << rng_;
  out.PutString(rng_text.str());
  out.Put<uint8_t>(has_first_scan_);
  out.Put<uint64_t>(beam_count_);
  out.Put(last_odom_pose_);
  out.Put<uint8_t>(pending_relocalization_.has_value());
  out.Put(pending_relocalization_.value_or(Pose2d{}));
  for (double value : {linear_distance_since_update_, angular_distance_since_update_, last_update_time_,
                       newest_time_, last_neff_, last_weight_entropy_}) {
    out.Put(value);
  }
  for (int64_t value : {num_scans_received_, num_scans_integrated_, num_resamplings_, num_resets_}) out.Put(value);
  out.Put<int32_t>(best_particle_);

  std::vector<const GridMap*> maps;
  for (const Particle& particle : particles_) maps.push_back(&particle.map);
  GridMap::SaveMaps(maps, &out);

  // Trajectory nodes once each, every parent before its children.
  std::unordered_map<const TrajectoryNode*, int32_t> node_indices;
  std::vector<const TrajectoryNode*> nodes;
  for (const Particle& particle : particles_) {
    std::vector<const TrajectoryNode*> unseen;
    for (const TrajectoryNode* node = particle.trajectory.get(); node != nullptr && !node_indices.count(node);
         node = node->parent.get()) {
      unseen.push_back(node);
    }
    for (auto it = unseen.rbegin(); it != unseen.rend(); ++it) {
      node_indices.emplace(*it, static_cast<int32_t>(nodes.size()));
      nodes.push_back(*it);
    }
  }
  auto index_of = [&](const TrajectoryNode* node) { return node == nullptr ? -1 : node_indices.at(node); };
  out.Put<uint64_t>(nodes.size());
  for (const TrajectoryNode* node : nodes) {
    out.Put(node->pose);
    out.Put<int32_t>(index_of(node->parent.get()));
  }
  out.Put<uint64_t>(particles_.size());
  for (const Particle& particle : particles_) {
    out.Put(particle.pose);
    out.Put(particle.log_weight);
    out.Put(particle.total_log_weight);
    out.Put<int32_t>(index_of(particle.trajectory.get()));
  }
  PutTrajectory(online_trajectory_, &out);
  PutTrajectory(previous_segment_trajectory_, &out);

  std::string bytes = out.Release();
  const uint64_t checksum = Fnv1a(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&checksum), sizeof(checksum));
  return bytes;
}

bool RbpfMapper::IsSavedState(std::string_view bytes) {
  return bytes.size() >= sizeof(kStateMagic) && std::memcmp(bytes.data(), kStateMagic, sizeof(kStateMagic)) == 0;
}

void RbpfMapper::LoadState(std::string_view state) {
  uint64_t checksum = 0;
  if (state.size() < sizeof(kStateMagic) + sizeof(checksum) || !IsSavedState(state)) {
    throw std::runtime_error("not a saved mapper state");
  }
  std::memcpy(&checksum, state.data() + state.size() - sizeof(checksum), sizeof(checksum));
  const std::string_view payload = state.substr(0, state.size() - sizeof(checksum));
  if (Fnv1a(payload.data(), payload.size()) != checksum) throw std::runtime_error("damaged mapper state");
  ByteReader in(payload);
  char magic[sizeof(kStateMagic)];
  in.GetBytes(magic, sizeof(magic));  // checked above
  const uint32_t version = in.Get<uint32_t>();
  if (version != kStateVersion) {
    throw std::runtime_error("mapper state of format " + std::to_string(version) + ", this mapper reads " +
                             std::to_string(kStateVersion));
  }
  MapperOptions saved = options_;
  saved.num_particles = in.Get<int32_t>();
  for (double* value : {&saved.min_range_meters, &saved.max_range_meters, &saved.max_usable_range_meters,
                        &saved.grid.resolution_meters, &saved.grid.hit_probability, &saved.grid.miss_probability,
                        &saved.grid.min_log_odds, &saved.grid.max_log_odds, &saved.grid.occupied_probability}) {
    *value = in.Get<double>();
  }
  if (!SameFilterShape(saved, options_)) {
    std::ostringstream message;
    message << "the mapper state is of a filter with other particle, grid or range options (particles "
            << saved.num_particles << ", delta " << saved.grid.resolution_meters << ", maxRange "
            << saved.max_range_meters << ", maxUrange " << saved.max_usable_range_meters << "; this one: "
            << options_.num_particles << ", " << options_.grid.resolution_meters << ", "
            << options_.max_range_meters << ", " << options_.max_usable_range_meters << ")";
    throw std::invalid_argument(message.str());
  }
  std::mt19937_64 rng;
  std::istringstream rng_text(in.GetString());
  if (!(rng_text >> rng)) throw std::runtime_error("damaged mapper state (random state)");
  const bool has_first_scan = in.Get<uint8_t>() != 0;
  const uint64_t beam_count = in.Get<uint64_t>();
  const Pose2d last_odom_pose = in.Get<Pose2d>();
  const bool relocalization_pending = in.Get<uint8_t>() != 0;
  const Pose2d relocalization = in.Get<Pose2d>();
  double distances_and_times[6];
  for (double& value : distances_and_times) value = in.Get<double>();
  int64_t counts[4];
  for (int64_t& value : counts) value = in.Get<int64_t>();
  const int32_t best_particle = in.Get<int32_t>();

  std::vector<GridMap> maps = GridMap::LoadMaps(options_.grid, &in);
  std::vector<std::shared_ptr<TrajectoryNode>> nodes(in.GetCount(sizeof(TrajectoryPose) + sizeof(int32_t)));
  auto node_at = [&](int32_t index, size_t limit) -> std::shared_ptr<TrajectoryNode> {
    if (index == -1) return nullptr;
    if (index < 0 || static_cast<size_t>(index) >= limit) throw std::runtime_error("damaged mapper state");
    return nodes[index];
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    const TrajectoryPose pose = in.Get<TrajectoryPose>();
    nodes[i] = std::make_shared<TrajectoryNode>(pose, node_at(in.Get<int32_t>(), i));  // parents come first
  }
  const size_t num_particles = in.GetCount(sizeof(Pose2d) + 2 * sizeof(double) + sizeof(int32_t));
  const size_t expected = has_first_scan ? static_cast<size_t>(options_.num_particles) : 0;
  if (num_particles != expected || maps.size() != num_particles ||
      (num_particles > 0 && (best_particle < 0 || static_cast<size_t>(best_particle) >= num_particles))) {
    throw std::runtime_error("damaged mapper state (particles)");
  }
  std::vector<Particle> particles;
  for (size_t i = 0; i < num_particles; ++i) {
    const Pose2d pose = in.Get<Pose2d>();
    const double log_weight = in.Get<double>();
    const double total_log_weight = in.Get<double>();
    particles.push_back({pose, std::move(maps[i]), log_weight, total_log_weight,
                         node_at(in.Get<int32_t>(), nodes.size())});
  }
  std::vector<TrajectoryPose> online_trajectory = GetTrajectory(&in);
  std::vector<TrajectoryPose> previous_segment_trajectory = GetTrajectory(&in);
  if (in.Remaining() != 0) throw std::runtime_error("damaged mapper state (trailing bytes)");

  rng_ = rng;
  has_first_scan_ = has_first_scan;
  beam_count_ = beam_count;
  last_odom_pose_ = last_odom_pose;
  pending_relocalization_.reset();
  if (relocalization_pending) pending_relocalization_ = relocalization;
  linear_distance_since_update_ = distances_and_times[0];
  angular_distance_since_update_ = distances_and_times[1];
  last_update_time_ = distances_and_times[2];
  newest_time_ = distances_and_times[3];
  last_neff_ = distances_and_times[4];
  last_weight_entropy_ = distances_and_times[5];
  num_scans_received_ = counts[0];
  num_scans_integrated_ = counts[1];
  num_resamplings_ = counts[2];
  num_resets_ = counts[3];
  best_particle_ = best_particle;
  particles_ = std::move(particles);
  online_trajectory_ = std::move(online_trajectory);
  previous_segment_trajectory_ = std::move(previous_segment_trajectory);
  clock_may_restart_ = true;
}

const GridMap& RbpfMapper::BestMap() const {
  static const GridMap kEmptyMap{GridOptions{}};
  if (particles_.empty()) return kEmptyMap;
  return particles_[best_particle_].map;
}

Pose2d RbpfMapper::BestPose() const {
  if (particles_.empty()) return {};
  return particles_[best_particle_].pose;
}

std::vector<TrajectoryPose> RbpfMapper::BestTrajectory() const {
  std::vector<TrajectoryPose> trajectory;
  if (particles_.empty()) return trajectory;
  for (const TrajectoryNode* node = particles_[best_particle_].trajectory.get(); node != nullptr;
       node = node->parent.get()) {
    trajectory.push_back(node->pose);
  }
  std::reverse(trajectory.begin(), trajectory.end());
  return trajectory;
}

MapperStats RbpfMapper::Stats() const {
  MapperStats stats;
  stats.num_particles = options_.num_particles;
  stats.num_scans_received = num_scans_received_;
  stats.num_scans_integrated = num_scans_integrated_;
  stats.num_resamplings = num_resamplings_;
  stats.num_resets = num_resets_;
  stats.effective_sample_size = last_neff_;
  stats.best_particle = best_particle_;
  stats.best_pose = BestPose();
  stats.map_confidence = BestMap().MapConfidence();
  if (particles_.empty()) return stats;

  stats.weight_entropy = last_weight_entropy_;
  const std::vector<double> weights = NormalizedWeights();
  // Weighted Gaussian fit; headings averaged on the circle.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double sum_cos = 0.0, sum_sin = 0.0;
  for (size_t i = 0; i < particles_.size(); ++i) {
    mean.x() += weights[i] * particles_[i].pose.x;
    mean.y() += weights[i] * particles_[i].pose.y;
    sum_cos += weights[i] * std::cos(particles_[i].pose.theta);
    sum_sin += weights[i] * std::sin(particles_[i].pose.theta);
  }
  mean.z() = std::atan2(sum_sin, sum_cos);
  constexpr double kVarianceFloor = 1e-6;
  Eigen::Matrix3d covariance = kVarianceFloor * Eigen::Matrix3d::Identity();
  for (size_t i = 0; i < particles_.size(); ++i) {
    const Eigen::Vector3d d(particles_[i].pose.x - mean.x(), particles_[i].pose.y - mean.y(),
                            NormalizeAngle(particles_[i].pose.theta - mean.z()));
    covariance += weights[i] * d * d.transpose();
  }
  stats.pose_entropy =
      0.5 * std::log(std::pow(2.0 * M_PI * M_E, 3.0) * covariance.determinant());

  std::vector<const void*> tiles;
  for (const Particle& particle : particles_) particle.map.AppendTileAddresses(&tiles);
  std::sort(tiles.begin(), tiles.end());
  stats.num_allocated_tiles =
      static_cast<size_t>(std::unique(tiles.begin(), tiles.end()) - tiles.begin());
  return stats;
}

}  // namespace rl_slam::core
