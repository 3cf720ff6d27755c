#include "srq/eval/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace srq::eval {
namespace {

OrientedBox box(double x, double y, double yaw, double l, double w, double h = 1.5) {
  OrientedBox b;
  b.center_m = {x, y};
  b.yaw_rad = yaw;
  b.length_m = l;
  b.width_m = w;
  b.height_m = h;
  return b;
}

TEST(ShapesTest, BoxCornersAreCcwAndExact) {
  const auto c = box(1.0, 2.0, std::numbers::pi / 2, 4.0, 2.0).corners();
  ASSERT_EQ(c.size(), 4u);
  // Heading +y: rear-right corner is (x + 1, y - 2).
  EXPECT_NEAR(c[0].x(), 2.0, 1e-12);
  EXPECT_NEAR(c[0].y(), 0.0, 1e-12);
  EXPECT_TRUE(isConvexCcw(c));
}

//   +----+ +----+      gap 0.1 m along x: apart; moved 0.2 m closer: overlap
//   | a  | | b  |
//   +----+ +----+
TEST(ShapesTest, AxisAlignedBoxesOverlapOnlyWhenTheyTouch) {
  EXPECT_FALSE(boxesOverlap(box(0, 0, 0, 4, 2), box(4.1, 0, 0, 4, 2)));
  EXPECT_TRUE(boxesOverlap(box(0, 0, 0, 4, 2), box(3.9, 0, 0, 4, 2)));
  EXPECT_TRUE(boxesOverlap(box(0, 0, 0, 4, 2), box(4.0, 0, 0, 4, 2)));  // touching counts
}

// A diamond (box rotated 45 deg) next to an axis-aligned box: the bounding boxes overlap but
// the separating axis is the diamond's edge normal.
TEST(ShapesTest, RotatedBoxSeparatedByItsOwnAxis) {
  const double h = std::sqrt(2.0);  // diamond of side 2: corners at distance sqrt(2) from centre
  const OrientedBox diamond = box(0, 0, std::numbers::pi / 4, 2, 2);
  // Square [1.1, 3.1] x [1.1, 3.1]: its corner (1.1, 1.1) lies beyond the diamond edge
  // x + y = h (distance from origin along (1,1)/sqrt2 is 1.1 * sqrt2 = 1.556 > 1).
  EXPECT_FALSE(boxesOverlap(diamond, box(2.1, 2.1, 0, 2, 2)));
  // Corner (0.6, 0.6): 0.6 sqrt2 = 0.85 < 1 -> inside the diamond.
  EXPECT_TRUE(boxesOverlap(diamond, box(1.6, 1.6, 0, 2, 2)));
  (void)h;
}

TEST(ShapesTest, ClipLineConvexGivesEntryAndExit) {
  const std::vector<Position2d> sq = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto iv = clipLineConvex({-1, 1}, {1, 0}, sq);
  ASSERT_TRUE(iv);
  EXPECT_NEAR(iv->t_in, 1.0, 1e-12);
  EXPECT_NEAR(iv->t_out, 3.0, 1e-12);
  EXPECT_FALSE(clipLineConvex({-1, 3}, {1, 0}, sq));
}

TEST(ShapesTest, SegmentBlockedOnlyThroughTheInterior) {
  const std::vector<Position2d> sq = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  EXPECT_TRUE(segmentBlocked({-1, 1}, {3, 1}, sq));
  EXPECT_FALSE(segmentBlocked({-1, 1}, {-0.5, 1}, sq));  // stops short
  EXPECT_FALSE(segmentBlocked({-1, -1}, {1, -1}, sq));   // passes below
  EXPECT_FALSE(segmentBlocked({-1, 1}, {1, 3}, sq));     // touches the corner (0, 2) only
}

// Sensor at (0, 0, 2) looking along +x at a prism x in [10, 12] (y in [-1, 1]), 1.5 m high.
//  * level ray: misses (above the top): no hit.
//  * ray descending 0.1 m per m: z = 2 - 0.1 t reaches 1.5 at t = 5 < 10: at x = 10 it is at
//    z = 1.0 -> hits the side face at t = 10 (|d| = sqrt(1.01) per unit t).
//  * ray descending 0.05 per m: z(10) = 1.5 exactly at the top edge -> hit at t = 10;
//    0.04 per m: z(10) = 1.6 above, z(12) = 1.52 above -> miss.
TEST(ShapesTest, RayPrismHitsSideAndTopHandComputed) {
  ConvexPrism p;
  p.polygon_m = {{10, -1}, {12, -1}, {12, 1}, {10, 1}};
  p.height_m = 1.5;
  const Position3d o(0, 0, 2);
  EXPECT_FALSE(rayPrism(o, Position3d(1, 0, 0), p));
  auto t = rayPrism(o, Position3d(1, 0, -0.1), p);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 10.0, 1e-9);
  t = rayPrism(o, Position3d(1, 0, -0.05), p);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 10.0, 1e-9);
  EXPECT_FALSE(rayPrism(o, Position3d(1, 0, -0.04), p));
  // Steep ray from above: descends onto the top face. From (11, 0, 3) straight down: top at
  // z = 1.5 -> t = 1.5.
  t = rayPrism(Position3d(11, 0, 3), Position3d(0, 0, -1), p);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 1.5, 1e-12);
}

TEST(ShapesTest, RayGroundHandComputed) {
  // 2 m high, 30 deg down: range 2 / sin(30 deg) = 4 m.
  const double e = std::numbers::pi / 6;
  const auto t = rayGround(Position3d(0, 0, 2), Position3d(std::cos(e), 0, -std::sin(e)));
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 4.0, 1e-12);
  EXPECT_FALSE(rayGround(Position3d(0, 0, 2), Position3d(1, 0, 0)));
}

TEST(ShapesTest, ToCcwReversesClockwise) {
  const std::vector<Position2d> cw = {{0, 0}, {0, 2}, {2, 2}, {2, 0}};
  EXPECT_FALSE(isConvexCcw(cw));
  EXPECT_TRUE(isConvexCcw(toCcw(cw)));
  // An L shape is not convex.
  EXPECT_FALSE(isConvexCcw({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}));
}

}  // namespace
}  // namespace srq::eval
