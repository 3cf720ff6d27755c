#pragma once
// A recording for `srq process`: point-cloud files with stamps, ego poses in the map frame, the
// sensor mounting, the lane map and the route, described by one manifest YAML (README.md,
// "Recordings (srq process)").
//
// Manifest (DIR/recording.yaml; every relative path is relative to the manifest's folder):
//
//   name: av2_7fab2350            # optional; default: the folder name
//   clouds:
//     format: kitti               # kitti | kitti5 | pcd: default for every frame
//     frame: ego                  # ego | sensor: the frame the points are given in (default
//     sensor) files:                      # in processing order; stamps strictly increasing
//       - {file: ../../av2_7fab2350/315966265259836000.bin, stamp_ns: 315966265259836000}
//       - {file: b.pcd, stamp_s: 12.3, format: pcd}   # stamp_s [s] or stamp_ns [ns]
//   poses:                        # ego poses T_map_ego, CSV with a header row (see below)
//     file: ../../av2_7fab2350/sweep_poses_city_SE3_egovehicle.csv
//     tolerance_s: 0.01           # [s] how far a frame may lie outside the poses' time span
//   sensor:                       # mounting T_ego_sensor: the lidar origin rays start from
//     file: ../../av2_7fab2350/lidar_calibration_egovehicle_SE3_sensor.csv
//     name: up_lidar              # the row of that CSV (column sensor_name)
//     # or inline: {x: 1.35, y: 0, z: 1.64, roll: 0, pitch: 0, yaw: 0}  ([m], [rad])
//     #        or: {x: .., y: .., z: .., qw: .., qx: .., qy: .., qz: ..}
//   lane_map:
//     file: ../../av2_7fab2350/log_map_archive_....json
//     format: av2                 # yaml | lanelet2 | av2
//     origin: {lat: 49.0, lon: 8.4}   # lanelet2 only: projection origin [deg]
//   route: [38114426, 38114349]   # lane ids, each a successor of the one before, or auto:
//                                 # the lanes the ego poses follow (srq/risk/route_match.hpp)
//   speeds:                       # optional; default: derived from the poses
//     file: speeds.csv            # stamp column + speed_mps [+ accel_mps2]
//   ego:                          # optional footprint (drawing) and reference point
//     length_m: 4.87              # [m] (default 4.6)
//     width_m: 1.85               # [m] (default 1.9)
//     center_x_m: 1.42            # [m] x of the vehicle centre in the pose frame (AV2 poses sit
//                                 #     on the rear axle; default 0: the pose is the centre)
//
// Pose / speed CSV: comma-separated, first row a header, columns found by name, order free, other
// columns ignored. Stamp: `stamp_s` [s] or `stamp_ns` / `timestamp_ns` [ns]. Position [m]:
// `x,y,z` or `tx_m,ty_m,tz_m`. Orientation: `qw,qx,qy,qz` (unit quaternion, normalised on read)
// or `roll,pitch,yaw` [rad] (R = Rz(yaw) Ry(pitch) Rx(roll)). p_map = R p_ego + t, the Argoverse 2
// convention, so its sweep_poses_city_SE3_egovehicle.csv reads as is. Rows strictly increasing in
// stamp. A poses CSV may carry `speed_mps` (and `accel_mps2`) itself.
//
// Per frame, the pose is interpolated at the frame stamp (position linear, orientation slerp);
// a stamp outside the poses' span by more than tolerance_s is an error, within it the end pose is
// used. Ego speed [m/s], when not given: the planar speed of the pose segment containing the stamp
// (0 with a single pose); acceleration [m/s^2], when not given: the difference of those speeds
// between neighbouring frames over their time step (0 for a single frame).
//
// Clouds in the `sensor` frame get cloud pose T_map_ego T_ego_sensor and sensor origin (0,0,0);
// clouds in the `ego` frame (Argoverse 2 sweeps) get T_map_ego and origin t_ego_sensor.

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/point_cloud.hpp"
#include "srq/base/types.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/route_match.hpp"
#include "srq/services/scene.hpp"

namespace srq::config {
class Section;
}

namespace srq::services {

/// One frame of a recording, with everything resolved.
struct RecordingFrame {
  std::size_t index = 0;   ///< position in the recording, from 0
  std::string cloud_file;  ///< resolved path
  mapping::CloudFormat format = mapping::CloudFormat::kKitti;      ///< unused with load_cloud
  double stamp_s = 0.0;                                            ///< [s]
  Eigen::Isometry3d ego_pose_map = Eigen::Isometry3d::Identity();  ///< T_map_ego at stamp_s
  double speed_mps = 0.0;                                          ///< [m/s] ego speed at stamp_s
  double accel_mps2 = 0.0;                                         ///< [m/s^2] ego acceleration
  double yaw_rad = 0.0;  ///< [rad] ego heading in the map frame
  /// When set, produces the frame's cloud instead of reading cloud_file (a ROS 2 bag's decoded
  /// PointCloud2 message); may throw srq::Error naming the message.
  std::function<srq::PointCloud()> load_cloud;

  /// The frame's points in the cloud frame: load_cloud() if set, else cloud_file read as `format`.
  /// @throws srq::Error naming the file or message.
  srq::PointCloud loadCloud() const;
};

/// A loaded recording manifest.
struct Recording {
  std::string manifest_file;  ///< path of the manifest YAML
  std::string name;           ///< manifest `name`, else the folder name
  std::vector<RecordingFrame> frames;
  bool clouds_in_ego_frame = false;                                   ///< clouds.frame == ego
  Eigen::Isometry3d sensor_pose_ego = Eigen::Isometry3d::Identity();  ///< T_ego_sensor
  LaneMapSource lane_map;
  std::vector<LaneId> route;    ///< empty until resolveAutoRoute() when route_auto
  bool route_auto = false;      ///< `route: auto`: the route comes from the ego poses
  double ego_length_m = 4.6;    ///< [m] footprint length
  double ego_width_m = 1.9;     ///< [m] footprint width
  double ego_center_x_m = 0.0;  ///< [m] vehicle centre ahead of the pose origin (ego frame x)

  /// Pose of frame f's cloud in the map frame (T_map_cloud).
  Eigen::Isometry3d cloudPoseMap(const RecordingFrame& f) const;
  /// The lidar origin in the cloud frame (where rays start).
  Position3d sensorOriginCloud() const;
  /// The ego state of frame f for the risk stage: the vehicle centre (pose origin moved by
  /// ego_center_x_m along the heading), heading, speed, acceleration and footprint.
  risk::EgoState egoState(const RecordingFrame& f) const;
};

/// Loads DIR/recording.yaml (or the manifest file itself when `path` is a file), reads the pose,
/// calibration and speed CSVs and resolves every frame. Clouds and the lane map are not read here
/// (only checked to exist), so a corrupt cloud fails later, for that frame only.
/// @throws ParseError / ConfigError / ValidationError / IoError naming the file and key or row.
Recording loadRecording(const std::string& path);

/// Reads the `route:` key of `root` into rec: a list of lane ids (at least one) or `auto`
/// (rec.route_auto set, rec.route cleared). @throws ConfigError naming the key.
void readRouteKey(config::Section& root, Recording& rec);

/// Resolves `route: auto` (rec.route_auto): matches the frames' ego states (vehicle centre and
/// heading, egoState()) on `map` and sets rec.route to the matched lanes.
/// @returns the match (its pose lanes and why the route ends where it does).
/// @throws RouteError naming the recording, frame and stamp when the drive does not follow the
///         lane graph (srq::matchRoute), InputError when the recording has no frames.
RouteMatch resolveAutoRoute(Recording& rec, const LaneMap& map,
                            const RouteMatchOptions& options = {});

/// Reads an `ego:` footprint section (length_m, width_m, center_x_m) into rec, keeping rec's values
/// for absent keys; shared by recording manifests and the DDS services' inline scenes.
/// @throws ConfigError naming the key when a length/width is not > 0 or the centre not finite.
void readEgoFootprint(config::Section& ego, Recording& rec);

/// Reads a `sensor:` section (a calibration CSV row or an inline pose) as T_ego_sensor.
/// @throws ConfigError / ParseError naming the key or file.
Eigen::Isometry3d readSensorSection(config::Section& sensor, const std::string& base_dir);

/// A timed pose, as read from a poses CSV.
struct StampedPose {
  double stamp_s = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::optional<double> speed_mps;
  std::optional<double> accel_mps2;
};

/// Reads a pose CSV as documented above. @throws ParseError naming the file and line.
std::vector<StampedPose> readPoseCsv(const std::string& file);

/// Pose at stamp t: linear/slerp interpolation between the bracketing rows, the end row within
/// tolerance_s outside the span. @throws InputError naming `what` when t is further outside.
Eigen::Isometry3d interpolatePose(const std::vector<StampedPose>& poses, double t_s,
                                  double tolerance_s, const std::string& what);

}  // namespace srq::services
