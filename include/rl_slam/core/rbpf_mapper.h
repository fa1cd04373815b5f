#ifndef RL_SLAM_CORE_RBPF_MAPPER_H_
#define RL_SLAM_CORE_RBPF_MAPPER_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "rl_slam/core/grid_map.h"
#include "rl_slam/core/mapper_options.h"
#include "rl_slam/core/motion_model.h"
#include "rl_slam/core/pose2d.h"
#include "rl_slam/core/range_scan.h"
#include "rl_slam/core/scan_matcher.h"

namespace rl_slam::core {

class ParallelExecutor;

enum class AddScanStatus {
  kIntegrated,              // matched, weighted, mapped
  kIntegratedAfterReset,    // time jumped back: filter reset, scan starts a new map
  kBelowUpdateThresholds,   // motion applied, scan not integrated
  kNoUsableBeams,           // motion applied, no beam survived the range checks
  kRejectedEmptyScan,       // no beams at all; nothing changed
  kRejectedBeamCountChanged,  // differs from the first scan; nothing changed
  kRejectedInvalidInput,    // non-finite odometry, timestamp or beam geometry,
                            // or odometry beyond 10 km of the origin
};
const char* ToString(AddScanStatus status);
inline bool IsIntegrated(AddScanStatus status) {
  return status == AddScanStatus::kIntegrated ||
         status == AddScanStatus::kIntegratedAfterReset;
}

struct MapperStats {
  int num_particles = 0;
  int64_t num_scans_received = 0;  // AddScan calls since construction
  int64_t num_scans_integrated = 0;  // since the last reset
  int64_t num_resamplings = 0;     // since the last reset
  int64_t num_resets = 0;
  double effective_sample_size = 0.0;  // Neff at the last integrated scan,
                                       // before any resampling
  // Shannon entropy (nats) of the normalised importance weights at the last
  // integrated scan, before any resampling, in [0, ln N] (gmapping's
  // ~entropy is a variant of this).
  double weight_entropy = 0.0;
  // Differential entropy (nats) of a Gaussian fitted to the weighted particle
  // poses (x, y, theta), each variance floored at 1e-6 so a collapsed
  // posterior stays finite.
  double pose_entropy = 0.0;
  double map_confidence = 0.5;  // GridMap::MapConfidence() of the best map
  int best_particle = 0;
  Pose2d best_pose;
  size_t num_allocated_tiles = 0;  // distinct tiles across all particles
};

// A pose of the best particle's trajectory, tagged with the AddScan call.
struct TrajectoryPose {
  int64_t scan_sequence = 0;  // 0-based index of the AddScan call
  double timestamp_seconds = 0.0;
  Pose2d pose;
};

// Grid-based Rao-Blackwellized particle filter of the GMapping family
// (Grisetti et al. 2007). Per integrated scan, every particle samples its pose
// from the odometry motion model, refines it by scan matching against its own
// map, is weighted by the scan likelihood (log space), and integrates the scan
// into its map; particles are resampled when Neff < resample_threshold * N.
// Differences from gmapping: the particle maps are full log-odds occupancy
// grids with free-space ray casting (so the best particle's map is always
// ready, never rebuilt from the trajectory), stored as copy-on-write tiles
// shared between particles; randomness comes from one std::mt19937_64 seeded
// from options.seed and drawn in a fixed order, so results are bit-identical
// for any num_threads. Distinct RbpfMapper objects share nothing.
class RbpfMapper {
 public:
  // Throws std::invalid_argument naming the first invalid option.
  explicit RbpfMapper(const MapperOptions& options);
  ~RbpfMapper();
  RbpfMapper(const RbpfMapper&) = delete;
  RbpfMapper& operator=(const RbpfMapper&) = delete;

  // odom_pose: the laser's pose in the odometry frame at the scan's time.
  // The first integrated scan defines the map frame (map = odom there).
  AddScanStatus AddScan(const RangeScan& scan, const Pose2d& odom_pose);

  // Drops all particles and maps (and a pending relocalization); the next scan starts a new map.
  void Reset();

  // The robot was moved without its odometry seeing it (carried, or placed by a simulator's episode reset): the
  // next accepted scan puts every particle at `laser_pose_in_map` instead of moving it by odometry, and is
  // integrated whatever the update thresholds. Maps and weights are kept, so the map grows on. Before the first
  // scan it places the first scan, and so the map frame, instead of map = odom there.
  void Relocalize(const Pose2d& laser_pose_in_map);

  // Replaces the options that can change while mapping (update thresholds, resampling, motion noise, scan
  // matcher and weighting), keeping particles and maps. Throws std::invalid_argument if the options are invalid
  // or change one that needs a new filter (particles, seed, threads, grid, ranges).
  void UpdateTunableOptions(const MapperOptions& options);

  // The whole filter as bytes: particles, their maps, weights and trajectories, the random state and the counters,
  // so that a filter given them by LoadState integrates the next scans exactly as this one would (a training run's
  // checkpoint keeps its map this way).
  std::string SaveState() const;
  // Replaces this filter's state by one SaveState wrote, keeping this filter's tunable options. If the next
  // accepted scan is stamped before the saved state's newest scan by more than backward_time_reset, its input
  // started anew (a resumed run's simulator, a restarted robot): instead of resetting, the filter takes its time
  // from there, and that scan's odometry as where the robot stopped (a new odometry frame; Relocalize first if the
  // robot moved meanwhile). Throws std::invalid_argument if the saved filter had other particle, grid or range
  // options, std::runtime_error if the bytes are not such a state or are damaged; after a throw the filter is as
  // it was.
  void LoadState(std::string_view state);
  // True if the bytes begin as SaveState's do (whether whole and undamaged, only LoadState can tell).
  static bool IsSavedState(std::string_view bytes);

  const GridMap& BestMap() const;
  Pose2d BestPose() const;
  // Poses of the best particle's lineage at each integrated scan since the
  // last reset, oldest first (smoothed by resampling: the final estimate).
  std::vector<TrajectoryPose> BestTrajectory() const;
  // The best particle's pose as it was right after each integrated scan.
  const std::vector<TrajectoryPose>& OnlineTrajectory() const { return online_trajectory_; }
  // BestTrajectory() as it was when the filter last reset (empty if never).
  const std::vector<TrajectoryPose>& PreviousSegmentTrajectory() const {
    return previous_segment_trajectory_;
  }
  // Computes the map confidence of the best map (cost linear in map size).
  MapperStats Stats() const;
  int64_t num_scans_integrated() const { return num_scans_integrated_; }
  const MapperOptions& options() const { return options_; }

 private:
  struct TrajectoryNode;
  struct Particle {
    Pose2d pose;
    GridMap map;
    double log_weight = 0.0;        // since the last resampling
    double total_log_weight = 0.0;  // since the start: picks the best particle
    std::shared_ptr<TrajectoryNode> trajectory;
  };
  struct PreparedScan;

  PreparedScan PrepareScan(const RangeScan& scan) const;
  void IntegrateIntoMaps(const PreparedScan& prepared);
  void AppendTrajectory(const RangeScan& scan);
  std::vector<double> NormalizedWeights() const;
  void ResampleIfNeeded(const std::vector<double>& weights);
  void SelectBestParticle();

  MapperOptions options_;
  MotionModel motion_model_;
  ScanMatcher scan_matcher_;
  std::mt19937_64 rng_;
  std::unique_ptr<ParallelExecutor> executor_;

  std::vector<Particle> particles_;
  int best_particle_ = 0;
  bool has_first_scan_ = false;
  size_t beam_count_ = 0;
  Pose2d last_odom_pose_;            // at the previous accepted scan
  std::optional<Pose2d> pending_relocalization_;
  bool clock_may_restart_ = false;   // loaded, no scan accepted since
  double linear_distance_since_update_ = 0.0;
  double angular_distance_since_update_ = 0.0;
  double last_update_time_ = 0.0;
  double newest_time_ = 0.0;
  int64_t num_scans_received_ = 0;
  int64_t num_scans_integrated_ = 0;
  int64_t num_resamplings_ = 0;
  int64_t num_resets_ = 0;
  double last_neff_ = 0.0;
  double last_weight_entropy_ = 0.0;
  std::vector<TrajectoryPose> online_trajectory_;
  std::vector<TrajectoryPose> previous_segment_trajectory_;
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_RBPF_MAPPER_H_
