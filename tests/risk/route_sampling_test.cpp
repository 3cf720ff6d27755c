#include "srq/risk/route_sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

// 10 x 10 cells of 1 m from the origin; cell (x, y) covers [x, x+1) x [y, y+1).
GridGeometry tenByTen() { return GridGeometry{{0.0, 0.0}, 1.0, 10, 10}; }

RiskGridLayers classLayers() {
  RiskGridLayers g;
  g.geometry = tenByTen();
  g.vehicle_risk.assign(100, 0.0F);
  g.pedestrian_risk.assign(100, 0.0F);
  return g;
}

// Along y = 2.5 from x = 0.25 to x = 9.25: 9 m, samples at s = 0, 0.5, ..., 9 (19 samples).
Polyline straightPath() { return Polyline({{0.25, 2.5}, {9.25, 2.5}}); }

TEST(RouteSampling, NearestReadsTheCellContainingEachSample) {
  RiskGridLayers g = classLayers();
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) {
      g.vehicle_risk[g.geometry.linearIndex({x, y})] = static_cast<float>(x);  // ramp along x
      g.pedestrian_risk[g.geometry.linearIndex({x, y})] = static_cast<float>(10 * y);
    }
  }
  const RouteRiskProfile p = sampleRouteRisk(g, straightPath(), {});
  ASSERT_EQ(p.size(), 19u);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double s = 0.5 * static_cast<double>(k);
    EXPECT_DOUBLE_EQ(p.s_m[k], s);
    EXPECT_DOUBLE_EQ(p.vehicle_risk[k], std::floor(0.25 + s)) << "s " << s;
    EXPECT_DOUBLE_EQ(p.pedestrian_risk[k], 20.0) << "row 2 at y = 2.5";
    EXPECT_DOUBLE_EQ(p.risk[k], p.vehicle_risk[k] + p.pedestrian_risk[k]);
  }
}

TEST(RouteSampling, BilinearInterpolatesBetweenCellCentres) {
  RiskGridLayers g = classLayers();
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) {
      g.vehicle_risk[g.geometry.linearIndex({x, y})] = static_cast<float>(x);
    }
  }
  RouteSamplingOptions o;
  o.interpolation = GridInterpolation::kBilinear;
  const RouteRiskProfile p = sampleRouteRisk(g, straightPath(), o);
  ASSERT_EQ(p.size(), 19u);
  for (std::size_t k = 0; k < p.size(); ++k) {
    // Cell x's centre is x + 0.5 and holds x: the ramp reads x_point - 0.5, and before the first
    // centre (x < 0.5) the edge cell repeats (0).
    const double x = 0.25 + 0.5 * static_cast<double>(k);
    EXPECT_NEAR(p.vehicle_risk[k], std::max(0.0, x - 0.5), 1e-12) << "x " << x;
  }
}

// One risky cell: nearest keeps its value wherever the route is inside it; bilinear lowers it
// everywhere but at the centre (the reason nearest is the default).
TEST(RouteSampling, BilinearAveragesASingleCellsRiskAway) {
  RiskGridLayers g = classLayers();
  g.vehicle_risk[g.geometry.linearIndex({5, 2})] = 8.0F;
  const RouteRiskProfile near = sampleRouteRisk(g, straightPath(), {});
  RouteSamplingOptions o;
  o.interpolation = GridInterpolation::kBilinear;
  const RouteRiskProfile bil = sampleRouteRisk(g, straightPath(), o);
  // Samples at x = 5.25 (s 5.0) and 5.75 (s 5.5) are in cell 5; y = 2.5 is the row's centre.
  EXPECT_DOUBLE_EQ(near.vehicle_risk[10], 8.0);
  EXPECT_DOUBLE_EQ(near.vehicle_risk[11], 8.0);
  EXPECT_DOUBLE_EQ(near.vehicle_risk[9], 0.0);
  EXPECT_DOUBLE_EQ(near.vehicle_risk[12], 0.0);
  // Bilinear: 0.25 m from the centre along x -> 8 (1 - 0.25) = 6; 0.75 m -> 8 0.25 = 2.
  EXPECT_NEAR(bil.vehicle_risk[10], 6.0, 1e-12);
  EXPECT_NEAR(bil.vehicle_risk[11], 6.0, 1e-12);
  EXPECT_NEAR(bil.vehicle_risk[9], 2.0, 1e-12);
  EXPECT_NEAR(bil.vehicle_risk[12], 2.0, 1e-12);
}

TEST(RouteSampling, CorridorTakesTheMaximumOverItsHalfWidth) {
  RiskGridLayers g = classLayers();
  g.vehicle_risk[g.geometry.linearIndex({5, 4})] = 7.0F;     // 1.5 .. 2.5 m left of the route
  g.vehicle_risk[g.geometry.linearIndex({5, 2})] = 3.0F;     // on the route
  g.pedestrian_risk[g.geometry.linearIndex({7, 0})] = 5.0F;  // 1.5 .. 2.5 m right
  RouteSamplingOptions o;
  o.corridor_half_width_m = 0.0;  // the route line: row 2 only
  RouteRiskProfile line = sampleRouteRisk(g, straightPath(), o);
  EXPECT_DOUBLE_EQ(line.vehicle_risk[10], 3.0);
  EXPECT_DOUBLE_EQ(line.pedestrian_risk[14], 0.0);
  o.corridor_half_width_m = 1.0;  // y in [1.5, 3.5]: rows 1..3
  RouteRiskProfile p = sampleRouteRisk(g, straightPath(), o);
  EXPECT_DOUBLE_EQ(p.vehicle_risk[10], 3.0);
  EXPECT_DOUBLE_EQ(p.pedestrian_risk[14], 0.0);
  o.corridor_half_width_m = 1.6;  // y in [0.9, 4.1]: rows 0..4
  p = sampleRouteRisk(g, straightPath(), o);
  EXPECT_DOUBLE_EQ(p.vehicle_risk[10], 7.0) << "the larger of the two cells in the corridor";
  EXPECT_DOUBLE_EQ(p.vehicle_risk[11], 7.0);
  EXPECT_DOUBLE_EQ(p.vehicle_risk[9], 0.0);
  // x = 7.25 (s 7.0) and 7.75 (s 7.5) in column 7.
  EXPECT_DOUBLE_EQ(p.pedestrian_risk[14], 5.0);
  EXPECT_DOUBLE_EQ(p.pedestrian_risk[15], 5.0);
  EXPECT_DOUBLE_EQ(p.pedestrian_risk[13], 0.0);
}

// A producer without class layers: its one risk layer counts for both classes.
TEST(RouteSampling, OneRiskLayerIsTakenAsBothClasses) {
  RiskGridLayers g;
  g.geometry = tenByTen();
  g.risk.assign(100, 0.0F);
  g.risk[g.geometry.linearIndex({3, 2})] = 4.0F;
  const RouteRiskProfile p = sampleRouteRisk(g, straightPath(), {});
  // x = 3.25 (s 3.0), 3.75 (s 3.5).
  EXPECT_DOUBLE_EQ(p.vehicle_risk[6], 4.0);
  EXPECT_DOUBLE_EQ(p.pedestrian_risk[6], 4.0);
  EXPECT_DOUBLE_EQ(p.vehicle_risk[7], 4.0);
  EXPECT_DOUBLE_EQ(p.vehicle_risk[5], 0.0);
  EXPECT_DOUBLE_EQ(p.risk[6], 8.0);
}

TEST(RouteSampling, TheLayoutFollowsTheRouteStep) {
  const RiskGridLayers g = classLayers();
  RouteSamplingOptions o;
  o.step_m = 2.0;  // 9 m: s 0, 2, 4, 6, 8
  const RouteRiskProfile p = sampleRouteRisk(g, straightPath(), o);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_DOUBLE_EQ(p.s_m.back(), 8.0);
}

TEST(RouteSampling, ARouteLeavingTheGridIsAnError) {
  const RiskGridLayers g = classLayers();
  try {
    (void)sampleRouteRisk(g, Polyline({{5.0, 5.0}, {12.0, 5.0}}), {});
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("route s 5.00 m"), std::string::npos) << e.what();
  }
  // Inside along the route, but the corridor leaves the grid.
  RouteSamplingOptions o;
  o.corridor_half_width_m = 3.0;
  EXPECT_THROW((void)sampleRouteRisk(g, straightPath(), o), ValidationError);
}

// With `covered`, a route leaving the grid is no error: the samples whose corridor leaves it
// read 0 and are marked, for the caller to fill (the frame pipeline's assessed profile).
TEST(RouteSampling, CoveredMarksTheSamplesOutsideTheGrid) {
  RiskGridLayers g = classLayers();
  g.vehicle_risk.assign(100, 3.0F);
  g.pedestrian_risk.assign(100, 1.0F);
  std::vector<bool> covered;
  // (5, 5) -> (12, 5): s = 0..7; x = 5 + s is inside for s < 5.
  const RouteRiskProfile p = sampleRouteRisk(g, Polyline({{5.0, 5.0}, {12.0, 5.0}}), {}, &covered);
  ASSERT_EQ(p.size(), 15u);
  ASSERT_EQ(covered.size(), 15u);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const bool inside = p.s_m[k] < 5.0;
    EXPECT_EQ(covered[k], inside) << "s " << p.s_m[k];
    EXPECT_DOUBLE_EQ(p.vehicle_risk[k], inside ? 3.0 : 0.0);
    EXPECT_DOUBLE_EQ(p.pedestrian_risk[k], inside ? 1.0 : 0.0);
  }
}

TEST(RouteSampling, InvalidOptionsAndEmptyPathsAreRejected) {
  const RiskGridLayers g = classLayers();
  RouteSamplingOptions o;
  o.step_m = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.rfind("step_m", 0), 0u);
  EXPECT_THROW((void)sampleRouteRisk(g, straightPath(), o), InvalidArgument);
  o = {};
  o.corridor_half_width_m = -1.0;
  EXPECT_THROW((void)sampleRouteRisk(g, straightPath(), o), InvalidArgument);
  EXPECT_THROW((void)sampleRouteRisk(g, Polyline(), {}), InvalidArgument);
  RiskGridLayers bad = classLayers();
  bad.vehicle_risk.resize(99);
  EXPECT_THROW((void)sampleRouteRisk(bad, straightPath(), {}), InvalidArgument);
}

// The window of the straight path: samples at x = 0.25 .. 9.25 on y = 2.5 lie in cells x 0..9 of
// row 2; one cell more for bilinear gives rows 1..3, clipped to columns 0..9. A corridor of
// 0.6 m reaches y 1.9 .. 3.1 (rows 1..3, then 0..4 with the pad); a 2 m margin two rows more.
TEST(RouteSamplingWindow, BoundsTheCellsTheSamplingReads) {
  const GridGeometry g = tenByTen();
  const CellWindow w = routeSamplingWindow(g, straightPath(), {});
  EXPECT_EQ(w.lo.x(), 0);
  EXPECT_EQ(w.hi.x(), 9);
  EXPECT_EQ(w.lo.y(), 1);
  EXPECT_EQ(w.hi.y(), 3);
  RouteSamplingOptions wide;
  wide.corridor_half_width_m = 0.6;
  const CellWindow c = routeSamplingWindow(g, straightPath(), wide);
  EXPECT_EQ(c.lo.y(), 0);
  EXPECT_EQ(c.hi.y(), 4);
  const CellWindow m = routeSamplingWindow(g, straightPath(), {}, 2.0);
  EXPECT_EQ(m.lo.y(), 0);  // 2 - 1 - 2, clipped
  EXPECT_EQ(m.hi.y(), 5);
  // A path that misses the grid: the empty window.
  EXPECT_TRUE(routeSamplingWindow(g, Polyline({{20.0, 20.0}, {30.0, 20.0}}), {}).empty());
  EXPECT_THROW((void)routeSamplingWindow(g, straightPath(), {}, -1.0), InvalidArgument);
  EXPECT_THROW((void)routeSamplingWindow(g, Polyline(), {}), InvalidArgument);
}

// Layers cropped to the window sample to the whole raster's profile, bit for bit, for both
// interpolations (nearest exactly, bilinear to rounding) and a diagonal corridor; and a path
// leaving the raster is uncovered at the same samples. (A point within rounding of a cell edge can
// fall on either side once the raster is re-placed, here as through any GridMap's centre and
// length: the paths keep off the edges, so the values, random per cell, must agree exactly.)
TEST(RouteSamplingWindow, CroppedLayersSampleToTheWholeRastersProfile) {
  const GridGeometry g{{-3.0, 4.0}, 0.2, 120, 90};
  RiskGridLayers whole;
  whole.geometry = g;
  whole.vehicle_risk.resize(g.cellCount());
  whole.pedestrian_risk.resize(g.cellCount());
  for (std::size_t i = 0; i < g.cellCount(); ++i) {
    whole.vehicle_risk[i] = static_cast<float>((i * 7919) % 101);
    whole.pedestrian_risk[i] = static_cast<float>((i * 104729) % 37);
  }
  for (const GridInterpolation interp :
       {GridInterpolation::kNearest, GridInterpolation::kBilinear}) {
    RouteSamplingOptions o;
    o.interpolation = interp;
    o.corridor_half_width_m = 0.3;
    for (const Polyline& path : {Polyline({{-2.013, 5.037}, {10.071, 14.029}, {14.043, 12.017}}),
                                 Polyline({{0.011, 8.093}, {30.0, 8.093}})}) {  // leaves at x 21
      const CellWindow w = routeSamplingWindow(g, path, o);
      ASSERT_FALSE(w.empty());
      EXPECT_LT(static_cast<std::size_t>(w.width() * w.height()), g.cellCount() / 2);
      RiskGridLayers crop;
      crop.vehicle_risk = cropGrid(FloatGrid{g, whole.vehicle_risk}, w).values;
      const FloatGrid p = cropGrid(FloatGrid{g, whole.pedestrian_risk}, w);
      crop.geometry = p.geometry;
      crop.pedestrian_risk = p.values;
      std::vector<bool> cov_whole;
      std::vector<bool> cov_crop;
      const RouteRiskProfile a = sampleRouteRisk(whole, path, o, &cov_whole);
      const RouteRiskProfile b = sampleRouteRisk(crop, path, o, &cov_crop);
      EXPECT_EQ(cov_whole, cov_crop) << toString(interp);
      if (interp == GridInterpolation::kNearest) {
        EXPECT_EQ(a.vehicle_risk, b.vehicle_risk);
        EXPECT_EQ(a.pedestrian_risk, b.pedestrian_risk);
        continue;
      }
      // Bilinear weights come from the offset to the origin: equal to rounding.
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_NEAR(a.vehicle_risk[k], b.vehicle_risk[k], 1e-9 * (1.0 + a.vehicle_risk[k]));
        EXPECT_NEAR(a.pedestrian_risk[k], b.pedestrian_risk[k],
                    1e-9 * (1.0 + a.pedestrian_risk[k]));
      }
    }
  }
}

TEST(CropGrid, CopiesTheWindowsRowsAndPlacesItsOrigin) {
  FloatGrid f = FloatGrid::zeros(GridGeometry{{1.0, 2.0}, 0.5, 4, 3});
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    f.values[i] = static_cast<float>(i);  // cell (x, y) holds 4 y + x
  }
  const FloatGrid c = cropGrid(f, {CellIndex(1, 1), CellIndex(2, 2)});
  EXPECT_EQ(c.geometry.width, 2);
  EXPECT_EQ(c.geometry.height, 2);
  EXPECT_DOUBLE_EQ(c.geometry.origin_m.x(), 1.5);
  EXPECT_DOUBLE_EQ(c.geometry.origin_m.y(), 2.5);
  EXPECT_EQ(c.values, (std::vector<float>{5.0F, 6.0F, 9.0F, 10.0F}));
  // Clipped to the grid; an empty window gives an empty grid.
  const FloatGrid e = cropGrid(f, {CellIndex(3, -5), CellIndex(9, 0)});
  EXPECT_EQ(e.values, (std::vector<float>{3.0F}));
  EXPECT_TRUE(cropGrid(f, {CellIndex(2, 2), CellIndex(1, 1)}).values.empty());
}

TEST(ValidateRiskGrid, NamesTheLayerAndCellOfABadValue) {
  RiskGridLayers g = classLayers();
  EXPECT_NO_THROW(validateRiskGrid(g));
  g.pedestrian_risk[g.geometry.linearIndex({4, 7})] = -0.5F;
  try {
    validateRiskGrid(g);
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("pedestrian_risk: cell (4, 7) is -0.5"), std::string::npos)
        << e.what();
  }
  g = classLayers();
  g.vehicle_risk[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  g = classLayers();
  g.vehicle_risk[3] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  g = classLayers();
  g.vehicle_risk[3] = -std::numeric_limits<float>::infinity();
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  g = classLayers();
  g.vehicle_risk[3] = -std::numeric_limits<float>::denorm_min();  // negative, however small
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  // The extremes of the valid range pass: -0.0 (== 0) and the largest finite float.
  g = classLayers();
  g.vehicle_risk[3] = -0.0F;
  g.pedestrian_risk[5] = std::numeric_limits<float>::max();
  EXPECT_NO_THROW(validateRiskGrid(g));
}

TEST(ValidateRiskGrid, RejectsMissingLayersSizesAndGeometry) {
  RiskGridLayers g;
  g.geometry = tenByTen();
  EXPECT_THROW(validateRiskGrid(g), ValidationError) << "no layer";
  g.vehicle_risk.assign(100, 0.0F);
  EXPECT_THROW(validateRiskGrid(g), ValidationError) << "one class layer only";
  g.risk.assign(100, 0.0F);
  EXPECT_NO_THROW(validateRiskGrid(g));
  g.risk.resize(50);
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  g = classLayers();
  g.geometry.resolution_m = 0.0;
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
  g = classLayers();
  g.geometry.origin_m.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validateRiskGrid(g), ValidationError);
}

}  // namespace
}  // namespace srq::risk
