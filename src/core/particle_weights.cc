#include "rl_slam/core/particle_weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rl_slam::core {

std::vector<double> NormalizeLogWeights(const std::vector<double>& log_weights, double gain) {
  double max_log_weight = -std::numeric_limits<double>::infinity();
  for (double log_weight : log_weights) max_log_weight = std::max(max_log_weight, log_weight);
  std::vector<double> weights(log_weights.size());
  double sum = 0.0;
  for (size_t i = 0; i < log_weights.size(); ++i) {
    weights[i] = std::exp(gain * (log_weights[i] - max_log_weight));
    sum += weights[i];
  }
  for (double& weight : weights) weight /= sum;
  return weights;
}

double EffectiveSampleSize(const std::vector<double>& weights) {
  double sum_squares = 0.0;
  for (double weight : weights) sum_squares += weight * weight;
  return 1.0 / sum_squares;
}

double WeightEntropy(const std::vector<double>& weights) {
  double entropy = 0.0;
  for (double weight : weights) {
    if (weight > 0.0) entropy -= weight * std::log(weight);
  }
  return entropy;
}

std::vector<int> SystematicResampleIndices(const std::vector<double>& weights, double offset) {
  const size_t n = weights.size();
  std::vector<int> indices;
  indices.reserve(n);
  if (n == 0) return indices;
  double cumulative = weights[0];
  size_t source = 0;
  for (size_t k = 0; k < n; ++k) {
    const double target = (offset + static_cast<double>(k)) / static_cast<double>(n);
    while (target >= cumulative && source + 1 < n) cumulative += weights[++source];
    indices.push_back(static_cast<int>(source));
  }
  return indices;
}

}  // namespace rl_slam::core
