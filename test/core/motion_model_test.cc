#include "rl_slam/core/motion_model.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace rl_slam::core {
namespace {

TEST(Pose2dTest, ComposeAndBetweenAreInverse) {
  const Pose2d a{1.0, -2.0, 2.5};
  const Pose2d b{-0.3, 0.7, -2.9};
  const Pose2d back = Compose(a, Between(a, b));
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(NormalizeAngle(back.theta - b.theta), 0.0, 1e-12);
  EXPECT_NEAR(NormalizeAngle(3.0 * M_PI), -M_PI, 1e-12);
}

TEST(MotionModelTest, NoiseFollowsGmappingFormula) {
  MotionModelOptions options;
  options.srr = 0.1;
  options.srt = 0.2;
  options.str = 0.3;
  options.stt = 0.4;
  const MotionModel model(options);
  const MotionNoise noise = model.NoiseFor({0.6, -0.8, 0.5});
  EXPECT_NEAR(noise.x_stddev, 0.1 * 0.6 + 0.3 * 0.5 + 0.3 * 0.1 * 0.8, 1e-12);
  EXPECT_NEAR(noise.y_stddev, 0.1 * 0.8 + 0.3 * 0.5 + 0.3 * 0.1 * 0.6, 1e-12);
  EXPECT_NEAR(noise.theta_stddev, 0.4 * 0.5 + 0.2 * 1.0, 1e-12);
}

TEST(MotionModelTest, SampleStatisticsMatchAnalyticMeanAndSpread) {
  const MotionModel model(MotionModelOptions{});
  const Pose2d odometry_before{2.0, 1.0, M_PI / 2.0};
  const Pose2d increment{1.0, 0.2, 0.3};
  const Pose2d odometry_after = Compose(odometry_before, increment);
  const Pose2d particle{0.0, 0.0, 0.0};  // the particle's frame differs from odom
  const MotionNoise expected = model.NoiseFor(increment);

  std::mt19937_64 rng(7);
  constexpr int kSamples = 200000;
  std::vector<Pose2d> local(kSamples);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (Pose2d& sample : local) {
    // The particle starts at the identity, so its new pose is the noisy increment.
    sample = model.Sample(particle, odometry_before, odometry_after, rng);
    mean += Eigen::Vector3d(sample.x, sample.y, sample.theta);
  }
  mean /= kSamples;
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
  for (const Pose2d& sample : local) {
    const Eigen::Vector3d d = Eigen::Vector3d(sample.x, sample.y, sample.theta) - mean;
    variance += d.cwiseProduct(d);
  }
  variance /= kSamples - 1;
  // Standard errors of the mean are < 0.0006 here; 5 sigma bounds.
  EXPECT_NEAR(mean.x(), increment.x, 0.003);
  EXPECT_NEAR(mean.y(), increment.y, 0.003);
  EXPECT_NEAR(mean.z(), increment.theta, 0.003);
  EXPECT_NEAR(std::sqrt(variance.x()), expected.x_stddev, 0.02 * expected.x_stddev);
  EXPECT_NEAR(std::sqrt(variance.y()), expected.y_stddev, 0.02 * expected.y_stddev);
  EXPECT_NEAR(std::sqrt(variance.z()), expected.theta_stddev, 0.02 * expected.theta_stddev);
}

TEST(MotionModelTest, NoMotionMeansNoNoise) {
  const MotionModel model(MotionModelOptions{});
  std::mt19937_64 rng(1);
  const Pose2d particle{1.0, 2.0, 0.5};
  const Pose2d odometry{3.0, 4.0, -1.0};
  const Pose2d sampled = model.Sample(particle, odometry, odometry, rng);
  EXPECT_DOUBLE_EQ(sampled.x, particle.x);
  EXPECT_DOUBLE_EQ(sampled.y, particle.y);
  EXPECT_DOUBLE_EQ(sampled.theta, particle.theta);
}

TEST(MotionModelTest, RejectsNegativeNoise) {
  MotionModelOptions options;
  options.srt = -0.1;
  EXPECT_THROW(MotionModel{options}, std::invalid_argument);
}

}  // namespace
}  // namespace rl_slam::core
