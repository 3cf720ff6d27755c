#pragma once
// A ROS 2 bag as a srq recording: the PointCloud2 topic gives the frames, nav_msgs/Odometry (or
// tf2_msgs/TFMessage map -> base_link) the ego poses, and what a bag does not carry (lane map,
// route, sensor mounting, ego footprint) comes from options or a small bag manifest:
//
//   # srq_bag.yaml (default: <bag folder>/srq_bag.yaml when it exists)
//   name: my_drive                    # optional; default: the bag folder name
//   cloud_topic: /points              # optional; default: the one PointCloud2 topic
//   pose_topic: /odom                 # optional; default: the one Odometry topic, else /tf
//   clouds_frame: ego                 # ego | sensor; default: ego when the clouds' frame_id is
//                                     #   the pose's child frame, else sensor
//   ego_frame: base_link              # TFMessage poses: child frame (default base_link)
//   map_frame: map                    # TFMessage poses: parent frame (default map)
//   tolerance_s: 0.01                 # [s] as poses.tolerance_s of recording.yaml
//   lane_map: {file: map.json, format: av2}   # as in recording.yaml
//   route: [38114426, 38114349]   # or auto (the lanes the ego poses follow)
//   sensor: {x: 1.35, y: 0, z: 1.64, qw: 1, qx: 0, qy: 0, qz: 0}   # as in recording.yaml
//   ego: {length_m: 4.87, width_m: 1.85, center_x_m: 1.42}
//
// Frame stamps are the clouds' header stamps; poses are interpolated at them as for folder
// recordings. Ego speed: the planar norm of the Odometry twist (interpolated) when any Odometry
// twist is non-zero, else derived from the poses as for a folder recording; acceleration from
// the frames' speed differences. The sensor mounting, when neither option nor manifest gives it,
// is the /tf_static transform ego frame -> the clouds' frame_id (clouds in the sensor frame).
// The clouds' messages stay in memory; each frame decodes its own in RecordingFrame::loadCloud().

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/types.hpp"
#include "srq/services/recording.hpp"

namespace srq::bag {

/// Command-line values; each set one overrides the manifest's.
struct BagInputOptions {
  std::string bag;       ///< folder with metadata.yaml, or a .db3 / .mcap file
  std::string manifest;  ///< srq bag manifest; "" = <bag folder>/srq_bag.yaml if present
  std::string cloud_topic;
  std::string pose_topic;
  std::string clouds_frame;  ///< "" (auto), "ego", "sensor"
  std::string lane_map_file;
  std::string lane_map_format;  ///< "" = from the extension (.json av2, .osm lanelet2, else yaml)
  std::optional<double> origin_lat_deg;
  std::optional<double> origin_lon_deg;
  std::vector<LaneId> route;
  bool route_auto = false;  ///< --route auto: the route the bag's ego poses follow
  std::optional<Eigen::Isometry3d> sensor_pose_ego;  ///< T_ego_sensor
};

/// @throws InputError / ParseError / ConfigError naming the bag, topic, message or key.
services::Recording loadBagRecording(const BagInputOptions& options);

/// Writes a folder recording as a bag: /points (PointCloud2 in base_link or lidar, as the
/// recording's clouds), /odom (Odometry map -> base_link with the frame's speed as twist),
/// /tf_static (base_link -> lidar, the mounting), and srq_bag.yaml beside it with the lane map
/// (absolute path), route, sensor and ego footprint, so `srq process --bag` needs no options.
/// @returns the number of frames written. @throws srq::Error naming the file.
std::size_t writeRecordingBag(const services::Recording& rec, const std::string& folder,
                              const std::string& storage, const std::string& compression);

}  // namespace srq::bag
