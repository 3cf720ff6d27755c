// Reader of the `planning:` section of srq.yaml (speed limits and the PJSO speed optimiser).
#include "srq/services/config_planning.hpp"

#include <string>

namespace srq::config {
namespace {

void readLaw(Section& sec, planning::OcclusionLaw& law) {
  SRQ_SECTION_GET(sec, law, c_th_min, c_th_max, v_occ_max_mps, v_occ_min_mps);
  sec.finishValid(law);
}

void readSpeedLimitOptions(Section& sec, planning::SpeedLimitOptions& o) {
  sec.get("cluster_gap_m", o.cluster_gap_m);
  sec.get("min_point_risk", o.min_point_risk);
  readOcclusionLaws(sec, o.vehicle, o.pedestrian);
  if (sec.has("placement")) {
    const auto name = sec.require<std::string>("placement");
    const auto p = planning::parseLimitPlacement(name);
    if (!p) {
      sec.fail("placement", "'" + name + "' is not one of cluster, p_c");
    }
    o.placement = *p;
  }
  SRQ_SECTION_GET(sec, o, cluster_lead_time_s, cluster_lead_min_m, stop_decel_mps2, stop_margin_m,
                  a_lat_max_mps2, default_road_limit_mps, sample_step_m, extend_beyond_m);
  sec.finishValid(o);
}

void readPlannerOptions(Section& sec, planning::PlannerOptions& o) {
  SRQ_SECTION_GET(sec, o, dt_s, horizon_s, w_accel, w_jerk, w_ref_speed, a_min_mps2, a_max_mps2,
                  j_min_mps3, j_max_mps3, v_ref_mps, limit_decel_mps2, limit_tolerance_mps,
                  max_outer_iterations, plain_outer_iterations, max_solver_iterations,
                  kinematic_weight, constraint_weight, state_constraint_weight, bound_margin,
                  kinematic_tolerance);
  sec.finishValid(o);
}

}  // namespace

void readOcclusionLaws(Section& sec, planning::OcclusionLaw& vehicle,
                       planning::OcclusionLaw& pedestrian) {
  for (const char* key : {"c_th_min", "c_th_max", "v_occ_max_mps", "v_occ_min_mps"}) {
    if (sec.has(key)) {
      sec.fail(key, std::string("was replaced by vehicle.") + key + " and pedestrian." + key +
                        " (cluster risk is now r_c = sum r ds: a former c_th value times the "
                        "0.5 m route step gives the same limits; see docs/risk_units.md)");
    }
  }
  Section v = sec.child("vehicle");
  readLaw(v, vehicle);
  Section p = sec.child("pedestrian");
  readLaw(p, pedestrian);
}

void readPlanningOptions(Section& planning, planning::SpeedLimitOptions& limits,
                         planning::PlannerOptions& planner) {
  Section limits_sec = planning.child("speed_limits");
  readSpeedLimitOptions(limits_sec, limits);
  Section planner_sec = planning.child("optimizer");
  readPlannerOptions(planner_sec, planner);
  planning.finish();
}

}  // namespace srq::config
