#ifndef RL_SLAM_CORE_MAP_POSTERIOR_H_
#define RL_SLAM_CORE_MAP_POSTERIOR_H_

#include <cstdint>
#include <vector>

#include "rl_slam/core/grid_map.h"

namespace rl_slam::core {

// What the reward uses of the best map: the centres of its occupied cells (occupancy 100), with the confidence P.
struct CellCentre {
  double x = 0.0;
  double y = 0.0;
};
std::vector<CellCentre> OccupiedCellCentres(const DenseGrid& grid);

// Hands a map posterior on only when it changed enough: the paper refreshes the reward's map only when the
// posterior changed by more than 0.25, and a map per step would cost more than the reward itself.
class PosteriorChangeFilter {
 public:
  // True for the first posterior since construction or Reset(), when P differs from the last passed one by more
  // than `confidence_threshold`, or when the occupied cells that appeared or vanished since the last passed one
  // exceed `occupied_change_threshold` times its count. A passed posterior becomes the new reference.
  bool Passes(const DenseGrid& grid, double confidence, double confidence_threshold,
              double occupied_change_threshold);
  void Reset();
  // The reference, for a filter that goes on in another process (the Python bindings' saved state). Load throws
  // std::runtime_error for damaged input and then changes nothing.
  void Save(ByteWriter* out) const;
  void Load(ByteReader* in);

 private:
  bool has_reference_ = false;
  double reference_confidence_ = 0.0;
  std::vector<int64_t> reference_occupied_;  // sorted cell keys
};

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_MAP_POSTERIOR_H_
