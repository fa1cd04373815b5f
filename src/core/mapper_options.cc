#include "rl_slam/core/mapper_options.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rl_slam::core {
namespace {

template <typename T>
void Require(bool condition, const char* field, const char* requirement, T value) {
  if (condition) return;
  std::ostringstream message;
  message << field << " must be " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

bool IsFinite(double value) { return std::isfinite(value); }

struct OptionSetter {
  NamedOption option;
  void (*set)(MapperOptions&, double);
};

int AsInt(double value) { return static_cast<int>(value); }

const std::vector<OptionSetter>& OptionSetters() {
  static const std::vector<OptionSetter> setters = {
      {{"particles", true}, [](MapperOptions& o, double v) { o.num_particles = AsInt(v); }},
      {{"seed", true}, [](MapperOptions& o, double v) { o.seed = static_cast<uint64_t>(v); }},
      {{"num_threads", true}, [](MapperOptions& o, double v) { o.num_threads = AsInt(v); }},
      {{"delta", false}, [](MapperOptions& o, double v) { o.grid.resolution_meters = v; }},
      {{"occ_thresh", false}, [](MapperOptions& o, double v) { o.grid.occupied_probability = v; }},
      {{"minRange", false}, [](MapperOptions& o, double v) { o.min_range_meters = v; }},
      {{"maxRange", false}, [](MapperOptions& o, double v) { o.max_range_meters = v; }},
      {{"maxUrange", false}, [](MapperOptions& o, double v) { o.max_usable_range_meters = v; }},
      {{"sigma", false}, [](MapperOptions& o, double v) { o.matcher.score_sigma = v; }},
      {{"kernelSize", true}, [](MapperOptions& o, double v) { o.matcher.kernel_size = AsInt(v); }},
      {{"lstep", false}, [](MapperOptions& o, double v) { o.matcher.linear_step_meters = v; }},
      {{"astep", false}, [](MapperOptions& o, double v) { o.matcher.angular_step_radians = v; }},
      {{"iterations", true}, [](MapperOptions& o, double v) { o.matcher.iterations = AsInt(v); }},
      {{"lsigma", false}, [](MapperOptions& o, double v) { o.matcher.likelihood_sigma = v; }},
      {{"ogain", false}, [](MapperOptions& o, double v) { o.observation_gain = v; }},
      {{"lskip", true}, [](MapperOptions& o, double v) { o.matcher.beam_skip = AsInt(v); }},
      {{"minimumScore", false}, [](MapperOptions& o, double v) { o.matcher.minimum_score = v; }},
      {{"srr", false}, [](MapperOptions& o, double v) { o.motion.srr = v; }},
      {{"srt", false}, [](MapperOptions& o, double v) { o.motion.srt = v; }},
      {{"str", false}, [](MapperOptions& o, double v) { o.motion.str = v; }},
      {{"stt", false}, [](MapperOptions& o, double v) { o.motion.stt = v; }},
      {{"linearUpdate", false}, [](MapperOptions& o, double v) { o.linear_update_meters = v; }},
      {{"angularUpdate", false}, [](MapperOptions& o, double v) { o.angular_update_radians = v; }},
      {{"temporalUpdate", false}, [](MapperOptions& o, double v) { o.temporal_update_seconds = v; }},
      {{"resampleThreshold", false}, [](MapperOptions& o, double v) { o.resample_threshold = v; }},
      {{"backward_time_reset", false}, [](MapperOptions& o, double v) { o.backward_time_reset_seconds = v; }},
  };
  return setters;
}

}  // namespace

const std::vector<NamedOption>& NamedOptions() {
  static const std::vector<NamedOption> options = [] {
    std::vector<NamedOption> named;
    for (const OptionSetter& setter : OptionSetters()) named.push_back(setter.option);
    return named;
  }();
  return options;
}

void SetNamedOption(const std::string& name, double value, MapperOptions* options) {
  const std::vector<OptionSetter>& setters = OptionSetters();
  const auto setter = std::find_if(setters.begin(), setters.end(),
                                   [&name](const OptionSetter& s) { return name == s.option.name; });
  if (setter == setters.end()) throw std::invalid_argument("unknown mapper option '" + name + "'");
  Require(IsFinite(value), name.c_str(), "finite", value);
  if (setter->option.is_integer) {
    Require(value == std::floor(value) && std::abs(value) <= std::numeric_limits<int>::max(), name.c_str(),
            "an integer", value);
    if (name == "seed") Require(value >= 0.0, "seed", ">= 0", value);
  }
  setter->set(*options, value);
}

void GridOptions::Validate() const {
  Require(IsFinite(resolution_meters) && resolution_meters > 0.0, "resolution_meters",
          "> 0", resolution_meters);
  Require(hit_probability > 0.5 && hit_probability < 1.0, "hit_probability", "in (0.5, 1)",
          hit_probability);
  Require(miss_probability > 0.0 && miss_probability < 0.5, "miss_probability",
          "in (0, 0.5)", miss_probability);
  Require(IsFinite(min_log_odds) && min_log_odds < 0.0, "min_log_odds", "< 0", min_log_odds);
  Require(IsFinite(max_log_odds) && max_log_odds > 0.0, "max_log_odds", "> 0", max_log_odds);
  Require(occupied_probability > 0.0 && occupied_probability < 1.0, "occupied_probability",
          "in (0, 1)", occupied_probability);
}

void ScanMatcherOptions::Validate() const {
  Require(IsFinite(score_sigma) && score_sigma > 0.0, "score_sigma", "> 0", score_sigma);
  Require(kernel_size >= 0 && kernel_size <= 10, "kernel_size", "in [0, 10]", kernel_size);
  Require(IsFinite(linear_step_meters) && linear_step_meters >= 0.0, "linear_step_meters",
          ">= 0", linear_step_meters);
  Require(IsFinite(angular_step_radians) && angular_step_radians >= 0.0,
          "angular_step_radians", ">= 0", angular_step_radians);
  Require(iterations >= 0 && iterations <= 30, "iterations", "in [0, 30]", iterations);
  Require(IsFinite(likelihood_sigma) && likelihood_sigma > 0.0, "likelihood_sigma", "> 0",
          likelihood_sigma);
  Require(beam_skip >= 0, "beam_skip", ">= 0", beam_skip);
  Require(IsFinite(minimum_score), "minimum_score", "finite", minimum_score);
}

void MotionModelOptions::Validate() const {
  Require(IsFinite(srr) && srr >= 0.0, "srr", ">= 0", srr);
  Require(IsFinite(srt) && srt >= 0.0, "srt", ">= 0", srt);
  Require(IsFinite(str) && str >= 0.0, "str", ">= 0", str);
  Require(IsFinite(stt) && stt >= 0.0, "stt", ">= 0", stt);
}

void MapperOptions::Validate() const {
  Require(num_particles >= 1, "num_particles", ">= 1", num_particles);
  Require(num_threads >= 0, "num_threads", ">= 0", num_threads);
  Require(IsFinite(min_range_meters) && min_range_meters >= 0.0, "min_range_meters", ">= 0",
          min_range_meters);
  Require(IsFinite(max_range_meters) && max_range_meters > min_range_meters,
          "max_range_meters", "> min_range_meters", max_range_meters);
  Require(IsFinite(max_usable_range_meters) && max_usable_range_meters > 0.0,
          "max_usable_range_meters", "> 0", max_usable_range_meters);
  Require(IsFinite(observation_gain) && observation_gain > 0.0, "observation_gain", "> 0",
          observation_gain);
  Require(resample_threshold >= 0.0 && resample_threshold <= 1.0, "resample_threshold",
          "in [0, 1]", resample_threshold);
  Require(IsFinite(linear_update_meters) && linear_update_meters >= 0.0,
          "linear_update_meters", ">= 0", linear_update_meters);
  Require(IsFinite(angular_update_radians) && angular_update_radians >= 0.0,
          "angular_update_radians", ">= 0", angular_update_radians);
  Require(!std::isnan(temporal_update_seconds), "temporal_update_seconds", "a number",
          temporal_update_seconds);
  Require(backward_time_reset_seconds >= 0.0, "backward_time_reset_seconds", ">= 0",
          backward_time_reset_seconds);
  grid.Validate();
  matcher.Validate();
  motion.Validate();
}

}  // namespace rl_slam::core
