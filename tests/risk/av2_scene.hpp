#pragma once
// The real Argoverse 2 scene bundled in data/av2_7fab2350 (Pittsburgh): its vector map, a route
// along the ego's lane through the intersection ahead, the ego pose of the first sweep, and the
// visibility raster the mapping pipeline builds from that sweep (sensor: the up_lidar mounting).

#include <Eigen/Geometry>
#include <string>

#include "srq/mapping/cloud_io.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/risk_assessment.hpp"

namespace srq::risk::test {

struct Av2Scene {
  LaneMap map;
  Route route;
  EgoState ego;
  VisibilityGrid grid;          ///< the pedestrian raster
  VisibilityGrid grid_vehicle;  ///< the vehicle raster of the same sweep
};

inline std::string av2Dir() { return std::string(SRQ_DATA_DIR) + "/av2_7fab2350/"; }

inline Av2Scene loadAv2Scene() {
  Av2Scene s;
  s.map = loadAv2MapJson(
      av2Dir() + "log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json");
  // The ego's lane (38114426 -> 38114349), the intersection lane 38114428, and on beyond.
  s.route = Route::build(s.map, {38114426, 38114349, 38114428, 38114332, 38109824});
  // sweep_poses_city_SE3_egovehicle.csv, first row (timestamp 315966265259836000).
  const Eigen::Quaterniond q(0.959913855389, -0.00744582713874, -0.0215228021716, -0.279368428561);
  srq::Pose3d T_city_ego = srq::Pose3d::Identity();
  T_city_ego.linear() = q.normalized().toRotationMatrix();
  T_city_ego.translation() = Eigen::Vector3d(5223.81375744, 2385.37305919, 69.0697341039);
  s.ego.position_m = T_city_ego.translation().head<2>();
  const Eigen::Vector3d fwd = T_city_ego.linear() * Eigen::Vector3d::UnitX();
  s.ego.yaw_rad = std::atan2(fwd.y(), fwd.x());
  s.ego.speed_mps = 5.0;
  // lidar_calibration_egovehicle_SE3_sensor.csv: up_lidar at (1.35018, 0, 1.64042) in the ego
  // frame; the sweep is already in the ego frame.
  mapping::MappingPipeline pipeline{mapping::MappingOptions{}};
  const srq::PointCloud cloud =
      mapping::readCloud(av2Dir() + "315966265259836000.bin", mapping::CloudFormat::kKitti);
  mapping::MappingFrameResult r =
      pipeline.processFrame(cloud, T_city_ego, Eigen::Vector3d(1.35018, 0.0, 1.64042));
  s.grid = std::move(r.visibility);
  s.grid_vehicle = std::move(r.visibility_vehicle);
  return s;
}

}  // namespace srq::risk::test
