// The whole mapping stage: a simulated 64-beam scene against its analytic shadow polygon, real
// KITTI frames (plausible fractions), and Argoverse 2 sweeps (annotated vehicles are OCCUPIED,
// two sweeps fused by their city poses). Real-frame pipelines run once per suite.
#include "srq/mapping/mapping_pipeline.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/mapping/cloud_io.hpp"

namespace srq::mapping {
namespace {

//   top view, sensor S at the origin 1.73 m above flat ground, one car-sized box B (yawed):
//
//        y
//        |            ______......        shadow: every point p with segment S-p meeting B
//        |     ______/  B  /...........   (exact for a convex box), inside the 50 m range
//        S ---------/_____/.............. x
//
//   The box's top (1.8 m) is above the sensor, so only its near faces are seen.
class SyntheticScene : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    test::SimScene scene;
    box_ = test::SimBox{Eigen::Vector3d(12.0, 4.0, 0.9), Eigen::Vector3d(4.5, 1.8, 1.8), -0.6};
    scene.boxes.push_back(box_);
    const PointCloud cloud = test::simulateLidar64(scene, Eigen::Vector3d(0, 0, 1.73));
    MappingPipeline pipeline{MappingOptions{}};
    result_ = std::make_unique<MappingFrameResult>(
        pipeline.processFrame(cloud, Pose3d::Identity(), Position3d(0, 0, 1.73)));
  }
  static void TearDownTestSuite() { result_.reset(); }
  static test::SimBox box_;
  static std::unique_ptr<MappingFrameResult> result_;
};
test::SimBox SyntheticScene::box_;
std::unique_ptr<MappingFrameResult> SyntheticScene::result_;

TEST_F(SyntheticScene, ShadowAgreesWithTheAnalyticPolygon) {
  const VisibilityGrid& v = result_->visibility;
  const auto poly = test::footprintCorners(box_);
  std::size_t agree = 0;
  std::size_t total = 0;
  std::size_t shadow_cells = 0;
  for (int y = 0; y < v.geometry.height; ++y) {
    for (int x = 0; x < v.geometry.width; ++x) {
      const Position2d c = v.geometry.cellCenter({x, y});
      if (c.norm() > 49.5) {
        continue;
      }
      const bool expected_hidden = test::segmentHitsConvex(poly, Position2d::Zero(), c);
      const bool hidden = v.at({x, y}) != CellState::kVisible;
      ++total;
      agree += expected_hidden == hidden ? 1 : 0;
      shadow_cells += expected_hidden ? 1 : 0;
    }
  }
  ASSERT_GT(shadow_cells, 5000U);  // the test would be vacuous with a tiny shadow
  EXPECT_GE(static_cast<double>(agree) / total, 0.98) << agree << " / " << total;
}

TEST_F(SyntheticScene, BoxFootprintOccupiedFrontVisibleUnobservedOccluded) {
  const VisibilityGrid& v = result_->visibility;
  const auto poly = test::footprintCorners(box_);
  std::size_t inside = 0;
  std::size_t inside_visible = 0;
  for (int y = 0; y < v.geometry.height; ++y) {
    for (int x = 0; x < v.geometry.width; ++x) {
      if (test::insideConvex(poly, v.geometry.cellCenter({x, y}))) {
        ++inside;
        inside_visible += v.at({x, y}) == CellState::kVisible ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(inside_visible, 0U);
  // The seen faces are OCCUPIED: the midpoints of the two faces towards the sensor.
  const Eigen::Rotation2Dd r(box_.yaw_rad);
  const Position2d c = box_.center_m.head<2>();
  EXPECT_EQ(v.stateAt(c + r * Position2d(-2.25 + 0.1, 0.0)), CellState::kOccupied);  // rear face
  EXPECT_EQ(v.stateAt(c + r * Position2d(0.0, -0.9 + 0.1)), CellState::kOccupied);   // side face
  EXPECT_GE(result_->cells_occupied, inside / 8);
  // Cells in front of the box, and the sensor's own cell, are VISIBLE.
  EXPECT_EQ(v.stateAt({0.0, 0.0}), CellState::kVisible);
  EXPECT_EQ(v.stateAt(0.5 * c), CellState::kVisible);
  EXPECT_EQ(v.stateAt(0.8 * c), CellState::kVisible);
  // Behind it, and beyond the 50 m range (grid corners), OCCLUDED.
  EXPECT_EQ(v.stateAt(2.0 * c), CellState::kOccluded);
  EXPECT_EQ(v.stateAt({49.0, 49.0}), CellState::kOccluded);
  EXPECT_EQ(v.stateAt({-49.0, -49.0}), CellState::kOccluded);
  // Open flat ground: no obstacle other than the box survives the cleaning.
  EXPECT_LT(result_->cells_occupied, 4 * inside);
}

TEST_F(SyntheticScene, RasterIsCentredOnTheSensorWithMapAxes) {
  const GridGeometry& g = result_->visibility.geometry;
  EXPECT_EQ(g.width, 500);
  EXPECT_EQ(g.height, 500);
  EXPECT_DOUBLE_EQ(g.resolution_m, 0.2);
  EXPECT_NEAR(g.origin_m.x(), -50.0, 1e-9);
  EXPECT_NEAR(g.origin_m.y(), -50.0, 1e-9);
  EXPECT_EQ(result_->cells_occupied + result_->cells_visible + result_->cells_occluded,
            g.cellCount());
}

TEST(MappingPipeline, InvalidOptionsThrowNamingTheProblem) {
  MappingOptions o;
  o.visibility.height_max_m = 0.1;
  try {
    MappingPipeline p(o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("height_min_m"), std::string::npos) << e.what();
  }
}

TEST(MappingPipeline, PoseAndSensorOriginPlaceTheRaster) {
  // One wall 10 m ahead of the sensor in the cloud frame; cloud frame yawed 90 deg in the map.
  PointCloud c;
  for (float y = -3.0F; y <= 3.0F; y += 0.05F) {
    for (float z = -1.5F; z <= 1.0F; z += 0.05F) {
      c.xyz.emplace_back(12.0F, y, z);
    }
    for (float x = 3.0F; x < 12.0F; x += 0.1F) {  // road up to the wall (the beams end there)
      c.xyz.emplace_back(x, y, -1.7F);
    }
  }
  const Pose3d pose = poseFromXyzRpy(100.0, 50.0, 0.0, 0.0, 0.0, M_PI / 2);
  // This cloud covers ~50 deg of azimuth: a degenerate scan for a 360 deg lidar. Nothing is
  // VISIBLE but the sensor's cell; the fused footprint stays.
  MappingPipeline narrow{MappingOptions{}};
  const MappingFrameResult d = narrow.processFrame(c, pose, Position3d(2.0, 0.0, 0.0));
  EXPECT_TRUE(d.scan_degenerate);
  EXPECT_LT(d.azimuth_coverage, 0.5);
  EXPECT_EQ(d.visibility.stateAt({100.0, 58.0}), CellState::kOccluded);
  EXPECT_EQ(d.visibility.stateAt({100.0, 62.1}), CellState::kOccupied);
  EXPECT_EQ(d.visibility.count(CellState::kVisible), 1U);
  EXPECT_EQ(d.visibility_vehicle.count(CellState::kVisible), 1U);
  // As a forward-looking sensor's scan (coverage check off) it is evidence.
  MappingOptions o;
  o.visibility.degenerate_min_azimuth_coverage = 0.0;
  MappingPipeline p{o};
  const MappingFrameResult r = p.processFrame(c, pose, Position3d(2.0, 0.0, 0.0));
  EXPECT_FALSE(r.scan_degenerate);
  EXPECT_NEAR(r.sensor_origin_map.x(), 100.0, 1e-9);
  EXPECT_NEAR(r.sensor_origin_map.y(), 52.0, 1e-9);
  EXPECT_NEAR(r.visibility.geometry.origin_m.x(), 50.0, 0.2);
  EXPECT_EQ(r.visibility.stateAt({100.0, 62.1}), CellState::kOccupied);  // the wall, map +y
  EXPECT_EQ(r.visibility.stateAt({100.0, 58.0}), CellState::kVisible);
  EXPECT_EQ(r.visibility.stateAt({100.0, 66.0}), CellState::kOccluded);
  EXPECT_EQ(p.framesProcessed(), 1U);
}

// The evidence thread changes when the evidence is computed, never what: the three KITTI frames
// fused in turn give the same rasters and counts with parallel_evidence on and off, and a moved
// pipeline keeps its worker and its map. A degenerate frame in between (3 points) is the same.
TEST(MappingPipeline, ParallelEvidenceGivesTheSerialRastersCellForCell) {
  MappingOptions serial_options;
  serial_options.parallel_evidence = false;
  MappingPipeline serial{serial_options};
  MappingPipeline parallel_first{MappingOptions{}};
  MappingPipeline parallel = std::move(parallel_first);
  PointCloud three;
  three.xyz = {{5.0F, 0.0F, -1.7F}, {0.0F, 5.0F, -1.7F}, {-5.0F, 0.0F, -1.7F}};
  for (const int i : {0, 1, 2, -1}) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const PointCloud cloud =
        i < 0 ? three
              : readCloud(test::dataDir() + "/kitti_raw/000000000" + std::to_string(i) + ".bin",
                          CloudFormat::kKitti);
    const Pose3d pose = poseFromXyzRpy(0.8 * (i + 1), 0.0, 0.0, 0.0, 0.0, 0.0);
    const MappingFrameResult a = serial.processFrame(cloud, pose, Position3d::Zero());
    const MappingFrameResult b = parallel.processFrame(cloud, pose, Position3d::Zero());
    EXPECT_EQ(a.scan_degenerate, i < 0);
    EXPECT_EQ(b.scan_degenerate, a.scan_degenerate);
    EXPECT_EQ(b.visibility.geometry.origin_m, a.visibility.geometry.origin_m);
    EXPECT_TRUE(b.visibility.cells == a.visibility.cells);
    EXPECT_TRUE(b.visibility_vehicle.cells == a.visibility_vehicle.cells);
    EXPECT_EQ(b.footprint_cells_clean, a.footprint_cells_clean);
    EXPECT_EQ(b.cells_visible, a.cells_visible);
    EXPECT_GT(a.cells_occupied, 0U) << "the fused footprint stays";
  }
  EXPECT_EQ(parallel.framesProcessed(), 4U);
}

// --- real KITTI frame -------------------------------------------------------------------------

class KittiFrame : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const PointCloud cloud =
        readCloud(test::dataDir() + "/kitti_raw/0000000000.bin", CloudFormat::kKitti);
    MappingPipeline pipeline{MappingOptions{}};
    result_ = std::make_unique<MappingFrameResult>(
        pipeline.processFrame(cloud, Pose3d::Identity(), Position3d::Zero()));
  }
  static void TearDownTestSuite() { result_.reset(); }
  static std::unique_ptr<MappingFrameResult> result_;
};
std::unique_ptr<MappingFrameResult> KittiFrame::result_;

TEST_F(KittiFrame, PlausibleFractionsWithinRange) {
  const VisibilityGrid& v = result_->visibility;
  std::size_t in_range = 0;
  std::size_t visible = 0;
  std::size_t occupied = 0;
  std::size_t visible_out_of_range = 0;
  for (int y = 0; y < v.geometry.height; ++y) {
    for (int x = 0; x < v.geometry.width; ++x) {
      const double d = v.geometry.cellCenter({x, y}).norm();
      const CellState s = v.at({x, y});
      if (d > 50.0) {
        visible_out_of_range += s == CellState::kVisible ? 1 : 0;
        continue;
      }
      ++in_range;
      visible += s == CellState::kVisible ? 1 : 0;
      occupied += s == CellState::kOccupied ? 1 : 0;
    }
  }
  const double fv = static_cast<double>(visible) / static_cast<double>(in_range);
  const double fo = static_cast<double>(occupied) / static_cast<double>(in_range);
  // A residential street with parked cars and house fronts (see docs): a few percent of the disc
  // is obstacle footprint, and line of sight reaches a minority of it.
  EXPECT_GT(fv, 0.04);
  EXPECT_LT(fv, 0.6);
  EXPECT_GT(fo, 0.005);
  EXPECT_LT(fo, 0.15);
  EXPECT_EQ(visible_out_of_range, 0U);
  EXPECT_GT(result_->preprocess.points_out, 5000U);
}

TEST_F(KittiFrame, RoadAroundTheCarIsVisible) {
  const VisibilityGrid& v = result_->visibility;
  // KITTI's car drives along +x; the lane just ahead and behind is open road.
  for (const double x : {4.0, 6.0, 8.0, 10.0, -4.0, -6.0, -8.0}) {
    EXPECT_EQ(v.stateAt({x, 0.0}), CellState::kVisible) << "x = " << x;
  }
  // The ego's own cell (its roof returns are removed by the ego box) is VISIBLE, not OCCUPIED.
  EXPECT_EQ(v.stateAt({0.0, 0.0}), CellState::kVisible);
  EXPECT_EQ(v.stateAt({1.5, 0.5}), CellState::kVisible);
}

// --- Argoverse 2 sweeps -----------------------------------------------------------------------

struct Av2Box {
  std::string category;
  Eigen::Vector3d center_ego;
  Eigen::Quaterniond q;
  double length_m, width_m;
  int interior_points;
};

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) {
      cols.push_back(c);
    }
    rows.push_back(cols);
  }
  return rows;
}

const std::string kAv2 = SRQ_DATA_DIR "/av2_7fab2350";
const std::vector<std::string> kSweeps = {"315966265259836000", "315966265360032000"};

Pose3d av2Pose(const std::string& ts) {
  for (const auto& r : readCsv(kAv2 + "/sweep_poses_city_SE3_egovehicle.csv")) {
    if (r[0] == ts) {
      Pose3d p = Pose3d::Identity();
      p.linear() =
          Eigen::Quaterniond(std::stod(r[1]), std::stod(r[2]), std::stod(r[3]), std::stod(r[4]))
              .toRotationMatrix();
      p.translation() = Eigen::Vector3d(std::stod(r[5]), std::stod(r[6]), std::stod(r[7]));
      return p;
    }
  }
  throw InputError("no pose for " + ts);
}

Position3d av2UpLidarOrigin() {
  for (const auto& r : readCsv(kAv2 + "/lidar_calibration_egovehicle_SE3_sensor.csv")) {
    if (r[0] == "up_lidar") {
      return {std::stod(r[5]), std::stod(r[6]), std::stod(r[7])};
    }
  }
  throw InputError("no up_lidar row");
}

class Av2Sweeps : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    MappingPipeline fused{MappingOptions{}};
    for (const auto& ts : kSweeps) {
      const PointCloud cloud = readCloud(kAv2 + "/" + ts + ".bin", CloudFormat::kKitti);
      results_[ts] = fused.processFrame(cloud, av2Pose(ts), av2UpLidarOrigin());
    }
    // The first sweep alone (no fusion) for the per-sweep check.
    MappingPipeline single{MappingOptions{}};
    const PointCloud cloud = readCloud(kAv2 + "/" + kSweeps[0] + ".bin", CloudFormat::kKitti);
    first_alone_ = single.processFrame(cloud, av2Pose(kSweeps[0]), av2UpLidarOrigin());
  }
  static void TearDownTestSuite() { results_.clear(); }

  // Fraction of annotated vehicles (>= 20 lidar points, centre within 40 m of the sensor) with at
  // least one OCCUPIED cell whose centre lies in the box footprint.
  static double vehicleHitRate(const std::string& ts, const MappingFrameResult& r,
                               std::size_t* n_out) {
    static const std::set<std::string> kVehicles = {
        "REGULAR_VEHICLE", "LARGE_VEHICLE",     "BUS",        "BOX_TRUCK",       "TRUCK",
        "TRUCK_CAB",       "VEHICULAR_TRAILER", "SCHOOL_BUS", "ARTICULATED_BUS", "MOTORCYCLE"};
    const Pose3d pose = av2Pose(ts);
    std::size_t n = 0;
    std::size_t hit = 0;
    for (const auto& c : readCsv(kAv2 + "/annotations_at_sweeps.csv")) {
      if (c[0] != ts || !kVehicles.contains(c[2]) || std::stoi(c[13]) < 20) {
        continue;
      }
      const Eigen::Vector3d center_ego(std::stod(c[10]), std::stod(c[11]), std::stod(c[12]));
      const Eigen::Vector3d center_map = pose * center_ego;
      if ((center_map - r.sensor_origin_map).head<2>().norm() > 40.0) {
        continue;
      }
      const Eigen::Matrix3d rot =
          Eigen::Quaterniond(std::stod(c[6]), std::stod(c[7]), std::stod(c[8]), std::stod(c[9]))
              .toRotationMatrix();
      const double hl = 0.5 * std::stod(c[3]);
      const double hw = 0.5 * std::stod(c[4]);
      std::vector<Eigen::Vector2d> poly;
      for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        poly.emplace_back(
            (pose * (center_ego + rot * Eigen::Vector3d(sx * hl, sy * hw, 0.0))).head<2>());
      }
      ++n;
      const GridGeometry& g = r.visibility.geometry;
      bool found = false;
      for (int y = 0; y < g.height && !found; ++y) {
        for (int x = 0; x < g.width && !found; ++x) {
          if (r.visibility.at({x, y}) == CellState::kOccupied &&
              test::insideConvex(poly, g.cellCenter({x, y}))) {
            found = true;
          }
        }
      }
      hit += found ? 1 : 0;
    }
    *n_out = n;
    return n > 0 ? static_cast<double>(hit) / static_cast<double>(n) : 0.0;
  }

  static std::map<std::string, MappingFrameResult> results_;
  static MappingFrameResult first_alone_;
};
std::map<std::string, MappingFrameResult> Av2Sweeps::results_;
MappingFrameResult Av2Sweeps::first_alone_;

TEST_F(Av2Sweeps, AnnotatedVehiclesAreOccupied) {
  std::size_t n = 0;
  EXPECT_GE(vehicleHitRate(kSweeps[0], first_alone_, &n), 0.9);
  EXPECT_GE(n, 10U);
  EXPECT_GE(vehicleHitRate(kSweeps[1], results_.at(kSweeps[1]), &n), 0.9);  // after fusion
  EXPECT_GE(n, 10U);
}

TEST_F(Av2Sweeps, SensorOriginFromCalibrationAndPlausibleFractions) {
  const MappingFrameResult& r = results_.at(kSweeps[1]);
  const Position3d expected = av2Pose(kSweeps[1]) * av2UpLidarOrigin();
  EXPECT_NEAR((r.sensor_origin_map - expected).norm(), 0.0, 1e-9);
  const auto cells = static_cast<double>(r.visibility.geometry.cellCount());
  EXPECT_GT(r.cells_visible / cells, 0.05);
  EXPECT_LT(r.cells_visible / cells, 0.7);
  EXPECT_GT(r.cells_occupied / cells, 0.005);
  EXPECT_LT(r.cells_occupied / cells, 0.15);
  // The ego vehicle's own footprint is not an obstacle (its returns are in the ego box).
  const Position3d ego_center = av2Pose(kSweeps[1]) * Position3d(1.4, 0.0, 0.0);
  EXPECT_NE(r.visibility.stateAt(ego_center.head<2>()), CellState::kOccupied);
}

TEST_F(Av2Sweeps, FusionKeepsStaticObstaclesOfTheFirstSweep) {
  // Sweeps 0.1 s apart: nearly every occupied cell of sweep 1 alone is still occupied after
  // fusing sweep 2 (the ego moved ~6 cm; static scene).
  const MappingFrameResult& fused = results_.at(kSweeps[1]);
  std::size_t kept = 0;
  std::size_t total = 0;
  const GridGeometry& g = first_alone_.visibility.geometry;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (first_alone_.visibility.at({x, y}) != CellState::kOccupied) {
        continue;
      }
      ++total;
      kept += fused.visibility.stateAt(g.cellCenter({x, y})) == CellState::kOccupied ? 1 : 0;
    }
  }
  ASSERT_GT(total, 1000U);
  EXPECT_GT(static_cast<double>(kept) / total, 0.9);
}

}  // namespace
}  // namespace srq::mapping
