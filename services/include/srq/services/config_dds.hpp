#pragma once
// Configuration of the DDS services (srq-perception-service, srq-planner-service): a small YAML
// file of its own that points at the main srq config (whose top level accepts only mapping, risk
// and planning) and adds the DDS settings and the scene. Unknown keys are rejected at start-up.
//
//   srq_config: srq.yaml      # [path] main srq configuration, relative to this file (omit:
//   defaults) dds:                      # DdsServiceOptions, see below
//     domain_id: 0
//   scene:                    # perception only: EITHER a recording manifest ...
//     recording: ../../data/samples/av2_7fab2350/recording.yaml
//   # ... OR inline:
//   #   lane_map: {file: lanes.yaml, format: yaml}   # yaml | lanelet2 (+ origin: {lat, lon}) | av2
//   #   route: [1, 2, 3]
//   #   sensor: {x: 1.35, y: 0, z: 1.64, roll: 0, pitch: 0, yaw: 0}  # T_ego_sensor [m], [rad]
//   #   cloud_frame: sensor   # sensor | ego: the frame rt/points clouds are given in
//   #   ego: {length_m: 4.6, width_m: 1.9, center_x_m: 0.0}
//
// services/config/srq_service.yaml is the shipped example (every key commented).

#include <cstdint>
#include <optional>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/services/config.hpp"
#include "srq/services/recording.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::services {

/// The nav_msgs/Odometry ego input (`dds.odometry:`), used when `dds.ego_input: odometry`.
struct OdometryInputOptions {
  /// [-] DDS topic ("rt/" + the ROS topic; Autoware's /localization/kinematic_state).
  std::string topic = "rt/localization/kinematic_state";
  /// [-] required header.frame_id: the frame of the pose, the lane map's frame.
  std::string frame_id = "map";
  /// [-] required child_frame_id: the vehicle frame the pose places and the twist is given in
  /// (the rear-axle base frame the scene's sensor mounting refers to).
  std::string child_frame_id = "base_link";
};

/// DDS settings shared by the services (`dds:`).
struct DdsServiceOptions : Validatable<DdsServiceOptions> {
  /// [-] DDS domain id (0..232). Absent: Cyclone's default domain (0 unless CYCLONEDDS_URI says
  /// otherwise). Tests give every run its own.
  std::optional<std::uint32_t> domain_id;
  /// [-] DDS partition of every topic ("" = the default partition, which ROS 2 uses).
  std::string partition;
  /// [s] an input whose stamp lags the newest input stamp by more than this is stale and
  /// rejected (StampGateOptions; 1 s = 10 lidar frames at 10 Hz).
  double max_lag_s = 1.0;
  /// [s] a cloud is paired with the ego state nearest its stamp within this (half a 10 Hz lidar
  /// period; the replay tool publishes both with the same stamp).
  double ego_match_s = 0.05;
  /// [s] wall time a cloud waits for a matching ego state before it is rejected.
  double ego_wait_s = 1.0;
  /// [s] period of the status topic rt/srq/status (counters of received/rejected/published).
  double status_period_s = 1.0;
  /// [bool] render and publish rt/occlusion_risk/heatmap (rgb8) every frame.
  bool publish_heatmap = true;
  /// [bool] publish rt/occlusion_risk/grid (GridMap, ~5 MB a frame at 500 x 500) every frame.
  bool publish_grid_map = true;
  /// [frames] KEEP_LAST depth of the inputs and outputs (RELIABLE: a slow reader holds this many
  /// before the writer blocks).
  int history_depth = 10;
  /// [-] reliability of the sensor-input readers (clouds, ego pose): "best_effort" (default;
  /// matches BEST_EFFORT and RELIABLE writers) or "reliable" (matches RELIABLE writers only, and
  /// repairs lost fragments: over a lossy link a BEST_EFFORT megabyte cloud is lost whenever any
  /// of its ~1000 datagrams is).
  std::string sensor_reliability = "best_effort";
  /// [-] the ego input of both services: "ego_state" (srq_msgs/EgoState on rt/ego_state) or
  /// "odometry" (nav_msgs/Odometry, see `odometry`).
  std::string ego_input = "ego_state";
  OdometryInputOptions odometry;
  /// [risk] risk that maps to cost 100 on rt/occlusion_risk/costmap (cost = ceil(100 risk /
  /// this), capped at 100; see docs/grid_map.md). SRQ risk is in m^2/s.
  double costmap_full_scale_risk = 10.0;
  /// [bool] perception: publish rt/speed_limits. false when the planner builds its limits from
  /// the risk map (`planner_input: risk_map`); the planner then publishes them there itself.
  bool publish_speed_limits = true;
  /// [-] planner: what it plans from: "limits" (rt/speed_limits from perception) or "risk_map"
  /// (the GridMap on risk_map_topic with rt/occlusion_risk/stop, sampled along the scene's route;
  /// docs/route_sampling.md). risk_map needs a scene (lane map and route).
  std::string planner_input = "limits";
  /// [m] planner, risk_map: half-width of the ego's corridor the map is sampled over
  /// (risk::RouteSamplingOptions::corridor_half_width_m; 0.1 m, half a 0.2 m cell). The
  /// perception service crops rt/occlusion_risk/route_grid to the same corridor.
  double risk_map_corridor_half_width_m = 0.1;
  /// [bool] perception: publish rt/occlusion_risk/route_grid every frame: the vehicle_risk and
  /// pedestrian_risk layers cropped to the cells a planner on the route reads
  /// (risk::routeSamplingWindow; 0.43 MB instead of the whole map's 5 MB on the bundled sample).
  bool publish_route_grid = true;
  /// [m] perception: the route grid reaches this far beyond the corridor
  /// (risk_map_corridor_half_width_m), for a planner that samples a wider one (1.0).
  double route_grid_margin_m = 1.0;
  /// [-] planner, risk_map: the GridMap topic it plans from: rt/occlusion_risk/route_grid
  /// (default, the cropped class layers) or any topic carrying a whole map, e.g.
  /// rt/occlusion_risk/grid or another producer's.
  std::string risk_map_topic = "rt/occlusion_risk/route_grid";

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// A loaded service configuration.
struct ServiceConfig {
  std::string file;                 ///< the service config file
  SrqConfig srq = defaultConfig();  ///< from srq_config (or defaults)
  DdsServiceOptions dds;            ///< `dds:`
  /// `scene:`: lane map, route, sensor mounting, cloud frame and ego footprint, as a Recording
  /// without frames (recording.hpp). Absent when the file has no scene (a planner on limits).
  std::optional<Recording> scene;

  /// The scene. @throws ConfigError "<file>: scene: is required <for_what>" without one.
  const Recording& requireScene(const std::string& for_what) const;
};

/// Reads `dds:` into out; calls sec.finish() and out.IsValid().
/// @throws ConfigError naming the key.
void readDdsServiceOptions(config::Section& sec, DdsServiceOptions& out);

/// Loads a service config file; relative paths are relative to its folder.
/// @throws ParseError / ConfigError naming the file and key (unknown keys included); the errors
///         of loadConfig() and loadRecording() for the files it points at.
ServiceConfig loadServiceConfig(const std::string& path);

}  // namespace srq::services
