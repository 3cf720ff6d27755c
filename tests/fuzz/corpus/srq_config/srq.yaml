# srq default configuration. Every key: # [unit] meaning (default, source).
# Unknown keys are an error at start-up. Sections mirror the Options structs of each module.

mapping:
  parallel_evidence: true          # [bool] visibility evidence (and half the range crop) on a second thread while the OctoMap updates (same results)
  preprocess:
    min_range_m: 0.0                 # [m] drop points closer than this to the sensor (0 = off)
    max_range_m: 50.0                # [m] drop points farther than this from the sensor (= OctoMap range)
    remove_ego_box: true             # [bool] drop returns from the ego vehicle's body
    ego_box_min_m: [-2.7, -1.1, -2.0]  # [m] ego body box min corner, cloud-frame axes, relative to the sensor
    ego_box_max_m: [2.7, 1.1, 0.3]   # [m] ego body box max corner (car body around a roof lidar)
    voxel_leaf_m: 0.2                # [m] PCL VoxelGrid leaf (= OctoMap resolution: no end voxel lost); 0 = off
    remove_ground: true              # [bool] remove ground returns (slope-bounded elevation grid)
    ground_cell_m: 1.0               # [m] cell of the ground elevation grid
    ground_max_slope: 0.2            # [-] steepest ground slope between neighbouring cells (rise/run, 20 %)
    ground_step_tolerance_m: 0.1     # [m] slack on the slope bound (curbs, range noise)
    ground_height_threshold_m: 0.2   # [m] points this close above the local ground are ground
    ground_seed_radius_m: 10.0       # [m] radius around the sensor whose low cells seed the ground height
    ground_seed_min_depth_m: 1.0     # [m] seed cells must lie at least this far below the sensor
    azimuth_bins: 720                # [bins] azimuth table of farthest returns (no-return azimuths), 0.5 deg
  octomap:
    resolution_m: 0.2                # [m] OcTree leaf size
    max_range_m: 50.0                # [m] insertion range (longer rays: no hit)
    prob_hit: 0.7                    # [-] sensor model, occupancy probability of a hit (OctoMap default)
    prob_miss: 0.4                   # [-] sensor model, occupancy probability of a miss (OctoMap default)
    clamping_min: 0.1192             # [-] lower clamping probability (OctoMap default)
    clamping_max: 0.971              # [-] upper clamping probability (OctoMap default)
    occupancy_threshold: 0.5         # [-] probability above which a voxel is occupied
    free_space: range_image          # [enum] range_image (fast: clear occupied voxels the scan sees through) | ray_cast (OctoMap rays)
    range_image_azimuth_bin_rad: 0.0035    # [rad] range image azimuth bin (HDL-64: ~0.17 deg)
    range_image_elevation_bin_rad: 0.007   # [rad] range image elevation bin (HDL-64: ~0.4 deg)
    range_image_margin_m: 0.5        # [m] a return must lie this much behind a voxel to clear it
  visibility:
    size_x_m: 100.0                  # [m] raster extent along map x, centred on the sensor
    size_y_m: 100.0                  # [m] raster extent along map y
    resolution_m: 0.2                # [m/cell] raster resolution
    height_min_m: 0.3                # [m] obstacle height band above local ground, lower bound
    height_max_m: 2.5                # [m] obstacle height band above local ground, upper bound
    max_range_m: 50.0                # [m] line-of-sight range limit
    pedestrian_height_m: 1.0         # [m] pedestrian target height above ground (a child): VISIBLE where a beam passed below it
    vehicle_height_m: 1.2            # [m] vehicle target height above ground (a low car): the dynamic PVS' raster
    behind_obstacle_margin_m: 0.2    # [m] behind an obstacle return a beam counts only this far below the target's top
    through_obstacle_shadow_m: 5.0   # [m] a beam that passed under or through an obstacle is no evidence this far past it (0 = off)
    degenerate_min_points: 1000      # [points] fewer returns in range: degenerate scan, all OCCLUDED
    degenerate_min_azimuth_coverage: 0.5  # [-] returns in fewer azimuth bins than this fraction: degenerate
    min_occluder_area_m2: 0.08       # [m^2] smaller obstacle components are speckle (removed)
    closing_radius_cells: 1          # [cells] morphological closing radius joining footprint fragments (0 = off)

risk:
  # Simplified reachability quantification (paper IV). Values the paper does not fix carry the
  # choice made in risk/include/srq/risk/risk_options.hpp.
  t_pred_s: 3.0                # [s] prediction horizon T_pred (perception+planning latency plus a braking reaction; not fixed by the paper)
  vehicle_v_max_mps: 12.5      # [m/s] phantom vehicle v_max: 45 km/h = 1.5 x a 30 km/h urban limit (paper V: agents up to 1.5 x v_limit)
  pedestrian_v_max_mps: 1.6666666666666667  # [m/s] phantom pedestrian v_max: 6 km/h (paper V: pedestrians at 4-6 km/h)
  node_step_m: 0.5             # [m] centerline sampling step against the raster
  search_radius_m: 60.0        # [m] lanes passing within this distance of the ego are searched for nodes
  node_clearance_m: 0.5        # [m] nodes closer than this to an occupied cell are excluded (paper IV-A-1: no agent fits)
  static_max_heading_deg: 45.0 # [deg] a static node's lane must run the route's way within this angle (else it stays dynamic)
  static_min_hidden_length_m: 2.5 # [m] a static node needs this much hidden lane on its occluded side, room for a stopped car (else it stays dynamic)
  ego_max_accel_mps2: 2.0      # [m/s^2] ego max acceleration for FRS(x_ego, T_pred) along the route (static nodes, paper IV-A-2)
  corridor_margin_m: 0.0       # [m] added to half the route lane width: the corridor a phantom must enter to conflict
  lateral_confidence: 0.9      # [-] share of w(d) inside the lane: sigma = (w/2) / Z(0.95) (paper IV-D: 90 %)
  lateral_cutoff_sigma: 3.0    # [sigma] w(d) is evaluated out to this many sigmas (99.7 % of the mass)
  filter_time_s: 5.0           # [s] drop PVS / pedestrians whose conflict lies beyond this time at the ego speed (paper IV-D filter)
  filter_min_distance_m: 25.0  # [m] lower bound of that filter distance (a stopped ego still sees nearby risk)
  pedestrians_enabled: true    # [bool] assess phantom pedestrians (paper IV-B-3)
  pedestrian_geodesic_reach: true   # [bool] true: a phantom pedestrian must walk to the route around OCCUPIED cells within v_ped T_pred; false: straight approach lines, walls or not, as the paper draws them (true)
  pedestrian_footprint_m: 0.25     # [m] a phantom pedestrian needs an all-OCCLUDED block of ceil(this / resolution) cells square; 0.25 m: a small child (0: off)
  route_step_m: 0.5            # [m] step of the route risk profile and of the pedestrian approach lines
  pedestrian_transect_spacing_m: 0.5  # [m] each pedestrian approach line averages transects at most this far apart across its route step; >= route_step_m: one per line (the paper), 0.1: the risk integral independent of the step at 2.1x the risk-stage time
  particle_count: 40000        # [-] particle baseline: N_k (paper V-D: N_k <= 4e4)
  particle_seed: 1             # [-] particle baseline: random seed (deterministic results)
  memory:
    # Occlusion memory across frames (docs/occlusion_memory.md): space seen empty stays free of
    # phantoms until one could have reached it. Off: every frame memoryless (the paper's method).
    enabled: false             # [bool] track phantom space across frames
    max_gap_s: 0.5             # [s] a larger stamp gap restarts the memory (five lost frames at 10 Hz)
    max_ego_speed_mps: 30.0    # [m/s] pose-jump rule: a move above this * dt + tolerance restarts it
    pose_jump_tolerance_m: 1.0 # [m] pose-jump rule slack (localisation noise)
    pedestrian_margin_m: 5.0   # [m] margin of the tracked pedestrian region around the route and the PPZ

planning:
  # Driving strategy (paper IV-E). Values the paper does not fix carry the choice documented in
  # planning/include/srq/planning/{speed_limits,speed_optimizer}.hpp.
  speed_limits:
    cluster_gap_m: 2.0             # [m] risk points farther apart than this along s start a new cluster (paper IV-E clustering; tuning)
    min_point_risk: 1.0e-9         # [risk] a route point has occlusion risk when its risk exceeds this (float noise filter)
    placement: cluster             # where a cluster limit holds: cluster (lead-in before p_c to the cluster's last point) or p_c (lead-in to p_c, the paper)
    # Paper eq. speed limit per class; r_c = sum r ds, vehicles [m^3/s], pedestrians [m^4/s]
    # (docs/risk_units.md). Vehicles: chosen on the closed-loop threshold sweep (eval/README.md
    # "Threshold sweep"), the fastest of its 24 points without a collision in 50 runs of each
    # scenario; pedestrians: chosen later with the geodesic reach (eval/README.md "One
    # pedestrian model for both sensing modes"). eval/config/eval.yaml uses the same.
    vehicle:
      c_th_min: 50.0               # [m^3/s] no occlusion limit below this cluster risk r_c (tuning)
      c_th_max: 1000.0             # [m^3/s] the limit is v_occ_min above this r_c (cross-road clusters reach 1e3-5e4)
      v_occ_max_mps: 8.33          # [m/s] v_occ_max, the limit at r_c = c_th_min (30 km/h; tuning)
      v_occ_min_mps: 2.0           # [m/s] v_occ_min, the limit for r_c >= c_th_max; > 0 avoids freezing (7.2 km/h; paper IV-E)
    pedestrian:
      c_th_min: 1.0                # [m^4/s] no occlusion limit below this cluster risk r_c (tuning)
      c_th_max: 20.0               # [m^4/s] the limit is v_occ_min above this r_c (geodesic reach: clusters at a gap between parked cars ~5-8)
      v_occ_max_mps: 8.33          # [m/s] the limit at r_c = c_th_min (30 km/h)
      v_occ_min_mps: 2.0           # [m/s] the limit for r_c >= c_th_max (7.2 km/h)
    cluster_lead_time_s: 1.0       # [s] a cluster limit is in force from lead_time * v_c + lead_min before p_c (ego at or under it on arrival)
    cluster_lead_min_m: 2.0        # [m] constant part of that lead distance
    stop_decel_mps2: 2.0           # [m/s^2] comfortable deceleration of the stop-point limit sqrt(2 a (s_stop - margin - s))
    stop_margin_m: 2.0             # [m] standoff of the ego's route position before the static phantom vehicle's stop point
    a_lat_max_mps2: 2.0            # [m/s^2] lateral acceleration of the curvature limit sqrt(a_lat / kappa) (paper IV-E Planning; comfort)
    default_road_limit_mps: 13.89  # [m/s] road limit without a route (50 km/h)
    sample_step_m: 0.5             # [m] sampling step of the combined limit (limits.csv, DDS speed limits)
    extend_beyond_m: 150.0         # [m] without a route: sampled length beyond the last risk point / stop point
  optimizer:
    dt_s: 0.1                      # [s] knot spacing of the piecewise-jerk profile (Apollo PJSO)
    horizon_s: 8.0                 # [s] planning horizon (80 intervals at 0.1 s)
    w_accel: 2.5                   # [1/(m/s^2)^2] acceleration weight; >= 2 sqrt(w_ref_speed w_jerk) gives an overshoot-free approach to v_ref
    w_jerk: 1.0                    # [1/(m/s^3)^2] jerk weight
    w_ref_speed: 1.0               # [1/(m/s)^2] weight of the deviation from min(v_ref, limit)
    a_min_mps2: -4.5               # [m/s^2] deceleration bound (Apollo longitudinal acceleration lower bound)
    a_max_mps2: 2.0                # [m/s^2] acceleration bound (comfortable; Apollo max_acceleration)
    j_min_mps3: -4.0               # [m/s^3] jerk lower bound (Apollo longitudinal jerk lower bound)
    j_max_mps3: 2.0                # [m/s^3] jerk upper bound (Apollo longitudinal jerk upper bound)
    v_ref_mps: 13.89               # [m/s] default reference (cruise) speed, 50 km/h (srq plan --v-ref overrides)
    limit_decel_mps2: 2.0          # [m/s^2] the plan stays under the braking envelope of v_limit at this deceleration (comfort; |a_min| if the start is above it)
    limit_tolerance_mps: 0.05      # [m/s] accepted v_k - v_limit(s_k) at any knot
    max_outer_iterations: 40       # [-] Ceres subproblem solves (active set and s-dependent limits updated between them)
    plain_outer_iterations: 10     # [-] solves during which active jerk bounds may be released (afterwards only added: terminates)
    max_solver_iterations: 5       # [-] Ceres iterations per (linear) subproblem
    kinematic_weight: 1.0e5        # [-] scale of the piecewise-jerk kinematic equality residuals (verified afterwards)
    constraint_weight: 1.0e3       # [-] scale of the residuals holding active jerk bounds
    state_constraint_weight: 30.0  # [-] scale of the regularised penalty of the speed limit, v >= 0 and acceleration bounds
    bound_margin: 0.02             # [m/s, m/s^2] inner tightening of the speed limit and acceleration bounds (absorbs the penalty slack)
    kinematic_tolerance: 0.01      # [m, m/s, m/s^2] accepted difference between the solver's states and the exact integration of its jerks

registration:
  # A frame whose ego, route, lane map and cloud do not describe the same place (wrong map
  # projection origin, poses in another frame, wrong route) is `misregistered`: it is not assessed
  # and its speed limit is a stop (0 m/s along the route), never the road speed
  # (risk/include/srq/risk/registration.hpp).
  lateral_tolerance_m: 2.0           # [m] allowed distance from the route beyond half the lane width (a lane change stays within it)
  max_heading_error_rad: 1.5707963267948966  # [rad] largest ego heading difference to the route (90 deg: more is against it)
  max_start_ahead_m: 5.0             # [m] the route may start at most this far ahead of the ego
  max_start_behind_m: 500.0          # [m] ... and at most this far behind it (one route for a whole recording)
  max_past_end_m: 5.0                # [m] the ego may be at most this far past the route's end
  overlap_radius_m: 30.0             # [m] lane centerline samples within this distance of the ego are tested against the raster
  overlap_step_m: 1.0                # [m] step of those samples
  min_observed_lane_fraction: 0.05   # [-] least share of them in observed (visible or occupied) cells: the cloud covers the lanes

methods:
  # Occlusion thresholds of the speed-limit law per risk method (paper IV-E eq. speed limit). Each
  # method's route risk has its own unit: `srq` uses planning.speed_limits above; the baselines
  # (srq risk/process --method) use these in place of its vehicle: and pedestrian: laws.
  particles:                         # particle risk estimates SRQ's g(s) on the same samples: the SRQ scale
    vehicle: {c_th_min: 50.0, c_th_max: 1000.0, v_occ_max_mps: 8.33, v_occ_min_mps: 2.0}
    pedestrian: {c_th_min: 1.0, c_th_max: 20.0, v_occ_max_mps: 8.33, v_occ_min_mps: 2.0}
  set-based:                         # risk 0/1 per route sample: r_c is the route length [m] of an occluded reachable set
    # c_th_min 0: every cluster limits (over-approximating form of the law), at v_occ_min =
    # v_occ_max = SRQ's floor (7.2 km/h), so the baseline is never faster than SRQ.
    vehicle: {c_th_min: 0.0, c_th_max: 0.5, v_occ_max_mps: 2.0, v_occ_min_mps: 2.0}
    pedestrian: {c_th_min: 0.0, c_th_max: 0.5, v_occ_max_mps: 2.0, v_occ_min_mps: 2.0}
