#include "srq/base/polyline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "srq/base/errors.hpp"

namespace srq {
namespace {

constexpr double kExact = 1e-9;

// Points on a circle of radius r around c, from angle a0 to a1 (CCW), n+1 points.
std::vector<Position2d> arcPoints(const Position2d& c, double r, double a0, double a1, int n) {
  std::vector<Position2d> pts;
  for (int k = 0; k <= n; ++k) {
    const double a = a0 + (a1 - a0) * k / n;
    pts.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return pts;
}

// (0,0) ---------> (10,0)
TEST(Polyline, StraightProjectionIsExact) {
  const Polyline line({{0, 0}, {10, 0}});
  EXPECT_NEAR(line.length_m(), 10.0, kExact);
  const FrenetPoint left = line.project({3.0, 2.0});
  EXPECT_NEAR(left.s_m, 3.0, kExact);
  EXPECT_NEAR(left.d_m, 2.0, kExact);  // left of travel is positive
  const FrenetPoint right = line.project({7.5, -1.25});
  EXPECT_NEAR(right.s_m, 7.5, kExact);
  EXPECT_NEAR(right.d_m, -1.25, kExact);
  // Beyond the ends the first/last segment is extended.
  EXPECT_NEAR(line.project({-2.0, 1.0}).s_m, -2.0, kExact);
  EXPECT_NEAR(line.project({12.0, -1.0}).s_m, 12.0, kExact);
  EXPECT_NEAR(line.project({12.0, -1.0}).d_m, -1.0, kExact);
}

TEST(Polyline, PointHeadingAtArcLength) {
  const Polyline line({{1, 1}, {1, 5}});
  EXPECT_NEAR(line.pointAt(2.5).y(), 3.5, kExact);
  EXPECT_NEAR(line.pointAt(2.5).x(), 1.0, kExact);
  EXPECT_NEAR(line.headingAt(1.0), std::numbers::pi / 2, kExact);
  EXPECT_NEAR(line.pointAt(-3.0).y(), 1.0, kExact);  // clamped
  EXPECT_NEAR(line.pointAt(99.0).y(), 5.0, kExact);
  EXPECT_NEAR(line.curvatureAt(2.0), 0.0, kExact);
}

//            (10,10)
//               ^
//               |
// (0,0) ----> (10,0)
TEST(Polyline, LShapeProjection) {
  const Polyline l({{0, 0}, {10, 0}, {10, 10}});
  EXPECT_NEAR(l.length_m(), 20.0, kExact);
  // Inside the corner, nearer the second leg: (8, 5) is 2 m left of... the second leg runs +y, so
  // left is -x: d = +2, s = 10 + 5.
  const FrenetPoint p = l.project({8.0, 5.0});
  EXPECT_NEAR(p.s_m, 15.0, kExact);
  EXPECT_NEAR(p.d_m, 2.0, kExact);
  // Outside the corner: (12, -2) is closest to the vertex (10, 0); it lies right of travel.
  const FrenetPoint q = l.project({12.0, -2.0});
  EXPECT_NEAR(q.s_m, 10.0, kExact);
  EXPECT_NEAR(q.d_m, -std::sqrt(8.0), kExact);
  EXPECT_NEAR(l.headingAt(5.0), 0.0, kExact);
  EXPECT_NEAR(l.headingAt(15.0), std::numbers::pi / 2, kExact);
  EXPECT_NEAR(l.distanceTo({12.0, -2.0}), std::sqrt(8.0), kExact);
}

TEST(Polyline, ArcProjectionMatchesCircleGeometry) {
  // Quarter circle of radius 20 m around the origin, CCW (a left turn), finely sampled.
  const double r = 20.0;
  const Polyline arc(arcPoints({0, 0}, r, 0.0, std::numbers::pi / 2, 2000));
  // A point at radius 18 m (inside, i.e. left) at angle 30 deg.
  const double a = std::numbers::pi / 6;
  const FrenetPoint p = arc.project({18.0 * std::cos(a), 18.0 * std::sin(a)});
  // Chord approximation: d is off by at most the sagitta r(1-cos(dθ/2)) ~ 7.7e-6 m; s by at most
  // (r - 18) * dθ / 2 ~ 7.9e-4 m, because the foot on a chord is not on the radial line.
  const double dtheta = (std::numbers::pi / 2) / 2000;
  EXPECT_NEAR(p.d_m, 2.0, r * (1 - std::cos(dtheta / 2)) + 1e-12);
  EXPECT_NEAR(p.s_m, r * a, (r - 18.0) * dtheta / 2 + 1e-9);
}

TEST(Polyline, CurvatureOfCircleIsInverseRadius) {
  for (const double r : {5.0, 12.5, 100.0}) {
    const Polyline ccw(arcPoints({3, -4}, r, 0.1, 2.0, 37));
    for (double s = 0.0; s <= ccw.length_m(); s += ccw.length_m() / 11) {
      EXPECT_NEAR(ccw.curvatureAt(s), 1.0 / r, 1e-9) << "r=" << r << " s=" << s;
    }
    // Clockwise traversal is a right turn: negative curvature.
    EXPECT_NEAR(ccw.reversed().curvatureAt(1.0), -1.0 / r, 1e-9);
  }
}

TEST(Polyline, ResampleKeepsEndsAndStep) {
  const Polyline l({{0, 0}, {10, 0}, {10, 10}});
  const Polyline r = l.resampled(0.75);
  ASSERT_GE(r.points().size(), 3U);
  EXPECT_NEAR((r.points().front() - Position2d(0, 0)).norm(), 0.0, kExact);
  EXPECT_NEAR((r.points().back() - Position2d(10, 10)).norm(), 0.0, kExact);
  // Interior vertices are exactly 0.75 m apart in arc length of the original.
  EXPECT_EQ(r.points().size(), 28U);  // floor(20 / 0.75) = 26 steps -> 27 samples + end point
  EXPECT_NEAR(r.points()[4].x(), 3.0, kExact);
}

TEST(Polyline, ResampledCornerCutsLength) {
  // Resampling cuts the corner: the chord across (10,0) from s = 9.75 to s = 10.5 is shorter.
  const Polyline l({{0, 0}, {10, 0}, {10, 10}});
  const Polyline r = l.resampled(0.75);
  const double chord = std::hypot(0.25, 0.5);
  EXPECT_NEAR(r.length_m(), 20.0 - 0.75 + chord, 1e-9);
}

TEST(Polyline, RejectsBadInput) {
  EXPECT_THROW(Polyline({{0, 0}}), InvalidArgument);
  EXPECT_THROW(Polyline({{0, 0}, {0, 0}}), InvalidArgument);
  EXPECT_THROW(Polyline({{0, 0}, {std::nan(""), 1}}), InvalidArgument);
  EXPECT_THROW(Polyline({{0, 0}, {1, 0}}).resampled(0.0), InvalidArgument);
}

TEST(Polyline, SliceAndReverse) {
  const Polyline l({{0, 0}, {10, 0}, {10, 10}});
  const Polyline s = l.slice(5.0, 15.0);
  EXPECT_NEAR(s.length_m(), 10.0, kExact);
  EXPECT_NEAR(s.points().front().x(), 5.0, kExact);
  EXPECT_NEAR(s.points().back().y(), 5.0, kExact);
  const Polyline rev = l.reversed();
  EXPECT_NEAR(rev.project({8.0, 5.0}).d_m, -2.0, kExact);
}

}  // namespace
}  // namespace srq
