#include "srq/eval/sensing.hpp"

#include <gtest/gtest.h>

#include "srq/mapping/mapping_pipeline.hpp"

namespace srq::eval {
namespace {

GridGeometry unitGrid(int n) {
  GridGeometry g;
  g.origin_m = {0.0, 0.0};
  g.resolution_m = 1.0;
  g.width = n;
  g.height = n;
  return g;
}

// A triangle (1,1) (4,1) (1,4) on a 1 m grid: rows 1..3 cover x from 1 to the hypotenuse's
// largest x in the band (row 1: y in [1,2] -> x up to 4; row 2: up to 3; row 3: up to 2 -> at
// x = 2.0 exactly the cell [2,3) is included). Conservative: every touched cell.
TEST(SensingTest, RasterizeConvexMarksTouchedCells) {
  const GridGeometry g = unitGrid(6);
  std::vector<std::uint8_t> fp(g.cellCount(), 0);
  rasterizeConvex(g, {{1, 1}, {4, 1}, {1, 4}}, fp);
  auto at = [&](int i, int j) {
    return fp[static_cast<std::size_t>(j) * 6 + static_cast<std::size_t>(i)];
  };
  EXPECT_EQ(at(0, 1), 0);
  EXPECT_EQ(at(1, 1), 1);
  EXPECT_EQ(at(3, 1), 1);
  EXPECT_EQ(at(4, 1), 1);  // x = 4 at y = 1 touches cell 4's left edge
  EXPECT_EQ(at(5, 1), 0);
  EXPECT_EQ(at(3, 2), 1);
  EXPECT_EQ(at(4, 2), 0);
  EXPECT_EQ(at(2, 3), 1);
  EXPECT_EQ(at(3, 3), 0);
  EXPECT_EQ(at(1, 4), 1);  // apex (1, 4) touches row 4
  EXPECT_EQ(at(1, 5), 0);
  EXPECT_EQ(at(1, 0), 0);  // row 0 is [0, 1): the edge y = 1 belongs to row 1 (half-open)
}

//   sensor (0,0) ....|wall x in [5,6], y in [-5,5]|.... agent at (10, 0)  -> hidden
//                                                       agent at (10, 14)  -> seen
TEST(SensingTest, LineOfSightBlockedByTallShapesOnly) {
  ConvexPrism wall;
  wall.polygon_m = {{5, -5}, {6, -5}, {6, 5}, {5, 5}};
  wall.height_m = 3.0;
  auto agentAt = [](double x, double y) {
    OrientedBox b;
    b.center_m = {x, y};
    b.length_m = 1.0;
    b.width_m = 1.0;
    return toPrism(b);
  };
  EXPECT_FALSE(agentInLineOfSight(agentAt(10, 0), {wall}, {0, 0}, 50.0, 0.5));
  EXPECT_TRUE(agentInLineOfSight(agentAt(10, 14), {wall}, {0, 0}, 50.0, 0.5));
  EXPECT_FALSE(agentInLineOfSight(agentAt(10, 14), {wall}, {0, 0}, 5.0, 0.5));  // out of range
  wall.height_m = 0.3;  // a curb does not occlude
  EXPECT_TRUE(agentInLineOfSight(agentAt(10, 0), {wall}, {0, 0}, 50.0, 0.5));
}

// Fast mode: the wall's shadow is OCCLUDED, a hidden agent does not enter the raster (its cells
// stay OCCLUDED, not OCCUPIED), a visible agent is OCCUPIED and detected.
TEST(SensingTest, FastModeHidesAgentsBehindOccluders) {
  SensingOptions o;
  o.grid_size_m = 40.0;
  o.resolution_m = 0.5;
  o.range_m = 30.0;
  Sensor sensor(o, mapping::MappingOptions{});
  WorldShapes w;
  ConvexPrism wall;
  wall.polygon_m = {{5, -5}, {6, -5}, {6, 5}, {5, 5}};
  wall.height_m = 3.0;
  w.statics.push_back(wall);
  OrientedBox hidden;
  hidden.center_m = {12, 0};
  OrientedBox seen;
  seen.center_m = {0, 12};
  seen.yaw_rad = 1.5707963;
  w.agents = {toPrism(hidden), toPrism(seen)};
  const SensingResult r = sensor.sense(w, Position3d(0, 0, 1.9), Position2d(0, 0), 0.0);
  ASSERT_EQ(r.agent_detected.size(), 2u);
  EXPECT_FALSE(r.agent_detected[0]);
  EXPECT_TRUE(r.agent_detected[1]);
  EXPECT_EQ(r.grid.stateAt({5.5, 0.0}), CellState::kOccupied);
  EXPECT_EQ(r.grid.stateAt({12.0, 0.0}), CellState::kOccluded);
  EXPECT_EQ(r.grid.stateAt({0.0, 12.0}), CellState::kOccupied);
  EXPECT_EQ(r.grid.stateAt({3.0, 0.0}), CellState::kVisible);
  EXPECT_EQ(r.grid.stateAt({0.0, -12.0}), CellState::kVisible);
}

}  // namespace
}  // namespace srq::eval
