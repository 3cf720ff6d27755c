#include "srq/eval/lidar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace srq::eval {
namespace {

LidarOptions singleBeam(double elevation_deg) {
  LidarOptions o;
  o.channels = 1;
  o.min_elevation_deg = elevation_deg;
  o.max_elevation_deg = elevation_deg + 1.0;
  o.azimuth_step_deg = 90.0;  // 4 rays: +x, +y, -x, -y
  o.max_range_m = 100.0;
  return o;
}

// One beam 10 deg down from 2 m: ground at 2 / sin(10 deg) = 11.518 m in every direction.
TEST(LidarTest, GroundReturnsAtHandComputedRange) {
  const LidarScan s = simulateLidar({}, Position3d(0, 0, 2), 0.0, singleBeam(-10.0));
  ASSERT_EQ(s.points_m.size(), 4u);
  const double r = 2.0 / std::sin(10.0 * std::numbers::pi / 180.0);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(s.hit_shape[k], -1);
    EXPECT_NEAR((s.points_m[k] - Position3d(0, 0, 2)).norm(), r, 1e-9);
    EXPECT_NEAR(s.points_m[k].z(), 0.0, 1e-9);
  }
}

// A wall x in [5, 6] in front (+x), level beam from 1 m: hits at x = 5; the other three rays see
// nothing (level beam, no ground) and return nothing.
//
//   sensor (0,0,1) ---->|wall| 5..6
TEST(LidarTest, WallOccludesAndLevelBeamMissesGround) {
  ConvexPrism wall;
  wall.polygon_m = {{5, -3}, {6, -3}, {6, 3}, {5, 3}};
  wall.height_m = 3.0;
  const LidarScan s = simulateLidar({wall}, Position3d(0, 0, 1), 0.0, singleBeam(0.0));
  ASSERT_EQ(s.points_m.size(), 1u);
  EXPECT_EQ(s.hit_shape[0], 0);
  EXPECT_NEAR(s.points_m[0].x(), 5.0, 1e-9);
  EXPECT_NEAR(s.points_m[0].y(), 0.0, 1e-9);
}

// The nearest of two shapes wins; the yaw rotates the azimuth origin.
TEST(LidarTest, NearestShapeWinsAndYawRotates) {
  ConvexPrism near;
  ConvexPrism far;
  near.polygon_m = {{-1, 4}, {1, 4}, {1, 5}, {-1, 5}};
  far.polygon_m = {{-1, 8}, {1, 8}, {1, 9}, {-1, 9}};
  near.height_m = far.height_m = 3.0;
  // yaw = 90 deg: the first ray points along +y.
  const LidarScan s =
      simulateLidar({far, near}, Position3d(0, 0, 1), std::numbers::pi / 2, singleBeam(0.0));
  ASSERT_EQ(s.points_m.size(), 1u);
  EXPECT_EQ(s.hit_shape[0], 1);
  EXPECT_NEAR(s.points_m[0].y(), 4.0, 1e-9);
}

}  // namespace
}  // namespace srq::eval
