// rbpf_offline: runs the RBPF mapper on a CARMEN log or (in the catkin build) a rosbag, without a ROS master.
// Writes DIR/trajectory.txt, DIR/trajectory_online.txt, DIR/map.pgm, DIR/map.yaml.

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl_slam/core/carmen_log.h"
#include "rl_slam/core/map_io.h"
#include "rl_slam/core/rbpf_mapper.h"
#ifdef RL_SLAM_WITH_ROSBAG
#include "bag_log.h"  // the catkin build links the ROS-side bag reader in
#endif
#include "rl_slam/core/trajectory_fill.h"

namespace {

using rl_slam::core::AddScanStatus;
using rl_slam::core::CarmenLog;
using rl_slam::core::MapperOptions;
using rl_slam::core::Pose2d;

constexpr char kUsage[] =
    "usage: rbpf_offline LOG --out DIR [--particles N] [--seed S] [--threads T] [--quiet]\n"
    "       [--scan_topic /scan] [--odom_frame odom]       (LOG.bag: a rosbag)\n"
    "       [--delta M] [--maxRange M] [--maxUrange M] [--sigma V] [--kernelSize K]\n"
    "       [--lstep M] [--astep RAD] [--iterations K] [--lsigma V] [--ogain V] [--lskip K]\n"
    "       [--minimumScore V] [--srr V] [--srt V] [--str V] [--stt V] [--linearUpdate M]\n"
    "       [--angularUpdate RAD] [--temporalUpdate S] [--resampleThreshold V]\n"
    "       [--occ_thresh P]\n"
    "Reads FLASER / ROBOTLASER1 lines of a CARMEN log (each carries its odometry; ODOM\n"
    "lines are counted only), or the sensor_msgs/LaserScan of a .bag with the laser's pose\n"
    "in odom_frame from the bag's /tf and /tf_static. maxRange defaults to the log's longest reading - 0.01 m\n"
    "(that reading means 'no return'), maxUrange to maxRange.";

struct CommandLine {
  std::string log_path;
  std::string out_dir;
  std::string scan_topic = "/scan";
  std::string odom_frame = "odom";
  bool quiet = false;
  bool max_range_given = false;
  bool max_usable_range_given = false;
  MapperOptions options;
};

[[noreturn]] void Fail(const std::string& message) {
  std::cerr << "rbpf_offline: " << message << "\n";
  std::exit(2);
}

double ParseNumber(const std::string& flag, const std::string& text) {
  size_t consumed = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &consumed);
  } catch (const std::exception&) {
    consumed = 0;
  }
  if (consumed != text.size() || !std::isfinite(value)) {
    Fail("--" + flag + " expects a number, got '" + text + "'");
  }
  return value;
}

int ParseInteger(const std::string& flag, const std::string& text) {
  const double value = ParseNumber(flag, text);
  if (value != std::floor(value) || std::abs(value) > 1e9) {
    Fail("--" + flag + " expects an integer, got '" + text + "'");
  }
  return static_cast<int>(value);
}

CommandLine ParseCommandLine(int argc, char** argv) {
  CommandLine cli;
  MapperOptions& o = cli.options;
  // gmapping's parameter names, each bound to its option.
  const std::map<std::string, std::function<void(const std::string&, const std::string&)>>
      setters = {
          {"out", [&](const std::string&, const std::string& v) { cli.out_dir = v; }},
          {"scan_topic", [&](const std::string&, const std::string& v) { cli.scan_topic = v; }},
          {"odom_frame", [&](const std::string&, const std::string& v) { cli.odom_frame = v; }},
          {"particles", [&](auto& f, auto& v) { o.num_particles = ParseInteger(f, v); }},
          {"seed",
           [&](auto& f, auto& v) {
             const double seed = ParseNumber(f, v);
             if (seed < 0 || seed != std::floor(seed)) Fail("--seed expects an integer >= 0");
             o.seed = static_cast<uint64_t>(seed);
           }},
          {"threads", [&](auto& f, auto& v) { o.num_threads = ParseInteger(f, v); }},
          {"delta", [&](auto& f, auto& v) { o.grid.resolution_meters = ParseNumber(f, v); }},
          {"maxRange",
           [&](auto& f, auto& v) {
             o.max_range_meters = ParseNumber(f, v);
             cli.max_range_given = true;
           }},
          {"maxUrange",
           [&](auto& f, auto& v) {
             o.max_usable_range_meters = ParseNumber(f, v);
             cli.max_usable_range_given = true;
           }},
          {"sigma", [&](auto& f, auto& v) { o.matcher.score_sigma = ParseNumber(f, v); }},
          {"kernelSize", [&](auto& f, auto& v) { o.matcher.kernel_size = ParseInteger(f, v); }},
          {"lstep", [&](auto& f, auto& v) { o.matcher.linear_step_meters = ParseNumber(f, v); }},
          {"astep",
           [&](auto& f, auto& v) { o.matcher.angular_step_radians = ParseNumber(f, v); }},
          {"iterations", [&](auto& f, auto& v) { o.matcher.iterations = ParseInteger(f, v); }},
          {"lsigma", [&](auto& f, auto& v) { o.matcher.likelihood_sigma = ParseNumber(f, v); }},
          {"ogain", [&](auto& f, auto& v) { o.observation_gain = ParseNumber(f, v); }},
          {"lskip", [&](auto& f, auto& v) { o.matcher.beam_skip = ParseInteger(f, v); }},
          {"minimumScore",
           [&](auto& f, auto& v) { o.matcher.minimum_score = ParseNumber(f, v); }},
          {"srr", [&](auto& f, auto& v) { o.motion.srr = ParseNumber(f, v); }},
          {"srt", [&](auto& f, auto& v) { o.motion.srt = ParseNumber(f, v); }},
          {"str", [&](auto& f, auto& v) { o.motion.str = ParseNumber(f, v); }},
          {"stt", [&](auto& f, auto& v) { o.motion.stt = ParseNumber(f, v); }},
          {"linearUpdate", [&](auto& f, auto& v) { o.linear_update_meters = ParseNumber(f, v); }},
          {"angularUpdate",
           [&](auto& f, auto& v) { o.angular_update_radians = ParseNumber(f, v); }},
          {"temporalUpdate",
           [&](auto& f, auto& v) { o.temporal_update_seconds = ParseNumber(f, v); }},
          {"resampleThreshold",
           [&](auto& f, auto& v) { o.resample_threshold = ParseNumber(f, v); }},
          {"occ_thresh",
           [&](auto& f, auto& v) { o.grid.occupied_probability = ParseNumber(f, v); }},
      };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage << "\n";
      std::exit(0);
    }
    if (arg == "--quiet") {
      cli.quiet = true;
      continue;
    }
    if (arg.rfind("--", 0) == 0) {
      const std::string flag = arg.substr(2);
      const auto setter = setters.find(flag);
      if (setter == setters.end()) Fail("unknown option " + arg + " (see --help)");
      if (i + 1 >= argc) Fail(arg + " needs a value");
      setter->second(flag, argv[++i]);
      continue;
    }
    if (!cli.log_path.empty()) Fail("unexpected argument '" + arg + "' (one LOG only)");
    cli.log_path = arg;
  }
  if (cli.log_path.empty()) Fail("missing LOG (see --help)");
  if (cli.out_dir.empty()) Fail("missing --out DIR (see --help)");
  return cli;
}

// The longest reading of a log whose laser lines lack a max-range field is
// taken as the sensor's "no return" value (81.83 m in intel, 50 m in aces).
double DefaultMaxRange(const CarmenLog& log) {
  double longest = 0.0;
  double declared = 0.0;
  for (const auto& reading : log.laser_readings) {
    declared = std::max(declared, reading.sensor_max_range_meters);
    for (float range : reading.scan.ranges_meters) {
      if (std::isfinite(range)) longest = std::max(longest, static_cast<double>(range));
    }
  }
  return declared > 0.0 ? declared - 0.01 : longest - 0.01;
}

double Mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double value : values) sum += value;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t index = static_cast<size_t>(std::lround(fraction * (values.size() - 1)));
  return values[index];
}

void WriteTrajectory(const std::string& path, const std::vector<double>& timestamps,
                     const std::vector<Pose2d>& poses) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) Fail(path + ": cannot write");
  for (size_t i = 0; i < poses.size(); ++i) {
    std::fprintf(file, "%.6f %.6f %.6f %.6f\n", timestamps[i], poses[i].x, poses[i].y,
                 poses[i].theta);
  }
  if (std::fclose(file) != 0) Fail(path + ": write failed");
}

CarmenLog ReadLog(const CommandLine& cli) {
  const std::string& path = cli.log_path;
  const bool is_bag = path.size() > 4 && path.compare(path.size() - 4, 4, ".bag") == 0;
  if (!is_bag) return rl_slam::core::ReadCarmenLog(path);
#ifdef RL_SLAM_WITH_ROSBAG
  size_t skipped = 0;
  CarmenLog log = rl_slam::ros_glue::ReadBagLog(path, cli.scan_topic, cli.odom_frame, &skipped);
  if (skipped > 0 && !cli.quiet) {
    std::cout << "rbpf_offline: " << skipped << " scans without a transform to " << cli.odom_frame
              << " (or unusable) left out\n";
  }
  return log;
#else
  Fail(path + ": this build reads CARMEN logs only; the catkin build also reads bags");
#endif
}

int Run(const CommandLine& cli_in) {
  CommandLine cli = cli_in;
  const auto load_start = std::chrono::steady_clock::now();
  const CarmenLog log = ReadLog(cli);
  if (log.laser_readings.empty()) Fail(cli.log_path + ": no FLASER/ROBOTLASER1 lines");
  if (!cli.max_range_given) cli.options.max_range_meters = DefaultMaxRange(log);
  if (!cli.max_usable_range_given) {
    cli.options.max_usable_range_meters = cli.options.max_range_meters;
  }
  rl_slam::core::RbpfMapper mapper(cli.options);  // throws on invalid options
  if (mkdir(cli.out_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    Fail(cli.out_dir + ": cannot create directory");
  }
  const auto& o = mapper.options();
  std::cout << "rbpf_offline: " << cli.log_path << ": " << log.laser_readings.size()
            << " laser lines, " << log.num_odometry_lines << " ODOM lines; particles "
            << o.num_particles << ", seed " << o.seed << ", maxRange " << o.max_range_meters
            << ", maxUrange " << o.max_usable_range_meters << ", linearUpdate "
            << o.linear_update_meters << ", angularUpdate " << o.angular_update_radians
            << std::endl;

  const size_t n = log.laser_readings.size();
  std::vector<double> timestamps(n);
  std::vector<Pose2d> odometry(n), online(n), final_poses(n);
  std::vector<bool> integrated(n, false);
  std::vector<double> scan_milliseconds;
  std::map<AddScanStatus, size_t> status_counts;
  const auto run_start = std::chrono::steady_clock::now();

  auto keep_poses = [&](const std::vector<rl_slam::core::TrajectoryPose>& trajectory) {
    for (const auto& pose : trajectory) final_poses[pose.scan_sequence] = pose.pose;
  };
  for (size_t i = 0; i < n; ++i) {
    const auto& reading = log.laser_readings[i];
    timestamps[i] = reading.scan.timestamp_seconds;
    odometry[i] = reading.laser_pose;
    const auto scan_start = std::chrono::steady_clock::now();
    const AddScanStatus status = mapper.AddScan(reading.scan, reading.laser_pose);
    const auto scan_end = std::chrono::steady_clock::now();
    ++status_counts[status];
    if (status == AddScanStatus::kIntegratedAfterReset) {
      // The finished segment's final poses (in its own map frame).
      keep_poses(mapper.PreviousSegmentTrajectory());
      std::printf("  scan %zu: time went backwards, mapper reset\n", i);
    }
    if (rl_slam::core::IsIntegrated(status)) {
      integrated[i] = true;
      online[i] = mapper.OnlineTrajectory().back().pose;
      scan_milliseconds.push_back(
          std::chrono::duration<double, std::milli>(scan_end - scan_start).count());
    }
    if (!cli.quiet && ((i + 1) % 1000 == 0 || i + 1 == n)) {
      const auto stats = mapper.Stats();
      std::printf("  %zu/%zu scans, %lld integrated, %lld resamplings, Neff %.1f, P %.4f, "
                  "%zu tiles\n",
                  i + 1, n, static_cast<long long>(stats.num_scans_integrated),
                  static_cast<long long>(stats.num_resamplings), stats.effective_sample_size,
                  stats.map_confidence, stats.num_allocated_tiles);
      std::fflush(stdout);
    }
  }
  keep_poses(mapper.BestTrajectory());
  const double run_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();

  WriteTrajectory(cli.out_dir + "/trajectory.txt", timestamps,
                  rl_slam::core::FillPosesByOdometry(integrated, final_poses, odometry));
  WriteTrajectory(cli.out_dir + "/trajectory_online.txt", timestamps,
                  rl_slam::core::FillPosesByOdometry(integrated, online, odometry));
  rl_slam::core::WriteMapServerFiles(mapper.BestMap().ToDenseGrid(), cli.out_dir, "map");

  const auto stats = mapper.Stats();
  for (const auto& [status, count] : status_counts) {
    std::printf("status %-50s %zu\n", rl_slam::core::ToString(status), count);
  }
  std::printf("integrated_scans %zu\n", scan_milliseconds.size());
  std::printf("ms_per_integrated_scan median %.2f p95 %.2f mean %.2f\n",
              Percentile(scan_milliseconds, 0.5), Percentile(scan_milliseconds, 0.95),
              Mean(scan_milliseconds));
  std::printf("mapping_wall_seconds %.2f (log load %.2f s)\n", run_seconds,
              std::chrono::duration<double>(run_start - load_start).count());
  std::printf("final Neff %.2f, map_confidence %.4f, pose_entropy %.3f, resamplings %lld, "
              "resets %lld\n",
              stats.effective_sample_size, stats.map_confidence, stats.pose_entropy,
              static_cast<long long>(stats.num_resamplings),
              static_cast<long long>(stats.num_resets));
  std::printf("wrote %s/{trajectory.txt,trajectory_online.txt,map.pgm,map.yaml}\n",
              cli.out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const CommandLine cli = ParseCommandLine(argc, argv);
  try {
    return Run(cli);
  } catch (const std::exception& error) {
    std::cerr << "rbpf_offline: " << error.what() << "\n";
    return 1;
  }
}
