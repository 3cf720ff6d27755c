// The 2D ray caster: exact traversal sequences (Amanatides & Woo, tie rule, grid edge), the edge
// rules of computeVisibility, no-return azimuths, footprint cleaning.
#include "srq/mapping/visibility_raster.hpp"

#include <gtest/gtest.h>

#include "srq/risk/errors.hpp"

namespace srq::mapping {
namespace {

GridGeometry unitGrid(int w, int h) {
  GridGeometry g;
  g.origin_m = Position2d(0, 0);
  g.resolution_m = 1.0;
  g.width = w;
  g.height = h;
  return g;
}

std::vector<std::pair<int, int>> asPairs(const std::vector<CellIndex>& cells) {
  std::vector<std::pair<int, int>> out;
  for (const auto& c : cells) {
    out.emplace_back(c.x(), c.y());
  }
  return out;
}

using Cells = std::vector<std::pair<int, int>>;

//   y
//   3 . . . .
//   2 . . x E      from S (0.5, 0.5) to E (3.5, 2.5), slope 2/3: the line crosses x = 1 at
//   1 . x x .      y = 0.83, y = 1 at x = 1.25, x = 2 at y = 1.5, y = 2 at x = 2.75, x = 3 at 2.17
//   0 S x . .
//     0 1 2 3 x
TEST(TraverseCells, HandComputedSequence) {
  const GridGeometry g = unitGrid(5, 5);
  EXPECT_EQ(asPairs(traverseCells(g, {0.5, 0.5}, {3.5, 2.5})),
            (Cells{{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {3, 2}}));
  // Reverse direction, negative steps: (3.5, 0.5) -> (0.5, 2.1).
  EXPECT_EQ(asPairs(traverseCells(g, {3.5, 0.5}, {0.5, 2.1})),
            (Cells{{3, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}, {0, 2}}));
  // A single cell and an axis-aligned ray.
  EXPECT_EQ(asPairs(traverseCells(g, {2.2, 2.2}, {2.8, 2.9})), (Cells{{2, 2}}));
  EXPECT_EQ(asPairs(traverseCells(g, {0.5, 4.5}, {3.5, 4.5})),
            (Cells{{0, 4}, {1, 4}, {2, 4}, {3, 4}}));
}

TEST(TraverseCells, ExactCornerStepsXFirst) {
  // The diagonal passes exactly through the corners (1, 1) and (2, 2).
  EXPECT_EQ(asPairs(traverseCells(unitGrid(3, 3), {0.5, 0.5}, {2.5, 2.5})),
            (Cells{{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}));
}

TEST(TraverseCells, MapEdge) {
  // Starts outside (skipped), stops when it leaves the 2 x 2 grid.
  EXPECT_EQ(asPairs(traverseCells(unitGrid(2, 2), {-1.5, 0.5}, {4.5, 0.5})),
            (Cells{{0, 0}, {1, 0}}));
  // Entirely outside: nothing.
  EXPECT_TRUE(traverseCells(unitGrid(2, 2), {-3, 5}, {-1, 7}).empty());
  // Non-zero origin and 0.2 m cells: (0.1, 0.1) -> (0.5, 0.1) from origin (-1, -1).
  GridGeometry g;
  g.origin_m = Position2d(-1, -1);
  g.resolution_m = 0.2;
  g.width = 10;
  g.height = 10;
  EXPECT_EQ(asPairs(traverseCells(g, {0.1, 0.1}, {0.5, 0.1})), (Cells{{5, 5}, {6, 5}, {7, 5}}));
}

VisibilityOptions plainOptions() {
  VisibilityOptions o;
  o.max_range_m = 100.0;
  return o;
}

//   11 x 11 cells of 1 m, sensor S at the centre (5.5, 5.5), one obstacle cell # at (8, 5):
//   row 5:  . . . . . S v v # o o      v visible, # occupied, o occluded behind it
TEST(ComputeVisibility, EdgeRulesObstacleOccupiedBehindOccluded) {
  const GridGeometry g = unitGrid(11, 11);
  std::vector<std::uint8_t> fp(g.cellCount(), 0);
  fp[g.linearIndex({8, 5})] = 1;
  const VisibilityGrid v = computeVisibility(g, fp, {5.5, 5.5}, plainOptions());
  EXPECT_EQ(v.at({5, 5}), CellState::kVisible);  // the sensor's own cell
  EXPECT_EQ(v.at({6, 5}), CellState::kVisible);
  EXPECT_EQ(v.at({7, 5}), CellState::kVisible);
  EXPECT_EQ(v.at({8, 5}), CellState::kOccupied);
  EXPECT_EQ(v.at({9, 5}), CellState::kOccluded);
  EXPECT_EQ(v.at({10, 5}), CellState::kOccluded);
  EXPECT_EQ(v.at({0, 0}), CellState::kVisible);  // corners reached (border cells included)
  EXPECT_EQ(v.at({10, 10}), CellState::kVisible);
  EXPECT_EQ(v.at({0, 5}), CellState::kVisible);
  EXPECT_EQ(v.count(CellState::kOccupied), 1U);
}

TEST(ComputeVisibility, ObstacleInTheSensorCellDoesNotBlind) {
  const GridGeometry g = unitGrid(5, 5);
  std::vector<std::uint8_t> fp(g.cellCount(), 0);
  fp[g.linearIndex({2, 2})] = 1;
  const VisibilityGrid v = computeVisibility(g, fp, {2.5, 2.5}, plainOptions());
  EXPECT_EQ(v.at({2, 2}), CellState::kOccupied);
  EXPECT_EQ(v.count(CellState::kVisible), 24U);
}

TEST(ComputeVisibility, RangeLimitUsesCellCentres) {
  const GridGeometry g = unitGrid(11, 11);
  const std::vector<std::uint8_t> fp(g.cellCount(), 0);
  VisibilityOptions o;
  o.max_range_m = 4.2;
  const VisibilityGrid v = computeVisibility(g, fp, {5.5, 5.5}, o);
  EXPECT_EQ(v.at({5, 9}), CellState::kVisible);    // centre 4 m away
  EXPECT_EQ(v.at({5, 10}), CellState::kOccluded);  // 5 m: never observed
  EXPECT_EQ(v.at({7, 8}), CellState::kVisible);    // 3.6 m
  EXPECT_EQ(v.at({8, 8}), CellState::kOccluded);   // 4.24 m > 4.2: the ray ends before it
  EXPECT_EQ(v.at({9, 8}), CellState::kOccluded);   // 5 m
}

TEST(ComputeVisibility, AzimuthsWithoutReturnsAreVisibleOnlyToTheirRange) {
  const GridGeometry g = unitGrid(41, 41);
  const std::vector<std::uint8_t> fp(g.cellCount(), 0);
  VisibilityOptions o;
  o.max_range_m = 100.0;
  o.no_return_visible_range_m = 5.0;
  // 4 bins: [-pi, -pi/2), [-pi/2, 0), [0, pi/2), [pi/2, pi); no return in the third (x+, y+).
  const AzimuthRanges ranges = {30.0F, 30.0F, 0.0F, 30.0F};
  const VisibilityGrid v = computeVisibility(g, fp, {20.5, 20.5}, o, ranges);
  EXPECT_EQ(v.at({23, 23}), CellState::kVisible);   // 4.2 m, quadrant without returns
  EXPECT_EQ(v.at({30, 30}), CellState::kOccluded);  // 14 m, same quadrant: not to infinity
  EXPECT_EQ(v.at({10, 30}), CellState::kVisible);   // 14 m, a quadrant with returns
  EXPECT_EQ(v.at({30, 10}), CellState::kVisible);
}

TEST(ComputeVisibility, InvalidInputs) {
  const GridGeometry g = unitGrid(5, 5);
  const std::vector<std::uint8_t> fp(g.cellCount(), 0);
  EXPECT_THROW(computeVisibility(g, fp, {-1.0, 2.0}, plainOptions()), InvalidArgument);
  EXPECT_THROW(computeVisibility(g, std::vector<std::uint8_t>(3, 0), {2, 2}, plainOptions()),
               InvalidArgument);
  VisibilityOptions bad;
  bad.height_min_m = 3.0;
  EXPECT_THROW(computeVisibility(g, fp, {2, 2}, bad), InvalidArgument);
}

TEST(CleanFootprint, SpeckleRemovedGapsClosed) {
  GridGeometry g = unitGrid(12, 8);
  g.resolution_m = 0.2;
  std::vector<std::uint8_t> fp(g.cellCount(), 0);
  fp[g.linearIndex({1, 6})] = 1;  // isolated speckle (0.04 m^2 < 0.08)
  fp[g.linearIndex({3, 3})] = 1;  // two fragments with a one-cell gap
  fp[g.linearIndex({5, 3})] = 1;
  fp[g.linearIndex({9, 1})] = 1;  // a two-cell blob (0.08 m^2): kept
  fp[g.linearIndex({10, 1})] = 1;
  VisibilityOptions o;  // closing radius 1, min area 0.08 m^2
  cleanFootprint(g, fp, o);
  EXPECT_EQ(fp[g.linearIndex({1, 6})], 0);
  EXPECT_EQ(fp[g.linearIndex({3, 3})], 1);
  EXPECT_EQ(fp[g.linearIndex({4, 3})], 1);  // gap closed
  EXPECT_EQ(fp[g.linearIndex({5, 3})], 1);
  EXPECT_EQ(fp[g.linearIndex({9, 1})], 1);
  EXPECT_EQ(fp[g.linearIndex({10, 1})], 1);
  EXPECT_EQ(std::count(fp.begin(), fp.end(), 1), 5);
  // Closing never erodes at the border: a border cell pair stays.
  std::vector<std::uint8_t> edge(g.cellCount(), 0);
  edge[g.linearIndex({0, 0})] = 1;
  edge[g.linearIndex({1, 0})] = 1;
  cleanFootprint(g, edge, o);
  EXPECT_EQ(std::count(edge.begin(), edge.end(), 1), 2);
}

}  // namespace
}  // namespace srq::mapping
