// Visibility from evidence on real scans (docs/visibility.md), measured on the pedestrian raster
// as `srq visibility` writes it (map_server PGM + YAML, read back):
//  * ground evidence: cells holding ground returns, with no return above the ground band in them
//    or their 8 neighbours, within 45 m of the sensor, are VISIBLE (the beam reached the ground
//    there, so anything standing in the cell would have been hit);
//  * shadows stay: behind annotated Argoverse 2 vehicles (>= 1.4 m tall, >= 20 points, 5-35 m
//    away) the cells 1-4 m behind the far face, inside the central 70 % of the angular width, are
//    not VISIBLE (median vehicle >= 0.95, 22 of 30 vehicle-sweeps; some near vehicles fall
//    short, see the test), and at a 0.6 m target height every vehicle whose box matches the
//    scan reaches 0.95;
//  * no evidence is no visibility: 3-point and empty clouds give only the sensor's cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "mapping/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/grid_io.hpp"
#include "srq/mapping/mapping_pipeline.hpp"

namespace srq::mapping {
namespace {

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw IoError(path + ": cannot open");
  }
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

/// The pedestrian raster of one frame, written as map_server files and read back.
VisibilityGrid writtenPedestrianRaster(const MappingFrameResult& r, const std::string& name) {
  const auto dir = test::tempDir(name);
  writeVisibilityPgm(r.visibility, (dir / "v.pgm").string(), (dir / "v.yaml").string());
  return readVisibilityPgm((dir / "v.yaml").string());
}

/// Ground-evidence share: `ground_z_below` is the ground band's top in the cloud frame.
double groundEvidenceShare(const PointCloud& cloud, const Pose3d& cloud_pose_map,
                           const Position3d& sensor_map, double ground_z_below,
                           const VisibilityGrid& v, std::size_t* n_cells) {
  const GridGeometry& g = v.geometry;
  std::vector<std::uint8_t> ground(g.cellCount(), 0);
  std::vector<std::uint8_t> above(g.cellCount(), 0);
  for (const Point3f& p : cloud.xyz) {
    const Position3d m = cloud_pose_map * p.cast<double>();
    const auto c = g.cellOf(m.head<2>());
    if (c) {
      (p.z() < ground_z_below ? ground : above)[g.linearIndex(*c)] = 1;
    }
  }
  std::size_t n = 0;
  std::size_t seen = 0;
  for (int y = 1; y + 1 < g.height; ++y) {
    for (int x = 1; x + 1 < g.width; ++x) {
      if (ground[g.linearIndex({x, y})] == 0U ||
          (g.cellCenter({x, y}) - sensor_map.head<2>()).norm() > 45.0) {
        continue;
      }
      bool clear = true;
      for (int dy = -1; dy <= 1 && clear; ++dy) {
        for (int dx = -1; dx <= 1 && clear; ++dx) {
          clear = above[g.linearIndex({x + dx, y + dy})] == 0U;
        }
      }
      if (clear) {
        ++n;
        seen += v.at({x, y}) == CellState::kVisible ? 1 : 0;
      }
    }
  }
  *n_cells = n;
  return n > 0 ? static_cast<double>(seen) / static_cast<double>(n) : 0.0;
}

std::string kittiFrame(int i) {
  return std::string(SRQ_DATA_DIR) + "/kitti_raw/000000000" + std::to_string(i) + ".bin";
}

TEST(VisibilityEvidence, KittiGroundEvidenceIsVisible) {
  // Consecutive frames of one drive, ~0.1 s apart; no poses: each frame on its own.
  for (int i = 0; i < 3; ++i) {
    const PointCloud cloud = readCloud(kittiFrame(i), CloudFormat::kKitti);
    MappingPipeline pipeline{MappingOptions{}};
    const MappingFrameResult r =
        pipeline.processFrame(cloud, Pose3d::Identity(), Position3d::Zero());
    EXPECT_FALSE(r.scan_degenerate);
    const VisibilityGrid v = writtenPedestrianRaster(r, "vis_kitti_" + std::to_string(i));
    std::size_t n = 0;
    const double share =
        groundEvidenceShare(cloud, Pose3d::Identity(), r.sensor_origin_map, -1.4, v, &n);
    std::printf("KITTI frame %d: ground-evidence share %.4f of %zu cells\n", i, share, n);
    EXPECT_GT(n, 4000U) << "frame " << i;  // ~6k such cells in these street frames
    EXPECT_GE(share, 0.97) << "frame " << i << ": " << n << " ground-evidence cells";
  }
}

/// The pipeline's results, clouds and written pedestrian rasters of both Argoverse 2 sweeps.
struct Av2Sweeps {
  std::vector<PointCloud> clouds;
  std::vector<MappingFrameResult> results;
  std::vector<VisibilityGrid> rasters;
};

Av2Sweeps processAv2Sweeps(const MappingOptions& options, const std::string& tag) {
  Av2Sweeps out;
  MappingPipeline pipeline{options};
  for (const auto& ts : kSweeps) {
    out.clouds.push_back(readCloud(kAv2 + "/" + ts + ".bin", CloudFormat::kKitti));
    out.results.push_back(
        pipeline.processFrame(out.clouds.back(), av2Pose(ts), av2UpLidarOrigin()));
    out.rasters.push_back(writtenPedestrianRaster(out.results.back(), tag + ts));
  }
  return out;
}

class Av2Evidence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { sweeps_ = processAv2Sweeps(MappingOptions{}, "vis_av2_"); }
  static void TearDownTestSuite() { sweeps_ = Av2Sweeps{}; }
  static Av2Sweeps sweeps_;
};
Av2Sweeps Av2Evidence::sweeps_;

TEST_F(Av2Evidence, GroundEvidenceIsVisible) {
  for (std::size_t k = 0; k < kSweeps.size(); ++k) {
    EXPECT_FALSE(sweeps_.results[k].scan_degenerate);
    std::size_t n = 0;
    // Ego frame: origin on the ground under the rear axle, so the ground band is z < 0.2 m.
    const double share =
        groundEvidenceShare(sweeps_.clouds[k], av2Pose(kSweeps[k]),
                            sweeps_.results[k].sensor_origin_map, 0.2, sweeps_.rasters[k], &n);
    std::printf("AV2 %s: ground-evidence share %.4f of %zu cells\n", kSweeps[k].c_str(), share, n);
    EXPECT_GT(n, 3000U) << kSweeps[k];  // ~3.8k such cells
    EXPECT_GE(share, 0.97) << kSweeps[k] << ": " << n << " ground-evidence cells";
  }
}

// Angle of v relative to the direction `ref` [rad], in (-pi, pi].
double relAngle(const Eigen::Vector2d& v, const Eigen::Vector2d& ref) {
  return std::atan2(ref.x() * v.y() - ref.y() * v.x(), ref.dot(v));
}

/// One annotated vehicle in one sweep: the share of the cells 1-4 m behind its far face (inside
/// the central 70 % of its angular width) that the pedestrian raster does not call VISIBLE.
struct Shadow {
  std::string id;     ///< the annotation's track id
  std::string sweep;  ///< the sweep's timestamp
  double fraction = 0.0;
  std::size_t cells = 0;
  std::size_t hidden = 0;
  bool matches_scan = true;  ///< some of its returns lie on the lidar's side of its centre
};

/// Every vehicle of the sample that the shadow check covers (>= 1.4 m tall, >= 20 points, 5-35 m
/// from the lidar), measured on `s`'s rasters.
std::vector<Shadow> measureShadows(const Av2Sweeps& s) {
  static const std::set<std::string> kVehicles = {
      "REGULAR_VEHICLE", "LARGE_VEHICLE",     "BUS",        "BOX_TRUCK",       "TRUCK",
      "TRUCK_CAB",       "VEHICULAR_TRAILER", "SCHOOL_BUS", "ARTICULATED_BUS", "MOTORCYCLE"};
  std::vector<Shadow> out;
  const Eigen::Vector3d lidar_ego = av2UpLidarOrigin();
  for (std::size_t k = 0; k < kSweeps.size(); ++k) {
    const Pose3d pose = av2Pose(kSweeps[k]);
    const Eigen::Vector2d lidar = s.results[k].sensor_origin_map.head<2>();
    const VisibilityGrid& v = s.rasters[k];
    const GridGeometry& g = v.geometry;
    for (const auto& c : readCsv(kAv2 + "/annotations_at_sweeps.csv")) {
      if (c[0] != kSweeps[k] || !kVehicles.contains(c[2]) || std::stod(c[5]) < 1.4 ||
          std::stoi(c[13]) < 20) {
        continue;
      }
      const Eigen::Vector3d center_ego(std::stod(c[10]), std::stod(c[11]), std::stod(c[12]));
      const Eigen::Vector2d center = (pose * center_ego).head<2>();
      const double dist = (center - lidar).norm();
      if (dist < 5.0 || dist > 35.0) {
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
      // Angular width seen from the lidar, relative to the direction of the centre.
      const Eigen::Vector2d ref = center - lidar;
      double a_lo = std::numbers::pi;
      double a_hi = -std::numbers::pi;
      for (const auto& p : poly) {
        a_lo = std::min(a_lo, relAngle(p - lidar, ref));
        a_hi = std::max(a_hi, relAngle(p - lidar, ref));
      }
      const double a_mid = 0.5 * (a_lo + a_hi);
      const double half = 0.35 * (a_hi - a_lo);
      Shadow sh{c[1], kSweeps[k]};
      const double reach = dist + hl + hw + 4.5;
      const CellIndex c0 = g.cellOfUnchecked(lidar - Eigen::Vector2d(reach, reach));
      const CellIndex c1 = g.cellOfUnchecked(lidar + Eigen::Vector2d(reach, reach));
      for (int y = std::max(0, c0.y()); y <= std::min(g.height - 1, c1.y()); ++y) {
        for (int x = std::max(0, c0.x()); x <= std::min(g.width - 1, c1.x()); ++x) {
          const Eigen::Vector2d p = g.cellCenter({x, y});
          const Eigen::Vector2d d = p - lidar;
          if (std::abs(relAngle(d, ref) - a_mid) > half) {
            continue;
          }
          // Far face along this ray: the exit of the segment lidar -> p from the box.
          const Eigen::Vector2d dir = d.normalized();
          double t_exit = -1.0;
          for (std::size_t i = 0; i < poly.size(); ++i) {
            const Eigen::Vector2d a = poly[i];
            const Eigen::Vector2d e = poly[(i + 1) % poly.size()] - a;
            const double den = dir.x() * e.y() - dir.y() * e.x();
            if (std::abs(den) < 1e-12) {
              continue;
            }
            const Eigen::Vector2d w = a - lidar;
            const double t = (w.x() * e.y() - w.y() * e.x()) / den;
            const double u = (w.x() * dir.y() - w.y() * dir.x()) / den;
            if (u >= 0.0 && u <= 1.0) {
              t_exit = std::max(t_exit, t);
            }
          }
          const double behind = d.norm() - t_exit;
          if (t_exit > 0.0 && behind >= 1.0 && behind <= 4.0) {
            ++sh.cells;
            sh.hidden += v.at({x, y}) != CellState::kVisible ? 1 : 0;
          }
        }
      }
      EXPECT_GT(sh.cells, 10U) << c[1];
      sh.fraction =
          static_cast<double>(sh.hidden) / static_cast<double>(std::max<std::size_t>(1, sh.cells));
      // Does the box describe what the scan saw? The lidar sees an object's near side first, so
      // some of its returns above the ground band lie nearer to the lidar than the box centre.
      const double height = std::stod(c[5]);
      const double centre_dist_ego = (center_ego - lidar_ego).head<2>().norm();
      std::size_t near_side = 0;
      for (const Point3f& q : s.clouds[k].xyz) {
        const Eigen::Vector3d b = rot.transpose() * (q.cast<double>() - center_ego);
        if (std::abs(b.x()) < hl && std::abs(b.y()) < hw && b.z() > 0.25 - 0.5 * height &&
            b.z() < 0.5 * height &&
            (q.cast<double>() - lidar_ego).head<2>().norm() < centre_dist_ego) {
          ++near_side;
        }
      }
      sh.matches_scan = near_side > 0;
      std::printf("shadow %s %s at %.1f m: %zu / %zu not visible (%.3f)%s\n", kSweeps[k].c_str(),
                  c[1].substr(0, 8).c_str(), dist, sh.hidden, sh.cells, sh.fraction,
                  sh.matches_scan ? "" : ", box does not match the scan");
      out.push_back(sh);
    }
  }
  return out;
}

TEST_F(Av2Evidence, ShadowsBehindAnnotatedVehiclesStay) {
  const std::vector<Shadow> shadows = measureShadows(sweeps_);
  ASSERT_GE(shadows.size(), 10U);  // the check must not be vacuous
  std::vector<double> fractions;
  std::size_t all_cells = 0;
  std::size_t all_hidden = 0;
  std::set<std::string> mismatched;  // annotations whose box does not match the scan
  double worst_matched = 1.0;        // the lowest fraction among the others
  for (const Shadow& sh : shadows) {
    fractions.push_back(sh.fraction);
    all_cells += sh.cells;
    all_hidden += sh.hidden;
    if (sh.matches_scan) {
      worst_matched = std::min(worst_matched, sh.fraction);
    } else {
      mismatched.insert(sh.id);
    }
  }
  std::sort(fractions.begin(), fractions.end());
  std::printf("shadow cells not visible: %zu / %zu, median vehicle %.3f\n", all_hidden, all_cells,
              fractions[fractions.size() / 2]);
  // Measured (behind_obstacle_margin_m 0.2, through_obstacle_shadow_m 5 m): 22 of the 30
  // vehicle-sweeps reach 0.95, every one from 22 m on and two of the four 6-13 m away, the median
  // 1.000, all cells 0.898. Below 0.95 (docs/visibility.md, "Known gaps"): a car seen side-on 6 m
  // away (385b295b, 0.76 / 0.79), whose hood and trunk are 1.0-1.3 m high, so the beams over them
  // pass 0.5-0.8 m above the ground 1-4 m behind (a child there would be hit); a car passing at
  // 8 m/s (d5bc0f50, 0.85 / 0.91), which moved during the sweep; a car 12.6 m away (3845efed, 0.85
  // / 0.86) whose box reaches 3 deg beyond its returns. One annotation (a409f36b, 7.7 m, both
  // sweeps) has no return on the lidar's side of its centre: its nearer half holds ground returns
  // and the cells behind it are open road the lidar saw, so it is no shadow case.
  const auto reached = static_cast<std::size_t>(
      std::count_if(fractions.begin(), fractions.end(), [](double f) { return f >= 0.95; }));
  std::printf("vehicle-sweeps with >= 0.95 not visible: %zu / %zu\n", reached, fractions.size());
  EXPECT_GE(reached, 22U);
  EXPECT_GE(fractions[fractions.size() / 2], 0.95);
  EXPECT_GE(static_cast<double>(all_hidden) / static_cast<double>(all_cells), 0.89);
  EXPECT_LE(mismatched.size(), 1U);
  EXPECT_GE(worst_matched, 0.75);
}

// The shadow check against the target height: at pedestrian_height_m 0.6 m (a crouching child)
// instead of the shipped 1.0 m, every vehicle-sweep whose box matches the scan keeps >= 0.95 of
// its shadow cells not VISIBLE, the beams over hoods and trunks no longer count as seeing such a
// target 1-4 m behind, and the ground evidence is unchanged (a beam that ended on the ground saw
// a target of any height). The price (docs/visibility.md, "Target height"): a 0.8 m hedge then
// hides a target in a strip behind it.
TEST(VisibilityEvidence, ACrouchingChildHeightKeepsEveryMatchedShadow) {
  MappingOptions o;
  o.visibility.pedestrian_height_m = 0.6;
  const Av2Sweeps s = processAv2Sweeps(o, "vis_av2_h06_");
  const std::vector<Shadow> shadows = measureShadows(s);
  ASSERT_GE(shadows.size(), 10U);
  std::set<std::string> mismatched;
  for (const Shadow& sh : shadows) {
    if (sh.matches_scan) {
      EXPECT_GE(sh.fraction, 0.95) << sh.id << " in sweep " << sh.sweep;
    } else {
      mismatched.insert(sh.id);
    }
  }
  EXPECT_LE(mismatched.size(), 1U);
  for (std::size_t k = 0; k < kSweeps.size(); ++k) {
    std::size_t n = 0;
    const double share = groundEvidenceShare(s.clouds[k], av2Pose(kSweeps[k]),
                                             s.results[k].sensor_origin_map, 0.2, s.rasters[k], &n);
    EXPECT_GE(share, 0.97) << kSweeps[k];
  }
}

TEST(VisibilityEvidence, NearEmptyAndEmptyScansShowOnlyTheSensorCell) {
  // Three ground returns a few metres out, and a valid cloud with no point at all (a blocked
  // lidar): degenerate scans, so nothing is VISIBLE but the sensor's own cell, and the ego body
  // rule does not apply either.
  PointCloud three;
  three.xyz = {Point3f(5.0F, 0.0F, -1.7F), Point3f(0.0F, 6.0F, -1.7F), Point3f(-7.0F, 1.0F, -1.7F)};
  for (const PointCloud& cloud : {three, PointCloud{}}) {
    MappingPipeline pipeline{MappingOptions{}};
    const MappingFrameResult r =
        pipeline.processFrame(cloud, Pose3d::Identity(), Position3d::Zero());
    EXPECT_TRUE(r.scan_degenerate) << cloud.size();
    const VisibilityGrid v = writtenPedestrianRaster(r, "vis_empty");
    EXPECT_EQ(v.count(CellState::kVisible), 1U) << cloud.size();
    EXPECT_EQ(v.stateAt({0.0, 0.0}), CellState::kVisible);
    EXPECT_EQ(r.visibility_vehicle.count(CellState::kVisible), 1U);
  }
}

TEST(VisibilityEvidence, DegenerateScanThresholds) {
  // A real frame passes; the same frame thinned to its first 900 points (< 1000) is degenerate.
  const PointCloud cloud = readCloud(kittiFrame(0), CloudFormat::kKitti);
  MappingPipeline full{MappingOptions{}};
  const MappingFrameResult r = full.processFrame(cloud, Pose3d::Identity(), Position3d::Zero());
  EXPECT_FALSE(r.scan_degenerate);
  EXPECT_GT(r.azimuth_coverage, 0.95);
  PointCloud few;
  few.xyz.assign(cloud.xyz.begin(), cloud.xyz.begin() + 900);
  MappingPipeline thin{MappingOptions{}};
  const MappingFrameResult t = thin.processFrame(few, Pose3d::Identity(), Position3d::Zero());
  EXPECT_TRUE(t.scan_degenerate);
  EXPECT_EQ(t.visibility.count(CellState::kVisible), 1U);
}

}  // namespace
}  // namespace srq::mapping
