#include "srq/services/config_risk.hpp"

#include <string>

namespace srq::config {

void readRiskOptions(Section& sec, risk::RiskOptions& out) {
  SRQ_SECTION_GET(sec, out, t_pred_s, vehicle_v_max_mps, pedestrian_v_max_mps, node_step_m,
                  search_radius_m, node_clearance_m, static_max_heading_deg,
                  static_min_hidden_length_m, ego_max_accel_mps2, corridor_margin_m,
                  lateral_confidence, lateral_cutoff_sigma, filter_time_s, filter_min_distance_m,
                  pedestrians_enabled, pedestrian_geodesic_reach, pedestrian_footprint_m,
                  route_step_m, pedestrian_transect_spacing_m, particle_count, particle_seed);
  {
    // risk.memory: the occlusion memory across frames (docs/occlusion_memory.md).
    Section mem = sec.child("memory");
    SRQ_SECTION_GET(mem, out.memory, enabled, max_gap_s, max_ego_speed_mps, pose_jump_tolerance_m,
                    pedestrian_margin_m);
    mem.finishValid(out.memory);
  }
  sec.finishValid(out);
}

void readRegistrationOptions(Section& sec, risk::RegistrationOptions& out) {
  SRQ_SECTION_GET(sec, out, lateral_tolerance_m, max_heading_error_rad, max_start_ahead_m,
                  max_start_behind_m, max_past_end_m, overlap_radius_m, overlap_step_m,
                  min_observed_lane_fraction);
  sec.finishValid(out);
}

}  // namespace srq::config
