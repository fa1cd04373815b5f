#include "rl_slam/core/grid_map.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace rl_slam::core {
namespace {

GridOptions DefaultGrid() { return GridOptions{}; }

TEST(GridMapTest, UnknownUntilObserved) {
  const GridMap map(DefaultGrid());
  EXPECT_EQ(map.FindCell(3, -7), nullptr);
  EXPECT_FALSE(map.IsObserved(3, -7));
  EXPECT_DOUBLE_EQ(map.Probability(3, -7), 0.5);
  EXPECT_TRUE(map.ObservedBounds().empty());
  EXPECT_DOUBLE_EQ(map.MapConfidence(), 0.5);
}

TEST(GridMapTest, HitsAndMissesAddLogOddsAndClamp) {
  const GridOptions options = DefaultGrid();
  GridMap map(options);
  const double hit = std::log(options.hit_probability / (1 - options.hit_probability));
  const double miss = std::log(options.miss_probability / (1 - options.miss_probability));
  map.ApplyHit(-5, 2, map.CellCenter(-5, 2));
  map.ApplyHit(-5, 2, map.CellCenter(-5, 2));
  map.ApplyMiss(-5, 2);
  ASSERT_NE(map.FindCell(-5, 2), nullptr);
  EXPECT_NEAR(map.FindCell(-5, 2)->log_odds, 2 * hit + miss, 1e-6);
  EXPECT_NEAR(map.Probability(-5, 2), 1.0 / (1.0 + std::exp(-(2 * hit + miss))), 1e-6);
  for (int i = 0; i < 100; ++i) map.ApplyMiss(0, 0);
  EXPECT_NEAR(map.FindCell(0, 0)->log_odds, options.min_log_odds, 1e-6);
  for (int i = 0; i < 100; ++i) map.ApplyHit(1, 1, map.CellCenter(1, 1));
  EXPECT_NEAR(map.FindCell(1, 1)->log_odds, options.max_log_odds, 1e-6);
}

TEST(GridMapTest, HitMeanTracksSubCellPosition) {
  GridMap map(DefaultGrid());
  const Eigen::Vector2d point(0.012, 0.041);  // cell (0, 0) spans [0, 0.05)
  for (int i = 0; i < 5; ++i) map.ApplyHit(0, 0, point);
  EXPECT_NEAR((map.HitMean(0, 0) - point).norm(), 0.0, 0.05 / 128);
}

TEST(GridMapTest, RayClearsPathAndMarksEnd) {
  GridMap map(DefaultGrid());
  map.IntegrateRays({0.025, 0.025}, {{1.025, 0.025}}, {1});
  for (int x = 0; x < 20; ++x) {
    EXPECT_LT(map.Probability(x, 0), 0.5) << x;
  }
  EXPECT_GT(map.Probability(20, 0), 0.65);
  EXPECT_FALSE(map.IsObserved(21, 0));
  EXPECT_FALSE(map.IsObserved(10, 1));
  // A beam that did not return clears space but marks nothing.
  map.IntegrateRays({0.025, 0.025}, {{0.025, 1.025}}, {0});
  EXPECT_LT(map.Probability(0, 10), 0.5);
  EXPECT_FALSE(map.IsObserved(0, 20));
}

TEST(GridMapTest, OneUpdatePerCellPerScanHitWins) {
  GridMap map(DefaultGrid());
  // The second ray passes through the first ray's end cell.
  map.IntegrateRays({0.025, 0.025}, {{0.525, 0.025}, {1.025, 0.025}}, {1, 1});
  const GridOptions options = DefaultGrid();
  const double hit = std::log(options.hit_probability / (1 - options.hit_probability));
  EXPECT_NEAR(map.FindCell(10, 0)->log_odds, hit, 1e-6);
  const double miss = std::log(options.miss_probability / (1 - options.miss_probability));
  EXPECT_NEAR(map.FindCell(5, 0)->log_odds, miss, 1e-6);  // two rays, one update
}

TEST(GridMapTest, CopiesShareTilesUntilWritten) {
  GridMap original(DefaultGrid());
  original.IntegrateRays({0.0, 0.0}, {{3.0, 0.0}, {0.0, 3.0}}, {1, 1});
  const size_t tiles = original.NumAllocatedTiles();
  ASSERT_GT(tiles, 0u);
  GridMap copy = original;
  EXPECT_EQ(copy.NumExclusiveTiles(), 0u);
  copy.ApplyHit(1, 1, copy.CellCenter(1, 1));
  EXPECT_EQ(copy.NumExclusiveTiles(), 1u);  // only the written tile was copied
  EXPECT_NE(copy.FindCell(1, 1)->log_odds, original.FindCell(1, 1)->log_odds);
  EXPECT_EQ(copy.NumAllocatedTiles(), tiles);
}

TEST(GridMapTest, GrowsInAllDirections) {
  GridMap map(DefaultGrid());
  map.ApplyHit(0, 0, map.CellCenter(0, 0));
  map.ApplyHit(-4000, 3000, map.CellCenter(-4000, 3000));
  map.ApplyHit(5000, -6000, map.CellCenter(5000, -6000));
  EXPECT_TRUE(map.IsObserved(0, 0));
  EXPECT_TRUE(map.IsObserved(-4000, 3000));
  EXPECT_TRUE(map.IsObserved(5000, -6000));
  const CellBox box = map.ObservedBounds();
  EXPECT_EQ(box.min_x, -4000);
  EXPECT_EQ(box.max_x, 5000);
  EXPECT_EQ(box.min_y, -6000);
  EXPECT_EQ(box.max_y, 3000);
}

TEST(GridMapTest, DenseGridAndConfidence) {
  GridMap map(DefaultGrid());
  map.ApplyHit(2, 3, map.CellCenter(2, 3));  // p = 0.7 -> occupied
  map.ApplyMiss(4, 3);                         // p = 0.4 -> free
  const DenseGrid grid = map.ToDenseGrid();
  EXPECT_EQ(grid.width, 3);
  EXPECT_EQ(grid.height, 1);
  EXPECT_NEAR(grid.origin_x_meters, 0.1, 1e-12);
  EXPECT_NEAR(grid.origin_y_meters, 0.15, 1e-12);
  EXPECT_EQ(grid.occupancy, (std::vector<int8_t>{100, -1, 0}));
  EXPECT_NEAR(grid.probabilities[0], 0.7, 1e-6);
  EXPECT_EQ(grid.probabilities[1], -1.0f);
  EXPECT_NEAR(map.MapConfidence(), std::sqrt(0.7 * 0.6), 1e-6);
}

TEST(GridMapTest, RejectsBadOptions) {
  GridOptions options;
  options.resolution_meters = 0.0;
  EXPECT_THROW(GridMap{options}, std::invalid_argument);
}

}  // namespace
}  // namespace rl_slam::core
