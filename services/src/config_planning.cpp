// Reader of the `planning:` section of srq.yaml (speed limits and the PJSO speed optimiser).
#include "srq/services/config_planning.hpp"

#include <string>

namespace srq::config {
namespace {

void readLaw(Section& sec, planning::OcclusionLaw& law) {
  sec.get("c_th_min", law.c_th_min);
  sec.get("c_th_max", law.c_th_max);
  sec.get("v_occ_max_mps", law.v_occ_max_mps);
  sec.get("v_occ_min_mps", law.v_occ_min_mps);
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
  sec.get("cluster_lead_time_s", o.cluster_lead_time_s);
  sec.get("cluster_lead_min_m", o.cluster_lead_min_m);
  sec.get("stop_decel_mps2", o.stop_decel_mps2);
  sec.get("stop_margin_m", o.stop_margin_m);
  sec.get("a_lat_max_mps2", o.a_lat_max_mps2);
  sec.get("default_road_limit_mps", o.default_road_limit_mps);
  sec.get("sample_step_m", o.sample_step_m);
  sec.get("extend_beyond_m", o.extend_beyond_m);
  sec.finishValid(o);
}

void readPlannerOptions(Section& sec, planning::PlannerOptions& o) {
  sec.get("dt_s", o.dt_s);
  sec.get("horizon_s", o.horizon_s);
  sec.get("w_accel", o.w_accel);
  sec.get("w_jerk", o.w_jerk);
  sec.get("w_ref_speed", o.w_ref_speed);
  sec.get("a_min_mps2", o.a_min_mps2);
  sec.get("a_max_mps2", o.a_max_mps2);
  sec.get("j_min_mps3", o.j_min_mps3);
  sec.get("j_max_mps3", o.j_max_mps3);
  sec.get("v_ref_mps", o.v_ref_mps);
  sec.get("limit_decel_mps2", o.limit_decel_mps2);
  sec.get("limit_tolerance_mps", o.limit_tolerance_mps);
  sec.get("max_outer_iterations", o.max_outer_iterations);
  sec.get("plain_outer_iterations", o.plain_outer_iterations);
  sec.get("max_solver_iterations", o.max_solver_iterations);
  sec.get("kinematic_weight", o.kinematic_weight);
  sec.get("constraint_weight", o.constraint_weight);
  sec.get("state_constraint_weight", o.state_constraint_weight);
  sec.get("bound_margin", o.bound_margin);
  sec.get("kinematic_tolerance", o.kinematic_tolerance);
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
