#include "param_loading.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <ros/console.h>

namespace rl_slam::ros_glue {
namespace {

template <typename T>
void Read(const ros::NodeHandle& nh, const std::string& name, T* value) {
  if (!nh.hasParam(name)) return;
  T read{};
  if (!nh.getParam(name, read)) {
    throw std::invalid_argument("~" + name + " has the wrong type");
  }
  *value = read;
}

void ReadDouble(const ros::NodeHandle& nh, const std::string& name, double* value) {
  if (!nh.hasParam(name)) return;
  double read = 0.0;
  int as_int = 0;
  if (nh.getParam(name, read)) {
    *value = read;
  } else if (nh.getParam(name, as_int)) {
    *value = as_int;
  } else {
    throw std::invalid_argument("~" + name + " must be a number");
  }
  if (!std::isfinite(*value)) throw std::invalid_argument("~" + name + " must be finite");
}

}  // namespace

void LoadOptions(const ros::NodeHandle& nh, core::MapperOptions* mapper, NodeOptions* node) {
  for (const core::NamedOption& option : core::NamedOptions()) {
    if (!nh.hasParam(option.name)) continue;
    double value = 0.0;
    if (option.is_integer) {
      int as_int = 0;
      Read(nh, option.name, &as_int);
      value = as_int;
    } else {
      ReadDouble(nh, option.name, &value);
    }
    try {
      core::SetNamedOption(option.name, value, mapper);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("~") + e.what());
    }
  }

  Read(nh, "base_frame", &node->base_frame);
  Read(nh, "odom_frame", &node->odom_frame);
  Read(nh, "map_frame", &node->map_frame);
  ReadDouble(nh, "map_update_interval", &node->map_update_interval_seconds);
  ReadDouble(nh, "transform_tolerance", &node->transform_tolerance_seconds);
  Read(nh, "throttle_scans", &node->throttle_scans);
  ReadDouble(nh, "posterior_update_threshold", &node->posterior_update_threshold);
  ReadDouble(nh, "occupied_change_threshold", &node->occupied_change_threshold);
  if (node->throttle_scans < 1) throw std::invalid_argument("~throttle_scans must be >= 1");
  if (node->map_update_interval_seconds < 0.0) throw std::invalid_argument("~map_update_interval must be >= 0");
  if (node->posterior_update_threshold < 0.0 || node->occupied_change_threshold < 0.0) {
    throw std::invalid_argument("~posterior_update_threshold and ~occupied_change_threshold must be >= 0");
  }

  // gmapping parameters with no counterpart here: the map grows as needed (no fixed extent), the likelihood
  // is evaluated at the matched pose only (no sampling around it), map -> odom goes out with every scan.
  for (const char* unused : {"xmin", "ymin", "xmax", "ymax", "llsamplerange", "llsamplestep", "lasamplerange",
                             "lasamplestep", "transform_publish_period", "tf_delay"}) {
    if (nh.hasParam(unused)) {
      ROS_INFO("mapper_node: ~%s is accepted for gmapping compatibility and not used (see README)", unused);
    }
  }
  mapper->Validate();
}

void ApplyConfig(const MapperConfig& config, core::MapperOptions* mapper, NodeOptions* node) {
  mapper->linear_update_meters = config.linearUpdate;
  mapper->angular_update_radians = config.angularUpdate;
  mapper->temporal_update_seconds = config.temporalUpdate;
  mapper->resample_threshold = config.resampleThreshold;
  mapper->motion.srr = config.srr;
  mapper->motion.srt = config.srt;
  mapper->motion.str = config.str;
  mapper->motion.stt = config.stt;
  mapper->matcher.score_sigma = config.sigma;
  mapper->matcher.likelihood_sigma = config.lsigma;
  mapper->matcher.minimum_score = config.minimumScore;
  mapper->observation_gain = config.ogain;
  node->throttle_scans = config.throttle_scans;
  node->map_update_interval_seconds = config.map_update_interval;
  node->posterior_update_threshold = config.posterior_update_threshold;
  node->occupied_change_threshold = config.occupied_change_threshold;
}

}  // namespace rl_slam::ros_glue
