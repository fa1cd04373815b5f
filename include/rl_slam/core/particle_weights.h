#ifndef RL_SLAM_CORE_PARTICLE_WEIGHTS_H_
#define RL_SLAM_CORE_PARTICLE_WEIGHTS_H_

#include <vector>

namespace rl_slam::core {

// w_i = exp(gain * (l_i - max_j l_j)), normalised to sum 1 (exact in log
// space: no underflow for any spread of log-weights).
std::vector<double> NormalizeLogWeights(const std::vector<double>& log_weights, double gain);

// 1 / sum(w_i^2) of normalised weights: N for uniform weights, 1 for one.
double EffectiveSampleSize(const std::vector<double>& weights);

// -sum(w_i ln w_i), nats.
double WeightEntropy(const std::vector<double>& weights);

// Systematic (low-variance) resampling: the k-th of N draws picks the
// particle whose cumulative weight first reaches (offset + k) / N.
// offset in [0, 1); particle i is drawn floor or ceil of N * w_i times.
std::vector<int> SystematicResampleIndices(const std::vector<double>& weights, double offset);

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_PARTICLE_WEIGHTS_H_
