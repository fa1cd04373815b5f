#ifndef RL_SLAM_CORE_GRID_MAP_H_
#define RL_SLAM_CORE_GRID_MAP_H_

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "rl_slam/core/mapper_options.h"

namespace rl_slam::core {

class ByteReader;
class ByteWriter;

// floor() as an int without a libm call (x86-64 without SSE4.1 has no
// floor instruction; this runs several times per beam and candidate pose).
inline int FloorToInt(double value) {
  const int truncated = static_cast<int>(value);
  return truncated - (value < truncated);
}

// One occupancy cell: log-odds occupancy plus the mean position of the beam
// end points that hit it (sub-cell accuracy for scan matching, as gmapping's
// PointAccumulator).
struct GridCell {
  float log_odds = 0.0f;
  uint32_t update_stamp = 0;  // integration that last touched this cell
  int8_t mean_dx = 0;         // hit mean - cell centre, in resolution/256
  int8_t mean_dy = 0;
  uint8_t hit_count = 0;      // saturating
  uint8_t observed = 0;       // 0: never observed (unknown)
};

// A rectangle of cell indices, inclusive bounds.
struct CellBox {
  int min_x = 0;
  int min_y = 0;
  int max_x = -1;
  int max_y = -1;
  bool empty() const { return max_x < min_x || max_y < min_y; }
  int width() const { return empty() ? 0 : max_x - min_x + 1; }
  int height() const { return empty() ? 0 : max_y - min_y + 1; }
};

// A dense copy of a map's observed bounding box, row-major, row 0 at the
// lowest y (map_server / nav_msgs::OccupancyGrid layout).
struct DenseGrid {
  int width = 0;
  int height = 0;
  double resolution_meters = 0.0;
  double origin_x_meters = 0.0;  // world position of cell (0, 0)'s corner
  double origin_y_meters = 0.0;
  std::vector<float> probabilities;  // -1 where never observed
  std::vector<int8_t> occupancy;     // -1 unknown, 0 free, 100 occupied
};

// An unbounded occupancy grid stored as 16x16-cell tiles grouped in 16x16-tile
// blocks. Copying a GridMap copies only block pointers: tiles and blocks are
// shared between copies and copied on first write (copy-on-write), so the
// particles of a filter share everything they have in common. Cell (ix, iy)
// covers [ix, ix+1) x [iy, iy+1) times the resolution, in world coordinates.
// A const GridMap may be read from several threads; writes need exclusive
// access to that GridMap object (shared storage is never written).
class GridMap {
 public:
  static constexpr int kTileBits = 4;
  static constexpr int kTileSize = 1 << kTileBits;
  static constexpr int kBlockBits = 4;  // tiles per block side, log2
  static constexpr int kBlockTiles = 1 << kBlockBits;

  explicit GridMap(const GridOptions& options);

  double resolution() const { return resolution_; }
  const GridOptions& options() const { return options_; }

  Eigen::Vector2i WorldToCell(const Eigen::Vector2d& point) const {
    return {FloorToInt(point.x() * inverse_resolution_),
            FloorToInt(point.y() * inverse_resolution_)};
  }
  Eigen::Vector2d CellCenter(int ix, int iy) const {
    return {(ix + 0.5) * resolution_, (iy + 0.5) * resolution_};
  }

  // nullptr if the cell's tile was never allocated (the cell is unknown).
  const GridCell* FindCell(int ix, int iy) const;
  // The cells of the tile holding (ix, iy), row-major kTileSize x kTileSize,
  // or nullptr if unallocated: lets a reader scan a neighbourhood inside one
  // tile with a single lookup.
  const GridCell* FindTileCells(int ix, int iy) const;

  // Occupancy probability; 0.5 for a cell never observed.
  double Probability(int ix, int iy) const;
  bool IsObserved(int ix, int iy) const;
  // Mean hit position of a cell (its centre if never hit).
  Eigen::Vector2d HitMean(int ix, int iy) const;
  Eigen::Vector2d HitMean(const GridCell& cell, int ix, int iy) const {
    constexpr double kScale = 1.0 / 256.0;
    return {(ix + 0.5 + cell.mean_dx * kScale) * resolution_,
            (iy + 0.5 + cell.mean_dy * kScale) * resolution_};
  }

  // Integrates one scan with known pose: each ray clears the cells from its
  // start to its end point (exclusive); if hits[i] the end point's cell gets
  // a hit. Each cell gets at most one update per call, a hit winning over a
  // miss, so grazing neighbour beams do not erase the walls they hit.
  void IntegrateRays(const Eigen::Vector2d& origin,
                     const std::vector<Eigen::Vector2d>& end_points,
                     const std::vector<uint8_t>& hits);

  // Cell-level updates, exposed for tests and custom sensors.
  void ApplyHit(int ix, int iy, const Eigen::Vector2d& point);
  void ApplyMiss(int ix, int iy);

  CellBox ObservedBounds() const;
  DenseGrid ToDenseGrid() const;
  // Geometric mean of max(p, 1 - p) over the observed cells: 0.5 for a map
  // with no certainty, 1 for a certain one (PAPER.md's reading of P).
  double MapConfidence() const;

  size_t NumAllocatedTiles() const;
  // Tiles this map holds that no other map shares (memory it owns alone).
  size_t NumExclusiveTiles() const;
  // Appends the address of every tile held, to count distinct tiles across
  // maps that share storage.
  void AppendTileAddresses(std::vector<const void*>* addresses) const;

  // Writes `maps` (all of one GridOptions) with each distinct block and tile once, so that maps sharing storage
  // share it again when read back: a filter's particles cost little more than one map.
  static void SaveMaps(const std::vector<const GridMap*>& maps, ByteWriter* out);
  // Reads what SaveMaps wrote. Throws std::runtime_error for damaged input.
  static std::vector<GridMap> LoadMaps(const GridOptions& options, ByteReader* in);

 private:
  struct Tile {
    std::array<GridCell, kTileSize * kTileSize> cells;
  };
  struct Block {
    std::array<std::shared_ptr<Tile>, kBlockTiles * kBlockTiles> tiles;
  };

  const Tile* FindTile(int tile_x, int tile_y) const;
  // Returns a tile this map owns exclusively, allocating or copying it.
  Tile* MutableTile(int tile_x, int tile_y);
  GridCell* MutableCell(int ix, int iy);
  void EnsureBlockCapacity(int block_x, int block_y);
  void UpdateHit(GridCell* cell, int ix, int iy, const Eigen::Vector2d& point);
  void UpdateMiss(GridCell* cell);

  template <typename Visitor>
  void ForEachObservedCell(Visitor&& visit) const;

  GridOptions options_;
  double resolution_;
  double inverse_resolution_;
  float hit_log_odds_;
  float miss_log_odds_;
  uint32_t integration_count_ = 0;
  // Block grid: blocks_[(by - block_min_y_) * block_cols_ + (bx - block_min_x_)].
  std::vector<std::shared_ptr<Block>> blocks_;
  int block_min_x_ = 0;
  int block_min_y_ = 0;
  int block_cols_ = 0;
  int block_rows_ = 0;
};

// Lookups are inline: the scan matcher spends most of its time here.
// Arithmetic right shifts are floor divisions for negative indices too
// (guaranteed by g++/clang, and by the standard from C++20).
inline const GridMap::Tile* GridMap::FindTile(int tile_x, int tile_y) const {
  const int bx = (tile_x >> kBlockBits) - block_min_x_;
  const int by = (tile_y >> kBlockBits) - block_min_y_;
  if (bx < 0 || by < 0 || bx >= block_cols_ || by >= block_rows_) return nullptr;
  const Block* block = blocks_[by * block_cols_ + bx].get();
  if (block == nullptr) return nullptr;
  const int local = ((tile_y & (kBlockTiles - 1)) << kBlockBits) | (tile_x & (kBlockTiles - 1));
  return block->tiles[local].get();
}

inline const GridCell* GridMap::FindCell(int ix, int iy) const {
  const Tile* tile = FindTile(ix >> kTileBits, iy >> kTileBits);
  if (tile == nullptr) return nullptr;
  return &tile->cells[((iy & (kTileSize - 1)) << kTileBits) | (ix & (kTileSize - 1))];
}

inline const GridCell* GridMap::FindTileCells(int ix, int iy) const {
  const Tile* tile = FindTile(ix >> kTileBits, iy >> kTileBits);
  return tile == nullptr ? nullptr : tile->cells.data();
}

inline double LogOddsToProbability(double log_odds) {
  return 1.0 / (1.0 + std::exp(-log_odds));
}
inline double ProbabilityToLogOdds(double probability) {
  return std::log(probability / (1.0 - probability));
}

}  // namespace rl_slam::core

#endif  // RL_SLAM_CORE_GRID_MAP_H_
