// Preprocessing: exact crop/ego-box accounting, ground removal on a simulated sloped street and on
// a real KITTI frame, the per-azimuth farthest-return table, the crop shared with a second thread.
#include "srq/mapping/preprocess.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <future>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/mapping/cloud_io.hpp"

namespace srq::mapping {
namespace {

TEST(Preprocess, CropAndEgoBoxAccountingIsExact) {
  PointCloud c;
  c.xyz = {Point3f(1, 0, 0),       // inside the ego box (relative to the sensor at origin)
           Point3f(-2, 1, -1.5F),  // inside the ego box
           Point3f(10, 0, 0),      // kept
           Point3f(0, 60, 0),      // beyond 50 m
           Point3f(std::numeric_limits<float>::quiet_NaN(), 0, 0),
           Point3f(0, -20, 1)};  // kept
  PreprocessOptions o;
  o.voxel_leaf_m = 0.0;
  o.remove_ground = false;
  PreprocessStats s;
  const PointCloud out = preprocess(c, o, &s);
  EXPECT_EQ(s.points_in, 6U);
  EXPECT_EQ(s.points_dropped_nonfinite, 1U);
  EXPECT_EQ(s.points_dropped_ego, 2U);
  EXPECT_EQ(s.points_dropped_range, 1U);
  EXPECT_EQ(s.points_out, 2U);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out.xyz[0], Point3f(10, 0, 0));
  // The ego box follows the sensor origin: with the sensor at (10, 0, 0) the point there is ego.
  const PointCloud moved = preprocess(c, Position3d(10, 0, 0), o, &s);
  EXPECT_EQ(s.points_dropped_ego, 1U);
  EXPECT_EQ(moved.size(), 3U);  // (1,0,0), (-2,1,-1.5) (9 m and 12 m away) and (0,-20,1)
}

TEST(Preprocess, InvalidOptionsAreRejected) {
  PreprocessOptions o;
  o.min_range_m = 60.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_range_m"), std::string::npos);
  PointCloud c;
  c.xyz = {Point3f(1, 1, 1)};
  EXPECT_THROW(preprocess(c, o), InvalidArgument);
}

TEST(Preprocess, VoxelGridKeepsOnePointPerLeaf) {
  PointCloud c;
  for (int i = 0; i < 10; ++i) {
    c.xyz.emplace_back(10.01F + 0.01F * static_cast<float>(i), 0.05F, 0.05F);  // one 0.2 m leaf
  }
  c.xyz.emplace_back(20.1F, 0.1F, 0.1F);
  PreprocessOptions o;
  o.remove_ground = false;
  PreprocessStats s;
  const PointCloud out = preprocess(c, o, &s);
  EXPECT_EQ(s.points_after_voxel, 2U);
  ASSERT_EQ(out.size(), 2U);
}

//   side view (x ->), ground falling 8 % along x and rising 4 % along y, two cars on it:
//
//        lidar
//      ___o_____    car1
//               \____|__|__    car2      z = -0.08 x + 0.04 y
//                          \___|__|____
TEST(Preprocess, GroundRemovalFollowsASlopedStreet) {
  test::SimScene scene;
  scene.ground_slope_x = -0.08;
  scene.ground_slope_y = 0.04;
  const double g1 = scene.groundZ(14, -3);
  const double g2 = scene.groundZ(28, 4);
  scene.boxes.push_back({Eigen::Vector3d(14, -3, g1 + 0.75), Eigen::Vector3d(4.5, 1.8, 1.5), -0.5});
  scene.boxes.push_back({Eigen::Vector3d(28, 4, g2 + 0.8), Eigen::Vector3d(4.5, 1.8, 1.6), -0.4});
  const Eigen::Vector3d sensor(0, 0, scene.groundZ(0, 0) + 1.73);
  const PointCloud cloud = test::simulateLidar64(scene, sensor);

  PreprocessOptions o;
  const PreprocessResult r = preprocessFrame(cloud, Pose3d::Identity(), sensor, o);
  auto height = [&](const Point3f& p) { return p.z() - scene.groundZ(p.x(), p.y()); };
  std::size_t ground_as_obstacle = 0;
  std::size_t true_ground = 0;
  for (const auto& p : r.non_ground.xyz) {
    ground_as_obstacle += height(p) < 0.05 ? 1 : 0;
  }
  std::size_t obstacle_as_ground = 0;
  std::size_t true_obstacle = 0;
  for (const auto& p : r.ground.xyz) {
    true_ground += height(p) < 0.05 ? 1 : 0;
    obstacle_as_ground += height(p) > 0.3 ? 1 : 0;
  }
  for (const auto& p : r.non_ground.xyz) {
    true_obstacle += height(p) > 0.3 ? 1 : 0;
  }
  true_ground += ground_as_obstacle;
  true_obstacle += obstacle_as_ground;
  ASSERT_GT(true_ground, 5000U);
  ASSERT_GT(true_obstacle, 200U);
  EXPECT_LT(static_cast<double>(ground_as_obstacle), 0.01 * true_ground);
  EXPECT_LT(static_cast<double>(obstacle_as_ground), 0.02 * true_obstacle);
  // A single plane through the sensor's ground would be 0.08 * 40 = 3.2 m off at x = 40; the
  // elevation grid follows the slope.
  for (const double x : {-30.0, -10.0, 8.0, 40.0}) {
    EXPECT_NEAR(groundHeightAt(r.ground_elevation, {x, 10.0}, 0.0), scene.groundZ(x, 10.0), 0.2)
        << "x = " << x;
  }
}

TEST(Preprocess, AzimuthTableMarksBinsWithoutReturns) {
  PointCloud c;
  for (int i = 0; i < 90; ++i) {  // returns only between 0 and 90 deg
    const double a = (i + 0.5) * std::numbers::pi / 180.0;
    c.xyz.emplace_back(static_cast<float>(30 * std::cos(a)), static_cast<float>(30 * std::sin(a)),
                       0.0F);
  }
  c.xyz.emplace_back(80.0F, 0.1F, 0.0F);  // beyond the range crop, still counts as a return
  PreprocessOptions o;
  o.remove_ground = false;
  o.azimuth_bins = 36;  // 10 deg bins, bin 18 starts at azimuth 0
  const PreprocessResult r = preprocessFrame(c, Pose3d::Identity(), Position3d::Zero(), o);
  ASSERT_EQ(r.azimuth_max_range_m.size(), 36U);
  for (int b = 0; b < 36; ++b) {
    const float v = r.azimuth_max_range_m[static_cast<std::size_t>(b)];
    if (b == 18) {
      EXPECT_NEAR(v, 80.0F, 1e-3F);
    } else if (b >= 19 && b <= 26) {
      EXPECT_NEAR(v, 30.0F, 1e-3F) << b;
    } else {
      EXPECT_EQ(v, 0.0F) << b;
    }
  }
}

// A crop shared with a second thread is the one-thread crop exactly: the KITTI frame, in a turned
// and shifted cloud frame, with NaN and ego-box points among the first half's, gives the same
// returns in the same order, the same kept, ground and non-ground points, the same azimuth
// table and the same counts, and the job really ran elsewhere. A failed job fails the call.
TEST(Preprocess, CropSharedWithAnotherThreadIsTheOneThreadCrop) {
  PointCloud cloud = readCloud(test::dataDir() + "/kitti_raw/0000000000.bin", CloudFormat::kKitti);
  for (std::size_t i = 100; i < 400; i += 3) {
    cloud.xyz[i] = Point3f(std::numeric_limits<float>::quiet_NaN(), 0.0F, 0.0F);
    cloud.xyz[i + 1] = Point3f(0.5F, 0.2F, -0.5F);  // inside the ego box
  }
  const Pose3d pose = poseFromXyzRpy(12.0, -3.0, 0.4, 0.0, 0.0, 0.7);
  const Position3d sensor(0.2, 0.0, 0.1);
  const PreprocessOptions o;
  const PreprocessResult one = preprocessFrame(cloud, pose, sensor, o);
  int jobs = 0;
  const Offload async = [&jobs](std::function<void()> job) {
    ++jobs;
    return std::async(std::launch::async, std::move(job));
  };
  const PreprocessResult two = preprocessFrame(cloud, pose, sensor, o, async);
  EXPECT_EQ(jobs, 1);
  EXPECT_EQ(one.stats.points_dropped_nonfinite, 100U);
  EXPECT_EQ(two.stats.points_dropped_nonfinite, one.stats.points_dropped_nonfinite);
  EXPECT_GE(one.stats.points_dropped_ego, 100U);
  EXPECT_EQ(two.stats.points_dropped_ego, one.stats.points_dropped_ego);
  EXPECT_EQ(two.stats.points_dropped_range, one.stats.points_dropped_range);
  EXPECT_EQ(two.stats.points_after_voxel, one.stats.points_after_voxel);
  EXPECT_EQ(two.stats.points_ground, one.stats.points_ground);
  EXPECT_EQ(two.stats.points_out, one.stats.points_out);
  EXPECT_TRUE(two.returns.xyz == one.returns.xyz);
  EXPECT_TRUE(two.non_ground.xyz == one.non_ground.xyz);
  EXPECT_TRUE(two.ground.xyz == one.ground.xyz);
  EXPECT_TRUE(two.ground_elevation.values == one.ground_elevation.values);
  EXPECT_TRUE(two.azimuth_max_range_m == one.azimuth_max_range_m);
  EXPECT_GT(one.returns.size(), 100000U);

  const Offload failing = [](const std::function<void()>& /*job*/) {
    std::promise<void> p;
    p.set_exception(std::make_exception_ptr(std::runtime_error("worker gone")));
    return p.get_future();
  };
  EXPECT_THROW(preprocessFrame(cloud, pose, sensor, o, failing), std::runtime_error);
}

TEST(Preprocess, KittiFrameGroundIsTheRoad) {
  const PointCloud cloud =
      readCloud(test::dataDir() + "/kitti_raw/0000000000.bin", CloudFormat::kKitti);
  const PreprocessResult r =
      preprocessFrame(cloud, Pose3d::Identity(), Position3d::Zero(), PreprocessOptions{});
  const auto n = static_cast<double>(r.stats.points_after_voxel);
  // Plausible split of a street scene after the 0.2 m voxel grid.
  EXPECT_GT(r.stats.points_ground / n, 0.2);
  EXPECT_LT(r.stats.points_ground / n, 0.8);
  // KITTI's HDL-64 is 1.73 m above the road: the ground just around the car is there.
  std::vector<float> near_z;
  for (const auto& p : r.ground.xyz) {
    if (p.head<2>().norm() < 10.0F) {
      near_z.push_back(p.z());
    }
  }
  ASSERT_GT(near_z.size(), 500U);
  const auto mid = near_z.begin() + static_cast<std::ptrdiff_t>(near_z.size() / 2);
  std::nth_element(near_z.begin(), mid, near_z.end());
  EXPECT_NEAR(near_z[near_z.size() / 2], -1.73, 0.12);
  // No non-ground point lies far below the estimated ground (that would be missed ground).
  std::size_t below = 0;
  for (const auto& p : r.non_ground.xyz) {
    if (p.z() - groundHeightAt(r.ground_elevation, p.head<2>().cast<double>(), 0.0) < -0.5) {
      ++below;
    }
  }
  EXPECT_LT(below, r.non_ground.size() / 50);
}

}  // namespace
}  // namespace srq::mapping
