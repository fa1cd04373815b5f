#include "rl_slam/core/map_posterior.h"

#include <vector>

#include <gtest/gtest.h>

namespace rl_slam::core {
namespace {

// A 10 x 10 grid of 0.1 m cells at (-0.5, -0.5), free except the listed (row, col) cells.
DenseGrid GridWithOccupied(const std::vector<std::pair<int, int>>& cells, double origin_x = -0.5) {
  DenseGrid grid;
  grid.width = grid.height = 10;
  grid.resolution_meters = 0.1;
  grid.origin_x_meters = origin_x;
  grid.origin_y_meters = -0.5;
  grid.occupancy.assign(100, 0);
  grid.probabilities.assign(100, 0.2f);
  for (const auto& [row, col] : cells) grid.occupancy[row * 10 + col] = 100;
  return grid;
}

std::vector<std::pair<int, int>> Row(int row, int count) {
  std::vector<std::pair<int, int>> cells;
  for (int col = 0; col < count; ++col) cells.emplace_back(row, col);
  return cells;
}

TEST(MapPosteriorTest, OccupiedCellCentres) {
  DenseGrid grid = GridWithOccupied({{0, 0}, {3, 7}});
  grid.occupancy[5] = -1;  // unknown is not occupied
  const std::vector<CellCentre> centres = OccupiedCellCentres(grid);
  ASSERT_EQ(centres.size(), 2u);
  EXPECT_NEAR(centres[0].x, -0.45, 1e-12);
  EXPECT_NEAR(centres[0].y, -0.45, 1e-12);
  EXPECT_NEAR(centres[1].x, 0.25, 1e-12);
  EXPECT_NEAR(centres[1].y, -0.15, 1e-12);
}

TEST(MapPosteriorTest, FirstPassesThenOnlyChangesAboveThresholds) {
  PosteriorChangeFilter filter;
  EXPECT_TRUE(filter.Passes(GridWithOccupied(Row(0, 8)), 0.6, 0.25, 0.25));
  // 2 of 8 cells new: 0.25 is not above the threshold; nor is a change of P by 0.2.
  std::vector<std::pair<int, int>> two_more = Row(0, 8);
  two_more.insert(two_more.end(), {{1, 0}, {1, 1}});
  EXPECT_FALSE(filter.Passes(GridWithOccupied(two_more), 0.8, 0.25, 0.25));
  // 3 of 8 changed (against the last passed map, not the last seen): passes, and becomes the reference.
  two_more.emplace_back(1, 2);
  EXPECT_TRUE(filter.Passes(GridWithOccupied(two_more), 0.6, 0.25, 0.25));
  EXPECT_FALSE(filter.Passes(GridWithOccupied(two_more), 0.6, 0.25, 0.25));
  EXPECT_TRUE(filter.Passes(GridWithOccupied(two_more), 0.9, 0.25, 0.25));  // P moved by 0.3
  EXPECT_FALSE(filter.Passes(GridWithOccupied(two_more), 0.9, 0.0, 0.0));  // nothing changed at all
  filter.Reset();
  EXPECT_TRUE(filter.Passes(GridWithOccupied(two_more), 0.9, 0.25, 0.25));
}

TEST(MapPosteriorTest, CellsCompareInWorldCoordinates) {
  PosteriorChangeFilter filter;
  ASSERT_TRUE(filter.Passes(GridWithOccupied({{2, 3}}), 0.7, 0.25, 0.0));
  // The grid grew by one column to the left: the same world cell, one column further right.
  DenseGrid grown = GridWithOccupied({{2, 4}}, -0.6);
  EXPECT_FALSE(filter.Passes(grown, 0.7, 0.25, 0.0));
  EXPECT_TRUE(filter.Passes(GridWithOccupied({{2, 4}}), 0.7, 0.25, 0.0));
}

}  // namespace
}  // namespace rl_slam::core
