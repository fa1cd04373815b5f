#include "rl_slam/core/map_posterior.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "rl_slam/core/byte_stream.h"

namespace rl_slam::core {
namespace {

bool IsOccupied(const DenseGrid& grid, int row, int col) {
  return grid.occupancy[static_cast<size_t>(row) * grid.width + col] == 100;
}

// Keys of the occupied cells in world cell coordinates, so that maps with different origins compare.
std::vector<int64_t> OccupiedKeys(const DenseGrid& grid) {
  std::vector<int64_t> keys;
  const int64_t col0 = std::lround(grid.origin_x_meters / grid.resolution_meters);
  const int64_t row0 = std::lround(grid.origin_y_meters / grid.resolution_meters);
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      if (IsOccupied(grid, row, col)) keys.push_back(((row0 + row) << 32) ^ ((col0 + col) & 0xffffffff));
    }
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace

std::vector<CellCentre> OccupiedCellCentres(const DenseGrid& grid) {
  std::vector<CellCentre> centres;
  for (int row = 0; row < grid.height; ++row) {
    for (int col = 0; col < grid.width; ++col) {
      if (!IsOccupied(grid, row, col)) continue;
      centres.push_back({grid.origin_x_meters + (col + 0.5) * grid.resolution_meters,
                         grid.origin_y_meters + (row + 0.5) * grid.resolution_meters});
    }
  }
  return centres;
}

bool PosteriorChangeFilter::Passes(const DenseGrid& grid, double confidence, double confidence_threshold,
                                   double occupied_change_threshold) {
  std::vector<int64_t> occupied = OccupiedKeys(grid);
  if (has_reference_ && std::abs(confidence - reference_confidence_) <= confidence_threshold) {
    std::vector<int64_t> changed;
    std::set_symmetric_difference(occupied.begin(), occupied.end(), reference_occupied_.begin(),
                                  reference_occupied_.end(), std::back_inserter(changed));
    const double changed_fraction = static_cast<double>(changed.size()) /
                                    static_cast<double>(std::max<size_t>(reference_occupied_.size(), 1));
    if (changed_fraction <= occupied_change_threshold) return false;
  }
  has_reference_ = true;
  reference_confidence_ = confidence;
  reference_occupied_ = std::move(occupied);
  return true;
}

void PosteriorChangeFilter::Reset() {
  has_reference_ = false;
  reference_occupied_.clear();
}

void PosteriorChangeFilter::Save(ByteWriter* out) const {
  out->Put<uint8_t>(has_reference_);
  out->Put(reference_confidence_);
  out->Put<uint64_t>(reference_occupied_.size());
  out->PutBytes(reference_occupied_.data(), reference_occupied_.size() * sizeof(int64_t));
}

void PosteriorChangeFilter::Load(ByteReader* in) {
  const bool has_reference = in->Get<uint8_t>() != 0;
  const double reference_confidence = in->Get<double>();
  std::vector<int64_t> reference_occupied(in->GetCount(sizeof(int64_t)));
  in->GetBytes(reference_occupied.data(), reference_occupied.size() * sizeof(int64_t));
  if (!std::is_sorted(reference_occupied.begin(), reference_occupied.end())) {
    throw std::runtime_error("damaged posterior reference");
  }
  has_reference_ = has_reference;
  reference_confidence_ = reference_confidence;
  reference_occupied_ = std::move(reference_occupied);
}

}  // namespace rl_slam::core
