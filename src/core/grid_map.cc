#include "rl_slam/core/grid_map.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "rl_slam/core/byte_stream.h"

namespace rl_slam::core {
namespace {

constexpr int kCellsPerBlockBits = GridMap::kTileBits + GridMap::kBlockBits;
constexpr int kMeanWindow = 32;  // hits averaged before the mean starts to forget

// Another map in another thread may just have copied this storage and
// dropped its reference; use_count() is a relaxed load, so this fence orders
// that thread's reads of the old contents before our writes.
void AcquireSoleOwnership() { std::atomic_thread_fence(std::memory_order_acquire); }

int8_t ClampToInt8(double value) {
  return static_cast<int8_t>(std::clamp(std::lround(value), -128L, 127L));
}

}  // namespace

GridMap::GridMap(const GridOptions& options)
    : options_(options),
      resolution_(options.resolution_meters),
      inverse_resolution_(1.0 / options.resolution_meters),
      hit_log_odds_(static_cast<float>(ProbabilityToLogOdds(options.hit_probability))),
      miss_log_odds_(static_cast<float>(ProbabilityToLogOdds(options.miss_probability))) {
  options.Validate();
}

void GridMap::EnsureBlockCapacity(int block_x, int block_y) {
  if (block_cols_ > 0 && block_x >= block_min_x_ && block_y >= block_min_y_ &&
      block_x < block_min_x_ + block_cols_ && block_y < block_min_y_ + block_rows_) {
    return;
  }
  // Grow by a margin so that a robot driving on does not regrow every scan.
  constexpr int kMargin = 2;
  int new_min_x = block_x - kMargin, new_min_y = block_y - kMargin;
  int new_max_x = block_x + kMargin, new_max_y = block_y + kMargin;
  if (block_cols_ > 0) {
    new_min_x = std::min(new_min_x, block_min_x_);
    new_min_y = std::min(new_min_y, block_min_y_);
    new_max_x = std::max(new_max_x, block_min_x_ + block_cols_ - 1);
    new_max_y = std::max(new_max_y, block_min_y_ + block_rows_ - 1);
  }
  const int new_cols = new_max_x - new_min_x + 1;
  const int new_rows = new_max_y - new_min_y + 1;
  std::vector<std::shared_ptr<Block>> grown(static_cast<size_t>(new_cols) * new_rows);
  for (int by = 0; by < block_rows_; ++by) {
    for (int bx = 0; bx < block_cols_; ++bx) {
      const int gx = bx + block_min_x_ - new_min_x;
      const int gy = by + block_min_y_ - new_min_y;
      grown[gy * new_cols + gx] = std::move(blocks_[by * block_cols_ + bx]);
    }
  }
  blocks_ = std::move(grown);
  block_min_x_ = new_min_x;
  block_min_y_ = new_min_y;
  block_cols_ = new_cols;
  block_rows_ = new_rows;
}

GridMap::Tile* GridMap::MutableTile(int tile_x, int tile_y) {
  const int block_x = tile_x >> kBlockBits;
  const int block_y = tile_y >> kBlockBits;
  EnsureBlockCapacity(block_x, block_y);
  std::shared_ptr<Block>& block =
      blocks_[(block_y - block_min_y_) * block_cols_ + (block_x - block_min_x_)];
  if (!block) {
    block = std::make_shared<Block>();
  } else if (block.use_count() > 1) {
    block = std::make_shared<Block>(*block);
  } else {
    AcquireSoleOwnership();
  }
  const int local = ((tile_y & (kBlockTiles - 1)) << kBlockBits) | (tile_x & (kBlockTiles - 1));
  std::shared_ptr<Tile>& tile = block->tiles[local];
  if (!tile) {
    tile = std::make_shared<Tile>();
  } else if (tile.use_count() > 1) {
    tile = std::make_shared<Tile>(*tile);
  } else {
    AcquireSoleOwnership();
  }
  return tile.get();
}

GridCell* GridMap::MutableCell(int ix, int iy) {
  Tile* tile = MutableTile(ix >> kTileBits, iy >> kTileBits);
  return &tile->cells[((iy & (kTileSize - 1)) << kTileBits) | (ix & (kTileSize - 1))];
}

double GridMap::Probability(int ix, int iy) const {
  const GridCell* cell = FindCell(ix, iy);
  if (cell == nullptr || !cell->observed) return 0.5;
  return LogOddsToProbability(cell->log_odds);
}

bool GridMap::IsObserved(int ix, int iy) const {
  const GridCell* cell = FindCell(ix, iy);
  return cell != nullptr && cell->observed;
}

Eigen::Vector2d GridMap::HitMean(int ix, int iy) const {
  const GridCell* cell = FindCell(ix, iy);
  if (cell == nullptr) return CellCenter(ix, iy);
  return HitMean(*cell, ix, iy);
}

void GridMap::UpdateHit(GridCell* cell, int ix, int iy, const Eigen::Vector2d& point) {
  cell->log_odds = std::min(cell->log_odds + hit_log_odds_,
                            static_cast<float>(options_.max_log_odds));
  cell->observed = 1;
  if (cell->hit_count < 255) ++cell->hit_count;
  const int window = std::min<int>(cell->hit_count, kMeanWindow);
  const double dx = (point.x() * inverse_resolution_ - (ix + 0.5)) * 256.0;
  const double dy = (point.y() * inverse_resolution_ - (iy + 0.5)) * 256.0;
  cell->mean_dx = ClampToInt8(cell->mean_dx + (dx - cell->mean_dx) / window);
  cell->mean_dy = ClampToInt8(cell->mean_dy + (dy - cell->mean_dy) / window);
}

void GridMap::UpdateMiss(GridCell* cell) {
  cell->log_odds = std::max(cell->log_odds + miss_log_odds_,
                            static_cast<float>(options_.min_log_odds));
  cell->observed = 1;
}

void GridMap::ApplyHit(int ix, int iy, const Eigen::Vector2d& point) {
  UpdateHit(MutableCell(ix, iy), ix, iy, point);
}

void GridMap::ApplyMiss(int ix, int iy) { UpdateMiss(MutableCell(ix, iy)); }

void GridMap::IntegrateRays(const Eigen::Vector2d& origin,
                            const std::vector<Eigen::Vector2d>& end_points,
                            const std::vector<uint8_t>& hits) {
  const uint32_t stamp = ++integration_count_;
  for (size_t i = 0; i < end_points.size(); ++i) {
    if (!hits[i]) continue;
    const Eigen::Vector2i c = WorldToCell(end_points[i]);
    GridCell* cell = MutableCell(c.x(), c.y());
    if (cell->update_stamp == stamp) continue;
    cell->update_stamp = stamp;
    UpdateHit(cell, c.x(), c.y(), end_points[i]);
  }

  const Eigen::Vector2i start = WorldToCell(origin);
  // Rays walk through few tiles: remember the last one to skip lookups.
  int cached_tile_x = 0, cached_tile_y = 0;
  Tile* cached_tile = nullptr;
  for (const Eigen::Vector2d& end_point : end_points) {
    const Eigen::Vector2i end = WorldToCell(end_point);
    // Bresenham from start to end, end cell excluded.
    int x = start.x(), y = start.y();
    const int dx = std::abs(end.x() - x), dy = -std::abs(end.y() - y);
    const int step_x = x < end.x() ? 1 : -1, step_y = y < end.y() ? 1 : -1;
    int error = dx + dy;
    while (x != end.x() || y != end.y()) {
      const int tile_x = x >> kTileBits, tile_y = y >> kTileBits;
      if (cached_tile == nullptr || tile_x != cached_tile_x || tile_y != cached_tile_y) {
        cached_tile = MutableTile(tile_x, tile_y);
        cached_tile_x = tile_x;
        cached_tile_y = tile_y;
      }
      GridCell& cell =
          cached_tile->cells[((y & (kTileSize - 1)) << kTileBits) | (x & (kTileSize - 1))];
      if (cell.update_stamp != stamp) {
        cell.update_stamp = stamp;
        UpdateMiss(&cell);
      }
      const int doubled_error = 2 * error;
      if (doubled_error >= dy) {
        error += dy;
        x += step_x;
      }
      if (doubled_error <= dx) {
        error += dx;
        y += step_y;
      }
    }
  }
}

template <typename Visitor>
void GridMap::ForEachObservedCell(Visitor&& visit) const {
  for (int by = 0; by < block_rows_; ++by) {
    for (int bx = 0; bx < block_cols_; ++bx) {
      const Block* block = blocks_[by * block_cols_ + bx].get();
      if (block == nullptr) continue;
      for (int t = 0; t < kBlockTiles * kBlockTiles; ++t) {
        const Tile* tile = block->tiles[t].get();
        if (tile == nullptr) continue;
        const int tile_x = ((bx + block_min_x_) << kBlockBits) + (t & (kBlockTiles - 1));
        const int tile_y = ((by + block_min_y_) << kBlockBits) + (t >> kBlockBits);
        for (int c = 0; c < kTileSize * kTileSize; ++c) {
          const GridCell& cell = tile->cells[c];
          if (!cell.observed) continue;
          visit((tile_x << kTileBits) + (c & (kTileSize - 1)),
                (tile_y << kTileBits) + (c >> kTileBits), cell);
        }
      }
    }
  }
}

CellBox GridMap::ObservedBounds() const {
  CellBox box;
  bool first = true;
  ForEachObservedCell([&](int ix, int iy, const GridCell&) {
    if (first) {
      box = {ix, iy, ix, iy};
      first = false;
      return;
    }
    box.min_x = std::min(box.min_x, ix);
    box.min_y = std::min(box.min_y, iy);
    box.max_x = std::max(box.max_x, ix);
    box.max_y = std::max(box.max_y, iy);
  });
  return box;
}

DenseGrid GridMap::ToDenseGrid() const {
  const CellBox box = ObservedBounds();
  DenseGrid grid;
  grid.width = box.width();
  grid.height = box.height();
  grid.resolution_meters = resolution_;
  grid.origin_x_meters = box.empty() ? 0.0 : box.min_x * resolution_;
  grid.origin_y_meters = box.empty() ? 0.0 : box.min_y * resolution_;
  const size_t num_cells = static_cast<size_t>(grid.width) * grid.height;
  grid.probabilities.assign(num_cells, -1.0f);
  grid.occupancy.assign(num_cells, -1);
  ForEachObservedCell([&](int ix, int iy, const GridCell& cell) {
    const size_t index = static_cast<size_t>(iy - box.min_y) * grid.width + (ix - box.min_x);
    const double probability = LogOddsToProbability(cell.log_odds);
    grid.probabilities[index] = static_cast<float>(probability);
    grid.occupancy[index] = probability > options_.occupied_probability ? 100 : 0;
  });
  return grid;
}

double GridMap::MapConfidence() const {
  double sum_log_confidence = 0.0;
  size_t num_observed = 0;
  ForEachObservedCell([&](int, int, const GridCell& cell) {
    const double p = LogOddsToProbability(cell.log_odds);
    sum_log_confidence += std::log(std::max(p, 1.0 - p));
    ++num_observed;
  });
  if (num_observed == 0) return 0.5;
  return std::exp(sum_log_confidence / static_cast<double>(num_observed));
}

size_t GridMap::NumAllocatedTiles() const {
  size_t count = 0;
  for (const auto& block : blocks_) {
    if (!block) continue;
    for (const auto& tile : block->tiles) count += tile != nullptr;
  }
  return count;
}

size_t GridMap::NumExclusiveTiles() const {
  size_t count = 0;
  for (const auto& block : blocks_) {
    if (!block) continue;
    const bool block_shared = block.use_count() > 1;
    for (const auto& tile : block->tiles) {
      count += tile != nullptr && !block_shared && tile.use_count() == 1;
    }
  }
  return count;
}

void GridMap::AppendTileAddresses(std::vector<const void*>* addresses) const {
  for (const auto& block : blocks_) {
    if (!block) continue;
    for (const auto& tile : block->tiles) {
      if (tile) addresses->push_back(tile.get());
    }
  }
}

namespace {

// Index of `item` in the table, adding it on first sight; -1 for none.
template <typename T>
int32_t TableIndex(const std::shared_ptr<T>& item, std::unordered_map<const T*, int32_t>* indices,
                   std::vector<const T*>* table) {
  if (!item) return -1;
  const auto [it, added] = indices->emplace(item.get(), static_cast<int32_t>(table->size()));
  if (added) table->push_back(item.get());
  return it->second;
}

template <typename T>
std::shared_ptr<T> TableEntry(int32_t index, const std::vector<std::shared_ptr<T>>& table) {
  if (index == -1) return nullptr;
  if (index < 0 || static_cast<size_t>(index) >= table.size()) throw std::runtime_error("bad map index");
  return table[index];
}

}  // namespace

void GridMap::SaveMaps(const std::vector<const GridMap*>& maps, ByteWriter* out) {
  static_assert(std::is_trivially_copyable<Tile>::value && sizeof(GridCell) == 12,
                "tiles are written as their bytes");
  std::unordered_map<const Block*, int32_t> block_indices;
  std::unordered_map<const Tile*, int32_t> tile_indices;
  std::vector<const Block*> blocks;
  std::vector<const Tile*> tiles;
  std::vector<std::vector<int32_t>> map_blocks;
  for (const GridMap* map : maps) {
    map_blocks.emplace_back();
    for (const auto& block : map->blocks_) map_blocks.back().push_back(TableIndex(block, &block_indices, &blocks));
  }
  std::vector<int32_t> block_tiles;
  for (const Block* block : blocks) {
    for (const auto& tile : block->tiles) block_tiles.push_back(TableIndex(tile, &tile_indices, &tiles));
  }
  out->Put<uint64_t>(tiles.size());
  for (const Tile* tile : tiles) out->PutBytes(tile->cells.data(), sizeof(Tile));
  out->Put<uint64_t>(blocks.size());
  out->PutBytes(block_tiles.data(), block_tiles.size() * sizeof(int32_t));
  out->Put<uint64_t>(maps.size());
  for (size_t i = 0; i < maps.size(); ++i) {
    const GridMap& map = *maps[i];
    out->Put<uint32_t>(map.integration_count_);
    out->Put<int32_t>(map.block_min_x_);
    out->Put<int32_t>(map.block_min_y_);
    out->Put<int32_t>(map.block_cols_);
    out->Put<int32_t>(map.block_rows_);
    out->PutBytes(map_blocks[i].data(), map_blocks[i].size() * sizeof(int32_t));
  }
}

std::vector<GridMap> GridMap::LoadMaps(const GridOptions& options, ByteReader* in) {
  std::vector<std::shared_ptr<Tile>> tiles(in->GetCount(sizeof(Tile)));
  for (auto& tile : tiles) {
    tile = std::make_shared<Tile>();
    in->GetBytes(tile->cells.data(), sizeof(Tile));
  }
  std::vector<std::shared_ptr<Block>> blocks(in->GetCount(sizeof(int32_t) * kBlockTiles * kBlockTiles));
  for (auto& block : blocks) {
    block = std::make_shared<Block>();
    for (auto& tile : block->tiles) tile = TableEntry(in->Get<int32_t>(), tiles);
  }
  std::vector<GridMap> maps;
  const size_t num_maps = in->GetCount(5 * sizeof(int32_t));
  for (size_t i = 0; i < num_maps; ++i) {
    GridMap map(options);
    map.integration_count_ = in->Get<uint32_t>();
    map.block_min_x_ = in->Get<int32_t>();
    map.block_min_y_ = in->Get<int32_t>();
    map.block_cols_ = in->Get<int32_t>();
    map.block_rows_ = in->Get<int32_t>();
    if (map.block_cols_ < 0 || map.block_rows_ < 0 || (map.block_cols_ == 0) != (map.block_rows_ == 0) ||
        static_cast<uint64_t>(map.block_cols_) * map.block_rows_ > in->Remaining() / sizeof(int32_t)) {
      throw std::runtime_error("bad map layout");
    }
    map.blocks_.resize(static_cast<size_t>(map.block_cols_) * map.block_rows_);
    for (auto& block : map.blocks_) block = TableEntry(in->Get<int32_t>(), blocks);
    maps.push_back(std::move(map));
  }
  return maps;
}

}  // namespace rl_slam::core
