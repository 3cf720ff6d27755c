// The 2D ray caster: exact traversal sequences (Amanatides & Woo, tie rule, grid edge), the edge
// rules of computeVisibility, footprint cleaning, and the per-height evidence rules of
// evidenceVisibility on hand-built beams.
#include "srq/mapping/visibility_raster.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <utility>

#include "srq/base/errors.hpp"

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

// evidenceVisibility: a sensor 2 m above flat ground (z = 0) at the centre of a 41 x 41 grid of
// 1 m cells, beams along +x (row 20). Heights above ground are linear along a beam, so the part
// below a target height H starts at t0 = r (h_s - H) / (h_s - h_p).
struct Beams {
  GridGeometry g = unitGrid(41, 41);
  Position3d sensor{20.5, 20.5, 2.0};
  FloatGrid ground = FloatGrid::zeros(g);
  std::vector<std::uint8_t> fp = std::vector<std::uint8_t>(g.cellCount(), 0);
  VisibilityOptions o = plainOptions();
  std::vector<VisibilityGrid> run(const std::vector<Point3f>& pts, std::vector<double> h) const {
    PointCloud c;
    c.xyz = pts;
    return evidenceVisibility(g, fp, c, sensor, ground, 0.0, h, o);
  }
};

/// Cells x_lo..x_hi of the beams' row 20: OCCLUDED before first_seen, VISIBLE from it on.
void expectRowSeenFrom(const VisibilityGrid& v, int x_lo, int x_hi, int first_seen) {
  for (int x = x_lo; x <= x_hi; ++x) {
    EXPECT_EQ(v.at({x, 20}), x >= first_seen ? CellState::kVisible : CellState::kOccluded)
        << "cell x = " << x;
  }
}

TEST(EvidenceVisibility, GroundReturnSeesTheTailBelowTheTargetHeight) {
  Beams b;
  // A ground return 10 m out (x = 30.5): below H = 1 m from t0 = 10 * (2 - 1) / 2 = 5 m, i.e.
  // cells 25..30 of row 20; below H = 1.5 m from t0 = 2.5 m (cells 23..30).
  const auto v = b.run({Point3f(30.5F, 20.5F, 0.0F)}, {1.0, 1.5});
  for (int x = 21; x <= 24; ++x) {
    EXPECT_EQ(v[0].at({x, 20}), CellState::kOccluded) << x;  // the beam was above 1 m there
  }
  for (int x = 25; x <= 30; ++x) {
    EXPECT_EQ(v[0].at({x, 20}), CellState::kVisible) << x;
  }
  EXPECT_EQ(v[0].at({31, 20}), CellState::kOccluded);  // no beam beyond the return
  EXPECT_EQ(v[1].at({22, 20}), CellState::kOccluded);
  EXPECT_EQ(v[1].at({23, 20}), CellState::kVisible);
  EXPECT_EQ(v[0].at({20, 20}), CellState::kVisible);  // the sensor's cell
  // Only the one beam: 6 + the sensor's cell for 1 m, 8 + 1 for 1.5 m.
  EXPECT_EQ(v[0].count(CellState::kVisible), 7U);
  EXPECT_EQ(v[1].count(CellState::kVisible), 9U);
}

TEST(EvidenceVisibility, LowObstaclesDoNotHideTallerTargets) {
  // A 0.5 m curb cell at x = 24 (footprint) hit at 0.4 m, 4 m out, and a beam over it to the
  // ground at x = 34.5 (14 m out): the cells behind the curb are seen; with 2D line of sight the
  // curb would shadow all of them. Behind the curb's return the beam counts only below
  // H - behind_obstacle_margin_m: from t0 = 14 * (2 - 0.8) / 2 = 8.4 m (cells 29..34); without
  // the margin from t0 = 14 * (2 - 1) / 2 = 7 m (cells 27..34).
  for (const double margin : {0.2, 0.0}) {
    Beams b;
    b.o.behind_obstacle_margin_m = margin;
    b.fp[b.g.linearIndex({24, 20})] = 1;
    const auto v = b.run({Point3f(24.5F, 20.5F, 0.4F), Point3f(34.5F, 20.5F, 0.0F)}, {1.0});
    EXPECT_EQ(v[0].at({24, 20}), CellState::kOccupied);
    SCOPED_TRACE("margin " + std::to_string(margin));
    expectRowSeenFrom(v[0], 25, 34, margin > 0.0 ? 29 : 27);
    // The curb's own beam ends on it (no obstacle return before it), so no margin: below 1 m
    // from t0 = 4 * (2 - 1) / (2 - 0.4) = 2.5 m (cells 23..24).
    EXPECT_EQ(v[0].at({23, 20}), CellState::kVisible);
    EXPECT_EQ(v[0].at({22, 20}), CellState::kOccluded);
  }
}

TEST(EvidenceVisibility, BehindAnObstacleTheMarginApplies) {
  // A car's hood hit at 1.0 m, 5 m out (x = 25.5), and a beam that passed over it (at
  // 2 - 2 * 5 / 12 = 1.17 m) to the ground at x = 32.5, 12 m out. Below H = 1 m from
  // t0 = 12 * (2 - 1) / 2 = 6 m, i.e. right behind the car (cells 26..32), but behind the car's
  // return only below 0.8 m: from t0 = 12 * 1.2 / 2 = 7.2 m (cells 28..32). The ground return's
  // own cell is seen either way (the beam ended on the ground there). A return one cell before
  // the end is the same surface, not an obstacle passed: a beam to the ground at x = 26.5 next to
  // the car's return keeps its whole interval (t0 = 6 * (2 - 1) / 2 = 3 m: cells 23..26).
  Beams b;
  b.fp[b.g.linearIndex({25, 20})] = 1;
  const auto v = b.run({Point3f(25.5F, 20.5F, 1.0F), Point3f(32.5F, 20.5F, 0.0F)}, {1.0});
  expectRowSeenFrom(v[0], 26, 32, 28);
  EXPECT_EQ(v[0].at({33, 20}), CellState::kOccluded);
  Beams near;
  const auto w = near.run({Point3f(25.5F, 20.5F, 1.2F), Point3f(26.5F, 20.5F, 0.0F)}, {1.0});
  for (int x = 23; x <= 26; ++x) {
    EXPECT_EQ(w[0].at({x, 20}), CellState::kVisible) << x;
  }
  EXPECT_EQ(w[0].at({22, 20}), CellState::kOccluded);
  // The margin must leave something of every target height.
  Beams bad;
  bad.o.behind_obstacle_margin_m = 1.0;
  EXPECT_THROW(bad.run({}, {1.0}), InvalidArgument);
}

TEST(EvidenceVisibility, UnderOrThroughAnObstacleTheBeamIsNoEvidenceForAWhile) {
  // A car's roof hit at 1.5 m, 5 m out (x = 25.5), and a beam below it there (at
  // 2 - 2 * 5 / 12 = 1.17 m: through the car's windows) to the ground at x = 32.5, 12 m out.
  // Past the roof's radial bin (from 5 m) the beam is no evidence for through_obstacle_shadow_m
  // (5 m): it counts again from 10 m, below 0.8 m (the margin, from 7.2 m): cells 30..32. With
  // the rule off it counts from 7.2 m (cells 28..32), as a beam over the car would.
  for (const double shadow_m : {5.0, 0.0}) {
    Beams b;
    b.o.through_obstacle_shadow_m = shadow_m;
    b.fp[b.g.linearIndex({25, 20})] = 1;
    const auto v = b.run({Point3f(25.5F, 20.5F, 1.5F), Point3f(32.5F, 20.5F, 0.0F)}, {1.0});
    SCOPED_TRACE("shadow " + std::to_string(shadow_m));
    expectRowSeenFrom(v[0], 26, 32, shadow_m > 0.0 ? 30 : 28);
  }
  // The ground return's own cell stays seen however short the beam's resumed part: to the
  // ground at x = 28.5 (8 m), suspended from 5 m to 10 m, so only its end cell.
  Beams c;
  c.fp[c.g.linearIndex({25, 20})] = 1;
  const auto w = c.run({Point3f(25.5F, 20.5F, 1.5F), Point3f(28.5F, 20.5F, 0.0F)}, {1.0});
  EXPECT_EQ(w[0].at({28, 20}), CellState::kVisible);
  for (int x = 26; x <= 27; ++x) {
    EXPECT_EQ(w[0].at({x, 20}), CellState::kOccluded) << x;
  }
  Beams bad;
  bad.o.through_obstacle_shadow_m = -1.0;
  EXPECT_THROW(bad.run({}, {1.0}), InvalidArgument);
}

TEST(EvidenceVisibility, TheLowestGroundAlongTheBeamCounts) {
  // Flat ground at 0 but a 0.5 m dip in the cell x = 25 (a gutter, or the road behind a parked
  // car seen from a sidewalk). A ground return 10 m out (x = 30.5) whose beam crosses the dip:
  // its height is taken above -0.5 m (h_s = 2.5, h_p = 0.5), so below H = 1 m only from
  // t0 = 10 * 1.5 / 2 = 7.5 m (cells 28..30) instead of from 5 m (cells 25..30). A ground return
  // 3 m out (x = 23.5), short of the dip, keeps its interval: from 1.5 m (cells 22..23).
  Beams b;
  b.ground.at({25, 20}) = -0.5F;
  const auto v = b.run({Point3f(30.5F, 20.5F, 0.0F)}, {1.0});
  expectRowSeenFrom(v[0], 21, 30, 28);
  Beams s;
  s.ground.at({25, 20}) = -0.5F;
  const auto w = s.run({Point3f(23.5F, 20.5F, 0.0F)}, {1.0});
  EXPECT_EQ(w[0].at({21, 20}), CellState::kOccluded);
  EXPECT_EQ(w[0].at({22, 20}), CellState::kVisible);
  EXPECT_EQ(w[0].at({23, 20}), CellState::kVisible);
}

TEST(EvidenceVisibility, ReturnsFarBeyondTheRangeAreBeamsThroughIt) {
  // Returns beyond max_range_m are kept (their beams crossed the range), at any distance: 1e7 m
  // and 1e30 m out (a spurious return), on the ground, must neither overflow a cell or bin
  // index (undefined behaviour; x86 happens to give INT_MIN) nor claim more than their beams'
  // part within the range.
  // Both run along +x at 2 m, 1e-6 of a radian down: never below 1 m within 20 m, so only the
  // sensor's cell; the 1e7 m one in the vehicle raster of H = 2.5 m (above the sensor) sees its
  // whole row within the range.
  Beams b;
  b.o.max_range_m = 20.0;
  const auto v = b.run(
      {Point3f(1e7F, 20.5F, 0.0F), Point3f(1e30F, 20.5F, 0.0F), Point3f(-1e30F, -1e30F, 1e30F)},
      {1.0, 2.5});
  EXPECT_EQ(v[0].count(CellState::kVisible), 1U);
  for (int x = 21; x <= 40; ++x) {
    EXPECT_EQ(v[1].at({x, 20}), CellState::kVisible) << x;
  }
}

TEST(EvidenceVisibility, ReturnsAboveTheTargetGiveNoEvidence) {
  Beams b;
  // A wall hit at 1.8 m, 5 m out: the beam never came below 1 m; nothing behind or before is seen
  // for that height. For H = 2.5 m (above the sensor) the whole beam counts.
  b.fp[b.g.linearIndex({25, 20})] = 1;
  const auto v = b.run({Point3f(25.5F, 20.5F, 1.8F)}, {1.0, 2.5});
  EXPECT_EQ(v[0].count(CellState::kVisible), 1U);  // the sensor's cell only
  EXPECT_EQ(v[0].at({25, 20}), CellState::kOccupied);
  EXPECT_EQ(v[1].at({21, 20}), CellState::kVisible);
  EXPECT_EQ(v[1].at({24, 20}), CellState::kVisible);
  EXPECT_EQ(v[1].at({26, 20}), CellState::kOccluded);  // behind the wall
}

TEST(EvidenceVisibility, NoReturnsNoEvidence) {
  Beams b;
  // Empty and 3-point clouds: only the sensor's cell (and nothing at all where there was no
  // beam: directions without returns are not seen).
  EXPECT_EQ(b.run({}, {1.0})[0].count(CellState::kVisible), 1U);
  const auto v = b.run({Point3f(20.5F, 30.5F, 0.0F)}, {1.0});
  EXPECT_EQ(v[0].at({20, 30}), CellState::kVisible);
  EXPECT_EQ(v[0].at({30, 20}), CellState::kOccluded);
  EXPECT_EQ(v[0].at({20, 10}), CellState::kOccluded);
  // An obstacle on the sensor's cell blocks it too.
  b.fp[b.g.linearIndex({20, 20})] = 1;
  EXPECT_EQ(b.run({}, {1.0})[0].count(CellState::kVisible), 0U);
}

TEST(EvidenceVisibility, RangeLimitAndGround) {
  Beams b;
  b.o.max_range_m = 8.2;
  // A ground return at 10 m lies beyond the range: its beam counts up to the range (cells 25..28,
  // centres 5..8 m), not beyond. Raised ground (1 m everywhere) lowers the sensor to 1 m above it:
  // a return on it (z = 1) sees the whole beam for H = 1.5.
  const auto v = b.run({Point3f(30.5F, 20.5F, 0.0F)}, {1.0});
  EXPECT_EQ(v[0].count(CellState::kVisible), 5U);
  EXPECT_EQ(v[0].at({28, 20}), CellState::kVisible);
  EXPECT_EQ(v[0].at({29, 20}), CellState::kOccluded);
  EXPECT_EQ(v[0].at({30, 20}), CellState::kOccluded);
  Beams raised;
  std::fill(raised.ground.values.begin(), raised.ground.values.end(), 1.0F);
  const auto w = raised.run({Point3f(26.5F, 20.5F, 1.0F)}, {1.5});
  for (int x = 20; x <= 26; ++x) {
    EXPECT_EQ(w[0].at({x, 20}), CellState::kVisible) << x;
  }
}

TEST(EvidenceVisibility, InvalidInputs) {
  Beams b;
  PointCloud c;
  EXPECT_THROW(evidenceVisibility(b.g, b.fp, c, {-3.0, 2.0, 2.0}, b.ground, 0.0, {1.0}, b.o),
               InvalidArgument);
  EXPECT_THROW(evidenceVisibility(b.g, std::vector<std::uint8_t>(3, 0), c, b.sensor, b.ground, 0.0,
                                  {1.0}, b.o),
               InvalidArgument);
  EXPECT_THROW(evidenceVisibility(b.g, b.fp, c, b.sensor, b.ground, 0.0, {0.0}, b.o),
               InvalidArgument);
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

// The closing is the textbook one, cell by cell: dilate(c) = some obstacle cell within r
// (Chebyshev) of c, the plane outside the grid empty; closed(c) = dilate set on the whole
// (2r+1)^2 square around c. Random footprints, several radii and grid shapes (one row, one
// column, narrower than a window), against that definition.
TEST(CleanFootprint, ClosingIsDilationThenErosionCellByCell) {
  std::mt19937 rng(11);
  for (const int r : {1, 2, 3}) {
    for (const auto& wh : {std::pair{40, 33}, std::pair{7, 5}, std::pair{1, 1}, std::pair{3, 60},
                           std::pair{57, 1}, std::pair{2, 2}}) {
      // Plain ints, not a structured binding: Clang 14 cannot capture bindings in the lambdas.
      const int w = wh.first;
      const int h = wh.second;
      SCOPED_TRACE("r " + std::to_string(r) + ", " + std::to_string(w) + "x" + std::to_string(h));
      const GridGeometry g = unitGrid(w, h);
      std::vector<std::uint8_t> fp(g.cellCount(), 0);
      std::bernoulli_distribution set(0.25);
      for (auto& c : fp) {
        c = set(rng) ? 1 : 0;
      }
      auto at = [&](int x, int y) {
        return x >= 0 && y >= 0 && x < w && y < h && fp[g.linearIndex({x, y})] != 0U;
      };
      auto dilated = [&](int x, int y) {
        for (int dy = -r; dy <= r; ++dy) {
          for (int dx = -r; dx <= r; ++dx) {
            if (at(x + dx, y + dy)) {
              return true;
            }
          }
        }
        return false;
      };
      std::vector<std::uint8_t> want(fp.size(), 0);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          bool all = true;
          for (int dy = -r; dy <= r && all; ++dy) {
            for (int dx = -r; dx <= r && all; ++dx) {
              all = dilated(x + dx, y + dy);
            }
          }
          want[g.linearIndex({x, y})] = all ? 1 : 0;
        }
      }
      VisibilityOptions o;
      o.closing_radius_cells = r;
      o.min_occluder_area_m2 = 0.0;  // closing only
      cleanFootprint(g, fp, o);
      EXPECT_EQ(fp, want);
    }
  }
}

}  // namespace
}  // namespace srq::mapping
