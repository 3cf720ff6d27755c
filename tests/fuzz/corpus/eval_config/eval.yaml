# srq-eval configuration. Every key: # [unit] meaning. Unknown keys are an error.
# risk: / planning: / mapping: have the schema of services/config/srq.yaml; methods.<name> can
# override risk: and planning: for one method.

sim:
  step_s: 0.02                # [s] physics step
  replan_period_s: 0.1        # [s] sensing + risk + planning period (10 Hz)
  min_timing_speed_mps: 1.0   # [m/s] ego speed floor when timing an agent's release

ego:
  max_accel_mps2: 2.5         # [m/s^2] largest forward acceleration of the vehicle
  emergency_decel_mps2: 8.0   # [m/s^2] full braking (~0.8 g, dry asphalt)
  tracking_jerk_mps3: 6.0     # [m/s^3] jerk bound while following the plan
  emergency_jerk_mps3: 30.0   # [m/s^3] brake build-up rate in a reactive stop
  speed_gain_per_s: 1.0       # [1/s] feedback gain on the plan's speed

reactive:
  delay_s: 0.5                # [s] perception + actuation delay after first detection (one 0.1 s frame + ~0.2 s track confirmation + ~0.2 s brake actuation)
  time_margin_s: 1.0          # [s] the ego goes first only if it clears the zone this early
  stop_margin_m: 1.0          # [m] stop this far before the conflict zone

sensing:
  grid_size_m: 100.0          # [m] side of the square raster around the ego
  resolution_m: 0.4           # [m/cell] raster resolution
  range_m: 50.0               # [m] sensor range (visibility and detection)
  min_block_height_m: 0.5     # [m] shapes lower than this do not occlude (fast mode)
  lidar:
    channels: 32              # [-] vertical beams
    min_elevation_deg: -25.0  # [deg] lowest beam
    max_elevation_deg: 10.0   # [deg] highest beam
    azimuth_step_deg: 0.4     # [deg] horizontal resolution
    max_range_m: 60.0         # [m] returns beyond are dropped
    min_hits_to_detect: 2     # [-] returns on an agent that count as a detection

mapping:
  octomap:
    resolution_m: 0.4         # [m] OcTree leaf (0.4 m: ~6x cheaper than 0.2 m, raster is 0.4 m)

risk: {}

planning:
  optimizer:
    dt_s: 0.2                 # [s] PJSO knot spacing (0.2 s: 40 intervals over 8 s, 3x cheaper than 0.1 s; re-planned every 0.1 s anyway)

methods:
  proposed: {}                # the shipped calibration (services/config/srq.yaml): vehicle 50 / 1000 m^3/s (the
                              # threshold sweep), pedestrian 1 / 20 m^4/s with the geodesic reach, 8.33 / 2 m/s (eval/README.md)
  baseline1: {}               # no risk: road + curvature limits only
  # The particle filter's risk has the SRQ scale (its g_hat estimates the measure of (x, v)
  # reaching s, SRQ's g, on the beliefs' surviving part), so it takes the proposed method's
  # thresholds: both blocks are empty and inherit the shared planning: section, the shipped
  # calibration.
  baseline2: {}
  baseline3:
    # Set-based risk is 0/1 per route sample, so any occluded reachable set gives a cluster with
    # r_c >= 1. Paper IV-E: c_th_min = 0 and v_occ_min = v_occ_max makes the speed-limit law an
    # over-approximating one; v_occ = 0.5 m/s (creeping) instead of 0 so that it can still inch
    # forward to see more, as the fail-safe planners of Koschi & Althoff do.
    # T_pred 5 s: the set-based prediction covers the fail-safe horizon (the time to get through
    # an intersection from the stop line), not SRQ's 3 s; 5 s x 12.5 m/s = 62.5 m is more than the
    # 50 m sensor range, so a cross road whose far end is out of range stays reachable: the
    # over-approximation of unknown space that makes such planners freeze (paper V-C).
    risk:
      t_pred_s: 5.0           # [s] reachable-set horizon
    planning:
      speed_limits:
        # every cluster limits (c_th_min 0; r_c in metres of route), at the creep speed 0.5 m/s
        vehicle: {c_th_min: 0.0, c_th_max: 0.5, v_occ_max_mps: 0.5, v_occ_min_mps: 0.5}
        pedestrian: {c_th_min: 0.0, c_th_max: 0.5, v_occ_max_mps: 0.5, v_occ_min_mps: 0.5}
