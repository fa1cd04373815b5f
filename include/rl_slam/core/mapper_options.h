#ifndef RL_SLAM_CORE_MAPPER_OPTIONS_H_
#define RL_SLAM_CORE_MAPPER_OPTIONS_H_

#include <cstdint>
#include <string>
#include <vector>

namespace rl_slam::core {

// Occupancy-grid update model, shared by the mapper and GridMap users.
struct GridOptions {
  double resolution_meters = 0.05;   // gmapping: delta
  double hit_probability = 0.7;      // inverse sensor model at a beam end
  double miss_probability = 0.4;     // inverse sensor model along a beam
  double min_log_odds = -3.5;        // clamp: keeps cells revisable
  double max_log_odds = 3.5;
  double occupied_probability = 0.65;  // occupied above, free at or below

  // Throws std::invalid_argument naming the offending field.
  void Validate() const;
};

// Scan matcher (gmapping's hill climbing, score and likelihood).
struct ScanMatcherOptions {
  // sigma: score term exp(-d^2/sigma), d in metres. gmapping's 0.05 is
  // almost flat over the search window (exp(-0.075^2/0.05) = 0.89), so its
  // optimum is coarse; 0.003 (about a cell) cut our Intel error from 0.040
  // to 0.031 m (final) and 0.094 to 0.063 m (online).
  double score_sigma = 0.003;
  int kernel_size = 1;                 // kernelSize: (2k+1)^2 search window
  double linear_step_meters = 0.05;    // lstep
  double angular_step_radians = 0.05;  // astep
  int iterations = 5;                  // step halvings
  double likelihood_sigma = 0.075;     // lsigma: beam term -d^2/lsigma
  int beam_skip = 0;                   // lskip: use every (lskip+1)-th beam
  double minimum_score = 0.0;          // minimumScore: accept match above

  void Validate() const;
};

// Odometry motion model noise (gmapping's meanings; these are standard
// deviations of one Gaussian sample per reading).
struct MotionModelOptions {
  double srr = 0.1;  // xy std per metre travelled
  double srt = 0.2;  // theta std per metre travelled
  double str = 0.1;  // xy std per radian turned
  double stt = 0.2;  // theta std per radian turned

  void Validate() const;
};

// Names in comments are gmapping's ROS parameters with the same meaning;
// defaults are gmapping's unless a comment says otherwise.
struct MapperOptions {
  int num_particles = 30;                  // particles
  uint64_t seed = 0;                       // the mapper's only randomness
  int num_threads = 0;                     // 0: hardware concurrency
  double min_range_meters = 0.0;           // shorter readings are ignored
  double max_range_meters = 80.0;          // maxRange: longer readings ignored
                                           // (gmapping: sensor max - 0.01)
  double max_usable_range_meters = 80.0;   // maxUrange: longer beams only
                                           // clear free space up to it
  double observation_gain = 3.0;           // ogain: w = exp(dl/(ogain*N))
  double resample_threshold = 0.5;         // resample when Neff < t*N
  double linear_update_meters = 0.5;       // linearUpdate (gmapping: 1.0)
  double angular_update_radians = 0.25;    // angularUpdate (gmapping: 0.5)
  double temporal_update_seconds = -1.0;   // temporalUpdate, < 0: off
  // A scan stamped more than this before the newest accepted scan means the
  // input restarted (e.g. a replayed bag): the filter resets. Smaller
  // backward steps are stamp jitter (CARMEN logs have them) and are accepted.
  double backward_time_reset_seconds = 5.0;

  GridOptions grid;
  ScanMatcherOptions matcher;
  MotionModelOptions motion;

  void Validate() const;
};

// The options by slam_gmapping's parameter names (particles, delta, maxUrange, lskip, ...) and this mapper's own
// (seed, num_threads, backward_time_reset): one table for mapper_node's parameters and the Python bindings.
struct NamedOption {
  const char* name;
  bool is_integer;
};
const std::vector<NamedOption>& NamedOptions();

// Sets the option called `name` to `value`. Throws std::invalid_argument for an unknown name, a non-finite value,
// or a fractional or out-of-range value of an integer option. The result still needs MapperOptions::Validate().
void SetNamedOption(const std::string& name, double value, MapperOptions* options);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_MAPPER_OPTIONS_H_
