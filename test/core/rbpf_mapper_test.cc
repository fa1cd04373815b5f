#include "rl_slam/core/rbpf_mapper.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "rl_slam/core/particle_weights.h"
#include "test_helpers.h"

namespace rl_slam::core {
namespace {

struct SimulatedRun {
  std::vector<Pose2d> truth;
  std::vector<Pose2d> odometry;  // biased: scale and heading drift
  std::vector<RangeScan> scans;
};

// A loop around the synthetic room: straight legs of 5 cm steps, turns of
// 0.1 rad in place; odometry over-reports distance by 5% and drifts.
SimulatedRun SimulateLoop() {
  const auto room = testing::SyntheticRoom();
  SimulatedRun run;
  const std::vector<Eigen::Vector2d> corners = {{-1, -1}, {4, -1}, {4, 3}, {-1, 3}, {-1, -1}};
  Pose2d pose{-1.0, -1.0, 0.0};
  Pose2d odometry = pose;
  double time = 0.0;
  auto record = [&](const Pose2d& next) {
    const Pose2d increment = Between(pose, next);
    const Pose2d biased{1.05 * increment.x, 1.05 * increment.y,
                        increment.theta + 0.04 * std::hypot(increment.x, increment.y)};
    odometry = Compose(odometry, biased);
    pose = next;
    time += 0.1;
    run.truth.push_back(pose);
    run.odometry.push_back(odometry);
    run.scans.push_back(testing::SimulateScan(room, pose, time));
  };
  record(pose);
  for (size_t leg = 1; leg < corners.size(); ++leg) {
    const Eigen::Vector2d delta = corners[leg] - corners[leg - 1];
    const double heading = std::atan2(delta.y(), delta.x());
    while (std::abs(NormalizeAngle(heading - pose.theta)) > 1e-9) {
      const double turn = std::clamp(NormalizeAngle(heading - pose.theta), -0.1, 0.1);
      record({pose.x, pose.y, NormalizeAngle(pose.theta + turn)});
    }
    const int steps = static_cast<int>(std::round(delta.norm() / 0.05));
    for (int s = 1; s <= steps; ++s) {
      const Eigen::Vector2d p = corners[leg - 1] + delta * (static_cast<double>(s) / steps);
      record({p.x(), p.y(), heading});
    }
  }
  return run;
}

const SimulatedRun& Loop() {
  static const SimulatedRun run = SimulateLoop();
  return run;
}

MapperOptions TestOptions() {
  MapperOptions options;
  options.num_particles = 10;
  options.num_threads = 3;  // more than the particles need: stresses the pool
  options.max_range_meters = 19.0;
  options.max_usable_range_meters = 19.0;
  return options;
}

struct RunResult {
  std::vector<float> probabilities;
  std::vector<TrajectoryPose> trajectory;
  MapperStats stats;
};

RunResult RunMapper(const MapperOptions& options) {
  RbpfMapper mapper(options);
  const SimulatedRun& run = Loop();
  for (size_t i = 0; i < run.scans.size(); ++i) mapper.AddScan(run.scans[i], run.odometry[i]);
  return {mapper.BestMap().ToDenseGrid().probabilities, mapper.BestTrajectory(), mapper.Stats()};
}

// The run with TestOptions(), computed once for the tests that only read it.
const RunResult& DefaultRun() {
  static const RunResult result = RunMapper(TestOptions());
  return result;
}

bool SameTrajectory(const std::vector<TrajectoryPose>& a, const std::vector<TrajectoryPose>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].scan_sequence != b[i].scan_sequence || a[i].pose.x != b[i].pose.x ||
        a[i].pose.y != b[i].pose.y || a[i].pose.theta != b[i].pose.theta) {
      return false;
    }
  }
  return true;
}

TEST(RbpfMapperTest, CorrectsBiasedOdometryOnSyntheticLoop) {
  const RunResult& result = DefaultRun();
  const SimulatedRun& run = Loop();
  const Pose2d& truth = run.truth.back();
  const Pose2d& odometry = run.odometry.back();
  const Pose2d& estimate = result.trajectory.back().pose;
  const double odometry_error = std::hypot(odometry.x - truth.x, odometry.y - truth.y);
  const double mapper_error = std::hypot(estimate.x - truth.x, estimate.y - truth.y);
  EXPECT_GT(odometry_error, 0.8);
  EXPECT_LT(mapper_error, 0.1);
  EXPECT_LT(std::abs(NormalizeAngle(estimate.theta - truth.theta)), 0.03);
  EXPECT_GT(result.stats.map_confidence, 0.8);
  EXPECT_LE(result.stats.map_confidence, 1.0);
}

TEST(RbpfMapperTest, SameSeedSameMapAnyThreadCount) {
  MapperOptions options = TestOptions();
  options.num_threads = 1;
  const RunResult single = RunMapper(options);
  const RunResult& threaded = DefaultRun();
  ASSERT_EQ(TestOptions().num_threads, 3);
  EXPECT_EQ(single.probabilities, threaded.probabilities);  // bit for bit
  EXPECT_TRUE(SameTrajectory(single.trajectory, threaded.trajectory));
}

TEST(RbpfMapperTest, DifferentSeedDifferentResult) {
  MapperOptions options = TestOptions();
  const RunResult& first = DefaultRun();
  options.seed = 12345;
  const RunResult second = RunMapper(options);
  EXPECT_FALSE(SameTrajectory(first.trajectory, second.trajectory));
}

TEST(RbpfMapperTest, SeveralMappersInParallelThreads) {
  const RunResult& reference = DefaultRun();
  std::vector<RunResult> results(2);
  std::vector<std::thread> threads;
  for (RunResult& result : results) {
    threads.emplace_back([&result] { result = RunMapper(TestOptions()); });
  }
  for (std::thread& thread : threads) thread.join();
  for (const RunResult& result : results) {
    EXPECT_EQ(result.probabilities, reference.probabilities);
  }
}

TEST(RbpfMapperTest, ParticlesShareMapStorage) {
  const MapperOptions options = TestOptions();
  RbpfMapper mapper(options);
  const SimulatedRun& run = Loop();
  mapper.AddScan(run.scans[0], run.odometry[0]);
  // After the first scan all particles hold one and the same map.
  EXPECT_EQ(mapper.Stats().num_allocated_tiles, mapper.BestMap().NumAllocatedTiles());
  for (size_t i = 1; i < run.scans.size(); ++i) mapper.AddScan(run.scans[i], run.odometry[i]);
  // This room is in view of every scan, so particles diverge everywhere
  // between resamplings; resampled copies still share.
  EXPECT_LT(mapper.Stats().num_allocated_tiles,
            options.num_particles * mapper.BestMap().NumAllocatedTiles());
}

TEST(ParticleWeightsTest, EffectiveSampleSizeAndEntropy) {
  EXPECT_DOUBLE_EQ(EffectiveSampleSize({0.25, 0.25, 0.25, 0.25}), 4.0);
  EXPECT_DOUBLE_EQ(EffectiveSampleSize({1.0, 0.0, 0.0}), 1.0);
  EXPECT_NEAR(EffectiveSampleSize({0.5, 0.5, 0.0, 0.0}), 2.0, 1e-12);
  EXPECT_NEAR(WeightEntropy({0.25, 0.25, 0.25, 0.25}), std::log(4.0), 1e-12);
  EXPECT_DOUBLE_EQ(WeightEntropy({1.0, 0.0}), 0.0);
}

TEST(ParticleWeightsTest, NormalizesInLogSpaceWithGain) {
  // Log-weights far below exp's range still normalise.
  const std::vector<double> weights = NormalizeLogWeights({-10000.0, -10000.0 + std::log(3.0)}, 1.0);
  EXPECT_NEAR(weights[0], 0.25, 1e-12);
  EXPECT_NEAR(weights[1], 0.75, 1e-12);
  // gain flattens: exp(0.5 * ln 3) = sqrt(3).
  const std::vector<double> flat = NormalizeLogWeights({0.0, std::log(3.0)}, 0.5);
  EXPECT_NEAR(flat[1] / flat[0], std::sqrt(3.0), 1e-12);
}

TEST(ParticleWeightsTest, SystematicResamplingDrawsProportionally) {
  const std::vector<double> weights = {0.5, 0.0, 0.25, 0.125, 0.125};
  for (double offset : {0.0, 0.3, 0.999}) {
    const std::vector<int> indices = SystematicResampleIndices(weights, offset);
    ASSERT_EQ(indices.size(), weights.size());
    std::vector<int> counts(weights.size(), 0);
    for (int index : indices) ++counts[index];
    for (size_t i = 0; i < weights.size(); ++i) {
      const double expected = weights[i] * weights.size();
      EXPECT_GE(counts[i], std::floor(expected)) << "offset " << offset << " particle " << i;
      EXPECT_LE(counts[i], std::ceil(expected)) << "offset " << offset << " particle " << i;
    }
    EXPECT_EQ(counts[1], 0);
  }
}

TEST(RbpfMapperTest, ResamplesOnlyBelowThreshold) {
  MapperOptions options = TestOptions();
  options.resample_threshold = 0.0;  // Neff >= 1 > 0: never
  const RunResult never = RunMapper(options);
  EXPECT_EQ(never.stats.num_resamplings, 0);
  EXPECT_GE(never.stats.effective_sample_size, 1.0);
  EXPECT_LE(never.stats.effective_sample_size, options.num_particles + 1e-9);

  options.resample_threshold = 1.0;  // Neff < N unless weights are equal: always
  const RunResult always = RunMapper(options);
  EXPECT_EQ(always.stats.num_resamplings, always.stats.num_scans_integrated - 1);
}

TEST(RbpfMapperTest, ProcessesOnlyAfterEnoughMotionOrTime) {
  MapperOptions options = TestOptions();
  options.linear_update_meters = 0.5;
  RbpfMapper mapper(options);
  const auto room = testing::SyntheticRoom();
  const Pose2d start{0.0, 0.0, 0.0};
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, start, 0.0), start),
            AddScanStatus::kIntegrated);
  const Pose2d small{0.2, 0.0, 0.0};
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, small, 1.0), small),
            AddScanStatus::kBelowUpdateThresholds);
  const Pose2d enough{0.55, 0.0, 0.0};
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, enough, 2.0), enough),
            AddScanStatus::kIntegrated);

  options.temporal_update_seconds = 5.0;
  RbpfMapper timed(options);
  EXPECT_EQ(timed.AddScan(testing::SimulateScan(room, start, 0.0), start),
            AddScanStatus::kIntegrated);
  EXPECT_EQ(timed.AddScan(testing::SimulateScan(room, start, 4.0), start),
            AddScanStatus::kBelowUpdateThresholds);
  EXPECT_EQ(timed.AddScan(testing::SimulateScan(room, start, 5.5), start),
            AddScanStatus::kIntegrated);
}

// A simulator's episode reset: the robot jumps to another pose and its odometry restarts from there. Told the
// new pose, the filter matches on in the map it has; not told, it follows the odometry's jump into the wrong place.
TEST(RbpfMapperTest, RelocalizeAfterATeleportKeepsTheMap) {
  const SimulatedRun& run = Loop();
  const auto room = testing::SyntheticRoom();
  const size_t mapped = run.scans.size() / 2;
  auto map_half_the_loop = [&](RbpfMapper* mapper) {
    for (size_t i = 0; i < mapped; ++i) mapper->AddScan(run.scans[i], run.odometry[i]);
  };
  const Pose2d teleported{0.5, 2.5, -1.0};  // seen from the first half's map
  const Pose2d odometry_restart{0.0, 0.0, 0.0};
  const double time = 1000.0;

  RbpfMapper told(TestOptions());
  map_half_the_loop(&told);
  const int64_t integrated_before = told.Stats().num_scans_integrated;
  told.Relocalize(teleported);
  EXPECT_EQ(told.AddScan(testing::SimulateScan(room, teleported, time), odometry_restart),
            AddScanStatus::kIntegrated);  // at once, though odometry saw no motion
  Pose2d truth = teleported, odometry = odometry_restart;
  for (int step = 1; step <= 20; ++step) {  // drive on 1 m: the filter tracks from the new pose
    const Pose2d increment{0.05, 0.0, 0.0};
    truth = Compose(truth, increment);
    odometry = Compose(odometry, increment);
    told.AddScan(testing::SimulateScan(room, truth, time + 0.1 * step), odometry);
  }
  const Pose2d estimate = told.BestPose();
  EXPECT_LT(std::hypot(estimate.x - truth.x, estimate.y - truth.y), 0.1);
  EXPECT_LT(std::abs(NormalizeAngle(estimate.theta - truth.theta)), 0.05);
  const MapperStats stats = told.Stats();
  EXPECT_EQ(stats.num_resets, 0);
  EXPECT_GT(stats.num_scans_integrated, integrated_before + 1);  // the map grew on, not restarted

  RbpfMapper not_told(TestOptions());
  map_half_the_loop(&not_told);
  not_told.AddScan(testing::SimulateScan(room, teleported, time), odometry_restart);
  const Pose2d lost = not_told.BestPose();
  EXPECT_GT(std::hypot(lost.x - teleported.x, lost.y - teleported.y), 1.0);
}

TEST(RbpfMapperTest, RelocalizeBeforeTheFirstScanPlacesTheMapFrame) {
  RbpfMapper mapper(TestOptions());
  const auto room = testing::SyntheticRoom();
  const Pose2d in_map{1.0, -0.5, 0.3};
  mapper.Relocalize(in_map);
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, in_map, 0.0), Pose2d{}), AddScanStatus::kIntegrated);
  EXPECT_EQ(mapper.BestPose().x, in_map.x);
  EXPECT_EQ(mapper.BestPose().theta, in_map.theta);

  RbpfMapper reset(TestOptions());  // a reset forgets a pending relocalization
  reset.Relocalize(in_map);
  reset.Reset();
  reset.AddScan(testing::SimulateScan(room, in_map, 0.0), Pose2d{});
  EXPECT_EQ(reset.BestPose().x, 0.0);
}

TEST(RbpfMapperTest, TunableOptionsChangeWhileMappingOthersNeedANewMapper) {
  MapperOptions options = TestOptions();
  options.linear_update_meters = 0.5;
  RbpfMapper mapper(options);
  const auto room = testing::SyntheticRoom();
  const Pose2d start{0.0, 0.0, 0.0};
  ASSERT_EQ(mapper.AddScan(testing::SimulateScan(room, start, 0.0), start), AddScanStatus::kIntegrated);
  options.linear_update_meters = 0.1;  // the threshold now lets a 0.2 m step through
  options.motion.srr = 0.05;
  mapper.UpdateTunableOptions(options);
  const Pose2d small{0.2, 0.0, 0.0};
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, small, 1.0), small), AddScanStatus::kIntegrated);
  EXPECT_EQ(mapper.Stats().num_scans_integrated, 2);  // the map was kept

  MapperOptions restart = options;
  restart.num_particles += 1;
  EXPECT_THROW(mapper.UpdateTunableOptions(restart), std::invalid_argument);
  restart = options;
  restart.grid.resolution_meters = 0.1;
  EXPECT_THROW(mapper.UpdateTunableOptions(restart), std::invalid_argument);
  MapperOptions invalid = options;
  invalid.resample_threshold = -1.0;
  EXPECT_THROW(mapper.UpdateTunableOptions(invalid), std::invalid_argument);
  EXPECT_DOUBLE_EQ(mapper.options().linear_update_meters, 0.1);
}

TEST(RbpfMapperTest, ASavedStateContinuesExactlyAsTheFilterWould) {
  const SimulatedRun& run = Loop();
  const size_t saved_at = run.scans.size() / 2;
  RbpfMapper original(TestOptions());
  for (size_t i = 0; i < saved_at; ++i) original.AddScan(run.scans[i], run.odometry[i]);
  const std::string stopped_state = original.SaveState();
  original.Relocalize(original.BestPose());  // a pending relocalization is part of the state
  const std::string state = original.SaveState();

  MapperOptions other_seed_and_threads = TestOptions();
  other_seed_and_threads.seed = 99;  // the saved random state replaces the seed's
  other_seed_and_threads.num_threads = 1;
  RbpfMapper restored(other_seed_and_threads);
  restored.AddScan(run.scans[0], run.odometry[0]);  // whatever it held is replaced
  restored.LoadState(state);
  EXPECT_EQ(restored.SaveState(), state);
  EXPECT_LT(restored.Stats().num_allocated_tiles,  // particles still share their maps' storage
            TestOptions().num_particles * restored.BestMap().NumAllocatedTiles());
  EXPECT_EQ(restored.Stats().num_allocated_tiles, original.Stats().num_allocated_tiles);

  for (size_t i = saved_at; i < run.scans.size(); ++i) {
    ASSERT_EQ(original.AddScan(run.scans[i], run.odometry[i]), restored.AddScan(run.scans[i], run.odometry[i]));
  }
  EXPECT_EQ(restored.BestMap().ToDenseGrid().probabilities, original.BestMap().ToDenseGrid().probabilities);
  EXPECT_TRUE(SameTrajectory(restored.BestTrajectory(), original.BestTrajectory()));
  EXPECT_TRUE(SameTrajectory(restored.OnlineTrajectory(), original.OnlineTrajectory()));
  EXPECT_EQ(restored.Stats().num_scans_received, original.Stats().num_scans_received);
  EXPECT_EQ(restored.Stats().num_resamplings, original.Stats().num_resamplings);
  EXPECT_EQ(restored.Stats().effective_sample_size, original.Stats().effective_sample_size);

  // A resumed run's clock and odometry start anew: the loaded filter goes on from where it stopped instead of
  // resetting, and tracks the robot through the new odometry frame.
  RbpfMapper restarted(TestOptions());
  restarted.LoadState(stopped_state);
  const double restart = run.scans[saved_at].timestamp_seconds - 0.1;
  const Pose2d new_origin = run.odometry[saved_at - 1];
  for (size_t i = saved_at; i < run.scans.size(); ++i) {
    RangeScan scan = run.scans[i];
    scan.timestamp_seconds -= restart;
    restarted.AddScan(scan, Between(new_origin, run.odometry[i]));
  }
  const Pose2d truth = run.truth.back(), estimate = restarted.BestPose();
  EXPECT_EQ(restarted.Stats().num_resets, 0);
  EXPECT_GT(restarted.Stats().num_scans_integrated, 2 * original.Stats().num_scans_integrated / 3);
  EXPECT_LT(std::hypot(estimate.x - truth.x, estimate.y - truth.y), 0.1);
  EXPECT_LT(std::abs(NormalizeAngle(estimate.theta - truth.theta)), 0.05);

  RbpfMapper empty(TestOptions());  // a filter that has seen no scan saves and loads too
  RbpfMapper from_empty(TestOptions());
  from_empty.AddScan(run.scans[0], run.odometry[0]);
  from_empty.LoadState(empty.SaveState());
  EXPECT_EQ(from_empty.Stats().num_scans_integrated, 0);
  EXPECT_EQ(from_empty.AddScan(run.scans[1], run.odometry[1]), AddScanStatus::kIntegrated);
}

TEST(RbpfMapperTest, ForeignOrDamagedStatesAreRefusedAndChangeNothing) {
  const SimulatedRun& run = Loop();
  RbpfMapper saved(TestOptions());
  for (size_t i = 0; i < 40; ++i) saved.AddScan(run.scans[i], run.odometry[i]);
  const std::string state = saved.SaveState();

  RbpfMapper mapper(TestOptions());
  for (size_t i = 0; i < 20; ++i) mapper.AddScan(run.scans[i], run.odometry[i]);
  const std::string before = mapper.SaveState();
  std::string flipped = state;
  flipped[flipped.size() / 2] ^= 0x10;
  std::string wrong_checksum_and_layout = state.substr(0, 100) + state.substr(200);
  for (const std::string& damaged :
       {std::string(), std::string("not a state at all"), state.substr(0, state.size() - 1), flipped,
        wrong_checksum_and_layout}) {
    EXPECT_THROW(mapper.LoadState(damaged), std::runtime_error);
  }
  // How the mapper's C API tells the filter alone from its own layout: by the first bytes only.
  EXPECT_TRUE(RbpfMapper::IsSavedState(state));
  EXPECT_TRUE(RbpfMapper::IsSavedState(flipped));
  EXPECT_FALSE(RbpfMapper::IsSavedState("not a state at all"));
  EXPECT_FALSE(RbpfMapper::IsSavedState(std::string()));
  MapperOptions more_particles = TestOptions();
  more_particles.num_particles += 1;
  RbpfMapper other(more_particles);
  EXPECT_THROW(other.LoadState(state), std::invalid_argument);
  MapperOptions finer = TestOptions();
  finer.grid.resolution_meters = 0.025;
  RbpfMapper finer_mapper(finer);
  EXPECT_THROW(finer_mapper.LoadState(state), std::invalid_argument);
  EXPECT_EQ(mapper.SaveState(), before);
}

TEST(RbpfMapperTest, BadScansAreRejectedWithoutSideEffects) {
  RbpfMapper mapper(TestOptions());
  const auto room = testing::SyntheticRoom();
  const Pose2d pose{0.0, 0.0, 0.0};
  RangeScan empty;
  EXPECT_EQ(mapper.AddScan(empty, pose), AddScanStatus::kRejectedEmptyScan);
  RangeScan all_invalid = testing::SimulateScan(room, pose, 0.0);
  for (float& range : all_invalid.ranges_meters) range = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(mapper.AddScan(all_invalid, pose), AddScanStatus::kNoUsableBeams);
  EXPECT_EQ(mapper.Stats().num_scans_integrated, 0);

  ASSERT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 0.0), pose),
            AddScanStatus::kIntegrated);
  RangeScan shorter = testing::SimulateScan(room, pose, 0.1);
  shorter.ranges_meters.pop_back();
  EXPECT_EQ(mapper.AddScan(shorter, pose), AddScanStatus::kRejectedBeamCountChanged);
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 0.2),
                           {std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}),
            AddScanStatus::kRejectedInvalidInput);
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 0.2), {2e4, 0.0, 0.0}),
            AddScanStatus::kRejectedInvalidInput);
  RangeScan bad_time = testing::SimulateScan(room, pose, 0.0);
  bad_time.timestamp_seconds = std::numeric_limits<double>::infinity();
  EXPECT_EQ(mapper.AddScan(bad_time, pose), AddScanStatus::kRejectedInvalidInput);
  EXPECT_EQ(mapper.Stats().num_scans_integrated, 1);
  EXPECT_EQ(mapper.Stats().num_scans_received, 7);
}

TEST(RbpfMapperTest, InvalidReadingsAreIgnoredPerBeam) {
  const auto room = testing::SyntheticRoom();
  const Pose2d pose{0.5, 0.5, 0.3};
  RangeScan with_nan = testing::SimulateScan(room, pose, 0.0);
  RangeScan with_far = with_nan;
  for (size_t i = 0; i < with_nan.ranges_meters.size(); i += 7) {
    with_nan.ranges_meters[i] = (i % 2) ? std::numeric_limits<float>::quiet_NaN()
                                        : -std::numeric_limits<float>::infinity();
    with_far.ranges_meters[i] = 1000.0f;  // beyond max_range: ignored too
  }
  RbpfMapper nan_mapper(TestOptions());
  RbpfMapper far_mapper(TestOptions());
  EXPECT_EQ(nan_mapper.AddScan(with_nan, pose), AddScanStatus::kIntegrated);
  EXPECT_EQ(far_mapper.AddScan(with_far, pose), AddScanStatus::kIntegrated);
  const DenseGrid nan_grid = nan_mapper.BestMap().ToDenseGrid();
  EXPECT_EQ(nan_grid.probabilities, far_mapper.BestMap().ToDenseGrid().probabilities);
  EXPECT_GT(nan_grid.width, 100);
  for (float p : nan_grid.probabilities) EXPECT_FALSE(std::isnan(p));
}

TEST(RbpfMapperTest, TimeJumpingBackResetsButJitterDoesNot) {
  MapperOptions options = TestOptions();
  options.backward_time_reset_seconds = 5.0;
  options.temporal_update_seconds = 0.0;  // integrate every scan
  RbpfMapper mapper(options);
  const auto room = testing::SyntheticRoom();
  const Pose2d pose{0.0, 0.0, 0.0};
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 100.0), pose),
            AddScanStatus::kIntegrated);
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 101.0), pose),
            AddScanStatus::kIntegrated);
  // 0.9 s back, as CARMEN stamp jitter: accepted (not integrated: no time passed).
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 100.1), pose),
            AddScanStatus::kBelowUpdateThresholds);
  EXPECT_EQ(mapper.Stats().num_resets, 0);
  // A bag restarted: a new map.
  EXPECT_EQ(mapper.AddScan(testing::SimulateScan(room, pose, 10.0), pose),
            AddScanStatus::kIntegratedAfterReset);
  const MapperStats stats = mapper.Stats();
  EXPECT_EQ(stats.num_resets, 1);
  EXPECT_EQ(stats.num_scans_integrated, 1);
  EXPECT_EQ(mapper.BestTrajectory().size(), 1u);
  EXPECT_EQ(mapper.PreviousSegmentTrajectory().size(), 2u);
}

TEST(RbpfMapperTest, StatsDescribeThePosterior) {
  const RunResult& result = DefaultRun();
  EXPECT_EQ(result.stats.num_particles, TestOptions().num_particles);
  EXPECT_GE(result.stats.weight_entropy, 0.0);
  EXPECT_LE(result.stats.weight_entropy, std::log(TestOptions().num_particles) + 1e-9);
  EXPECT_TRUE(std::isfinite(result.stats.pose_entropy));
  EXPECT_GT(result.stats.num_scans_integrated, 30);
  EXPECT_EQ(static_cast<int64_t>(result.trajectory.size()), result.stats.num_scans_integrated);
}

TEST(RbpfMapperTest, RejectsInvalidOptionsNamingTheField) {
  MapperOptions options;
  options.num_particles = 0;
  try {
    RbpfMapper mapper(options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_EQ(std::string(error.what()), "num_particles must be >= 1, got 0");
  }
}

}  // namespace
}  // namespace rl_slam::core
