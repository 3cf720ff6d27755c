# srq DDS service configuration: srq-perception-service and srq-planner-service --config F.
# Every key: # [unit] meaning (default). Unknown keys are an error at start-up. Relative paths are
# relative to this file. Transport settings come from CYCLONEDDS_URI (cyclonedds-loopback.xml for
# one host).

srq_config: srq.yaml             # [path] the main srq configuration (omit: built-in defaults)

dds:
  # domain_id: 0                 # [-] DDS domain id 0..232 (default: Cyclone's default domain, 0)
  partition: ""                  # [-] DDS partition of every topic ("" = default partition, as ROS 2)
  max_lag_s: 1.0                 # [s] inputs whose stamp lags the newest input stamp by more are stale (1.0)
  ego_match_s: 0.05              # [s] a cloud pairs with the ego state nearest its stamp within this (0.05)
  ego_wait_s: 1.0                # [s] wall time a cloud waits for its ego state before rejection (1.0)
  status_period_s: 1.0           # [s] heartbeat period of rt/srq/status (1.0; also sent on every change)
  publish_heatmap: true          # [bool] publish rt/occlusion_risk/heatmap rgb8 every frame (true)
  publish_grid_map: true         # [bool] publish rt/occlusion_risk/grid GridMap, ~5 MB, every frame (true)
  history_depth: 10              # [frames] KEEP_LAST depth of every topic (10)
  sensor_reliability: best_effort  # [-] cloud/ego readers: best_effort (matches any writer) | reliable (repairs losses; reliable writers only) (best_effort)
  ego_input: ego_state           # [-] ego_state (srq_msgs/EgoState on rt/ego_state) | odometry (ego_state)
  odometry:                      # nav_msgs/Odometry ego input, used with ego_input: odometry
    topic: rt/localization/kinematic_state  # [-] DDS topic (rt/localization/kinematic_state, Autoware's)
    frame_id: map                # [-] required header.frame_id, the lane map's frame (map)
    child_frame_id: base_link    # [-] required child_frame_id, the rear-axle vehicle frame (base_link)
  costmap_full_scale_risk: 10.0  # [risk] risk drawn as cost 100 on rt/occlusion_risk/costmap (10.0)
  publish_speed_limits: true     # [bool] perception: publish rt/speed_limits; false with a planner on the risk map (true)
  planner_input: limits          # [-] planner: limits (rt/speed_limits) | risk_map (risk_map_topic + rt/occlusion_risk/stop, sampled along the scene's route; docs/route_sampling.md) (limits)
  risk_map_corridor_half_width_m: 0.1  # [m] planner, risk_map: half-width of the corridor the map is sampled over; perception crops the route grid to it (0.1)
  publish_route_grid: true       # [bool] perception: publish rt/occlusion_risk/route_grid, the class risk layers over the route corridor, every frame (true)
  route_grid_margin_m: 1.0       # [m] perception: the route grid reaches this far beyond the corridor (1.0)
  risk_map_topic: rt/occlusion_risk/route_grid  # [-] planner, risk_map: GridMap topic it plans from; rt/occlusion_risk/grid for the whole map (rt/occlusion_risk/route_grid)

scene:                           # perception, and the planner with planner_input: risk_map
  # Lane map, route, sensor mounting, cloud frame and ego footprint from a recording manifest
  # (services/include/srq/services/recording.hpp) ...
  recording: ../../data/samples/av2_7fab2350/recording.yaml
  # ... or inline instead of `recording`:
  # lane_map: {file: lanes.yaml, format: yaml}   # [path], yaml | lanelet2 (+ origin: {lat, lon} [deg]) | av2
  # route: [1, 2, 3]                             # [lane ids] each a successor of the one before
  # sensor: {x: 1.35, y: 0.0, z: 1.64, roll: 0.0, pitch: 0.0, yaw: 0.0}  # [m], [rad] T_ego_sensor
  # cloud_frame: sensor                          # sensor | ego: frame of rt/points clouds (sensor)
  # ego: {length_m: 4.6, width_m: 1.9, center_x_m: 0.0}  # [m] footprint; centre ahead of the pose origin
