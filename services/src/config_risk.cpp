#include "srq/services/config_risk.hpp"

#include <string>

namespace srq::config {

void readRiskOptions(Section& sec, risk::RiskOptions& out) {
  sec.get("t_pred_s", out.t_pred_s);
  sec.get("vehicle_v_max_mps", out.vehicle_v_max_mps);
  sec.get("pedestrian_v_max_mps", out.pedestrian_v_max_mps);
  sec.get("node_step_m", out.node_step_m);
  sec.get("search_radius_m", out.search_radius_m);
  sec.get("node_clearance_m", out.node_clearance_m);
  sec.get("static_max_heading_deg", out.static_max_heading_deg);
  sec.get("static_min_hidden_length_m", out.static_min_hidden_length_m);
  sec.get("ego_max_accel_mps2", out.ego_max_accel_mps2);
  sec.get("corridor_margin_m", out.corridor_margin_m);
  sec.get("lateral_confidence", out.lateral_confidence);
  sec.get("lateral_cutoff_sigma", out.lateral_cutoff_sigma);
  sec.get("filter_time_s", out.filter_time_s);
  sec.get("filter_min_distance_m", out.filter_min_distance_m);
  sec.get("pedestrians_enabled", out.pedestrians_enabled);
  sec.get("pedestrian_geodesic_reach", out.pedestrian_geodesic_reach);
  sec.get("route_step_m", out.route_step_m);
  sec.get("particle_count", out.particle_count);
  sec.get("particle_seed", out.particle_seed);
  {
    // risk.memory: the occlusion memory across frames (docs/occlusion_memory.md).
    Section mem = sec.child("memory");
    mem.get("enabled", out.memory.enabled);
    mem.get("max_gap_s", out.memory.max_gap_s);
    mem.get("max_ego_speed_mps", out.memory.max_ego_speed_mps);
    mem.get("pose_jump_tolerance_m", out.memory.pose_jump_tolerance_m);
    mem.get("pedestrian_margin_m", out.memory.pedestrian_margin_m);
    mem.finishValid(out.memory);
  }
  sec.finishValid(out);
}

void readRegistrationOptions(Section& sec, risk::RegistrationOptions& out) {
  sec.get("lateral_tolerance_m", out.lateral_tolerance_m);
  sec.get("max_heading_error_rad", out.max_heading_error_rad);
  sec.get("max_start_ahead_m", out.max_start_ahead_m);
  sec.get("max_start_behind_m", out.max_start_behind_m);
  sec.get("max_past_end_m", out.max_past_end_m);
  sec.get("overlap_radius_m", out.overlap_radius_m);
  sec.get("overlap_step_m", out.overlap_step_m);
  sec.get("min_observed_lane_fraction", out.min_observed_lane_fraction);
  sec.finishValid(out);
}

}  // namespace srq::config
