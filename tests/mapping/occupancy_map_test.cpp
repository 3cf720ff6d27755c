// OccupancyMap: hits at end voxels, the two free-space modes, fusion clearing a moved obstacle,
// max range, .bt export.
#include "srq/mapping/occupancy_map.hpp"

#include <gtest/gtest.h>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

// A wall x = x_m, y in [-2, 2], z in [0, 1.5], sampled every 5 cm.
PointCloud wall(float x_m) {
  PointCloud c;
  for (float y = -2.0F; y <= 2.0F; y += 0.05F) {
    for (float z = 0.0F; z <= 1.5F; z += 0.05F) {
      c.xyz.emplace_back(x_m + 0.05F, y, z);
    }
  }
  return c;
}

const Position3d kSensor(0.0, 0.0, 0.7);

TEST(OccupancyMap, HitsLandInTheEndVoxels) {
  OccupancyMap map;
  const InsertStats s = map.insert(wall(10.0F), kSensor);
  EXPECT_EQ(s.points, wall(10.0F).size());
  // 0.2 m voxels: x in [10.0, 10.2), y 20 voxels + boundary, z 8 voxels.
  EXPECT_GT(s.end_voxels, 150U);
  EXPECT_TRUE(map.isOccupied({10.1, 0.0, 0.7}));
  EXPECT_TRUE(map.isOccupied({10.1, -1.9, 0.1}));
  EXPECT_FALSE(map.isOccupied({10.3, 0.0, 0.7}));
  const auto voxels = map.occupiedVoxelsInBox({0, -5, -1}, {30, 5, 3});
  EXPECT_EQ(voxels.size(), s.end_voxels);
  for (const auto& v : voxels) {
    EXPECT_NEAR(v.center_m.x(), 10.1, 1e-3);
    EXPECT_NEAR(v.size_m, 0.2, 1e-9);
  }
}

TEST(OccupancyMap, RangeImageModeLeavesUnseenSpaceUnknownRayCastMarksItFree) {
  OccupancyMap fast;  // default kRangeImage
  fast.insert(wall(10.0F), kSensor);
  EXPECT_FALSE(fast.occupancyAt({5.1, 0.1, 0.7}).has_value());  // unknown, not free

  OctoMapOptions o;
  o.free_space = FreeSpaceMode::kRayCast;
  OccupancyMap exact(o);
  const InsertStats s = exact.insert(wall(10.0F), kSensor);
  EXPECT_GT(s.free_updates, 1000U);
  const auto occ = exact.occupancyAt({5.1, 0.1, 0.7});
  ASSERT_TRUE(occ.has_value());
  EXPECT_NEAR(*occ, 0.4, 1e-3);  // one miss
  EXPECT_TRUE(exact.isOccupied({10.1, 0.0, 0.7}));
}

//   frame 1: wall at 10 m; frames 2..4: it moved to 20 m, the lidar sees through its old place.
//   log-odds: hit +0.847, miss -0.405: occupied after 1 hit, free again after the 3rd miss.
class Fusion : public ::testing::TestWithParam<FreeSpaceMode> {};

TEST_P(Fusion, AMovedObstacleIsClearedAfterThreeMisses) {
  OctoMapOptions o;
  o.free_space = GetParam();
  OccupancyMap map(o);
  map.insert(wall(10.0F), kSensor);
  ASSERT_TRUE(map.isOccupied({10.1, 0.1, 0.7}));
  map.insert(wall(20.0F), kSensor);
  EXPECT_TRUE(map.isOccupied({10.1, 0.1, 0.7}));  // 0.847 - 0.405 > 0
  EXPECT_TRUE(map.isOccupied({20.1, 0.1, 0.7}));
  map.insert(wall(20.0F), kSensor);
  EXPECT_TRUE(map.isOccupied({10.1, 0.1, 0.7}));  // 0.847 - 0.811 > 0
  map.insert(wall(20.0F), kSensor);
  EXPECT_FALSE(map.isOccupied({10.1, 0.1, 0.7}));  // 0.847 - 1.216 < 0
  EXPECT_TRUE(map.isOccupied({20.1, 0.1, 0.7}));
}

INSTANTIATE_TEST_SUITE_P(BothModes, Fusion,
                         ::testing::Values(FreeSpaceMode::kRangeImage, FreeSpaceMode::kRayCast));

// Absence of a return is no evidence of free space: scans that return only from another
// direction (a wall to the side) leave the first wall as it was, in both modes; only a return
// behind a voxel clears it (the test above).
TEST_P(Fusion, AnObstacleNoBeamLooksAtStays) {
  OctoMapOptions o;
  o.free_space = GetParam();
  OccupancyMap map(o);
  map.insert(wall(10.0F), kSensor);
  ASSERT_TRUE(map.isOccupied({10.1, 0.1, 0.7}));
  PointCloud side;
  for (float x = -2.0F; x <= 2.0F; x += 0.05F) {
    for (float z = 0.0F; z <= 1.5F; z += 0.05F) {
      side.xyz.emplace_back(x, 10.05F, z);
    }
  }
  for (int i = 0; i < 4; ++i) {
    map.insert(side, kSensor);
  }
  EXPECT_TRUE(map.isOccupied({10.1, 0.1, 0.7}));
  EXPECT_TRUE(map.isOccupied({10.1, -1.9, 0.1}));
  EXPECT_TRUE(map.isOccupied({0.1, 10.1, 0.7}));
}

TEST(OccupancyMap, FreeOnlyReturnsClearButNeverHit) {
  OccupancyMap map;
  map.insert(wall(10.0F), kSensor);
  // Ground returns behind the old wall position (e.g. the road seen through where a car was).
  PointCloud ground_behind;
  for (float y = -2.0F; y <= 2.0F; y += 0.05F) {
    for (float z = 0.0F; z <= 1.5F; z += 0.05F) {
      ground_behind.xyz.emplace_back(15.0F, y, z);
    }
  }
  for (int i = 0; i < 3; ++i) {
    map.insert(PointCloud{}, kSensor, ground_behind);
  }
  EXPECT_FALSE(map.isOccupied({10.1, 0.1, 0.7}));
  EXPECT_FALSE(map.isOccupied({15.1, 0.1, 0.7}));
}

TEST(OccupancyMap, ReturnsBeyondMaxRangeAreNoHits) {
  OctoMapOptions o;
  o.max_range_m = 15.0;
  OccupancyMap map(o);
  const InsertStats s = map.insert(wall(20.0F), kSensor);
  EXPECT_EQ(s.end_voxels, 0U);
  EXPECT_FALSE(map.isOccupied({20.1, 0.0, 0.7}));
}

TEST(OccupancyMap, WritesAnOctovisReadableBt) {
  OccupancyMap map;
  map.insert(wall(10.0F), kSensor);
  const auto dir = test::tempDir("bt");
  map.writeBt((dir / "map.bt").string());
  const std::string bytes = test::readBytes(dir / "map.bt");
  EXPECT_EQ(bytes.rfind("# Octomap OcTree binary file", 0), 0U);
  EXPECT_NE(bytes.find("res 0.2"), std::string::npos);
  EXPECT_THROW(map.writeBt("/nonexistent/srq/map.bt"), IoError);
}

TEST(OccupancyMap, InvalidOptionsThrow) {
  OctoMapOptions o;
  o.prob_hit = 0.4;
  EXPECT_THROW(OccupancyMap{o}, InvalidArgument);
  o = OctoMapOptions{};
  o.clamping_max = 0.3;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("clamping"), std::string::npos);
}

}  // namespace
}  // namespace srq::mapping
