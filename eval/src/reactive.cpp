#include "srq/eval/reactive.hpp"

#include <algorithm>
#include <limits>

namespace srq::eval {

double brakingDistance(EgoKinematics x, const EgoLimits& limits, double dt_s) {
  const double s0 = x.s_m;
  for (int i = 0; i < 2000 && x.v_mps > 0.0; ++i) {
    x = stepEgo(x, -limits.emergency_decel_mps2, limits.emergency_jerk_mps3,
                limits.emergency_decel_mps2, limits.max_accel_mps2, dt_s);
  }
  return x.s_m - s0;
}

double timeAtFullThrottle(EgoKinematics x, double s_target_m, const EgoLimits& limits, double dt_s,
                          double horizon_s) {
  double t = 0.0;
  while (x.s_m < s_target_m) {
    if (t > horizon_s) {
      return std::numeric_limits<double>::infinity();
    }
    x = stepEgo(x, limits.max_accel_mps2, limits.emergency_jerk_mps3, limits.emergency_decel_mps2,
                limits.max_accel_mps2, dt_s);
    t += dt_s;
  }
  return t;
}

Reaction reactiveCommand(const ConflictZone& zone, double agent_u_m, double agent_v_mps,
                         const EgoKinematics& ego, const ReactiveOptions& options,
                         const EgoLimits& limits, double dt_s) {
  Reaction out;
  if (agent_u_m > zone.u_out_m || ego.s_m > zone.s_out_m) {
    return out;  // the agent has passed, or the ego has
  }
  const double t_agent_in = std::max(0.0, zone.u_in_m - agent_u_m) / std::max(agent_v_mps, 1e-3);
  const double t_ego_out = (zone.s_out_m - ego.s_m) / std::max(ego.v_mps, 0.1);
  if (t_ego_out + options.time_margin_s < t_agent_in) {
    return out;  // the ego clears the zone first at its speed
  }
  out.active = true;
  const double to_zone = zone.s_in_m - ego.s_m;
  if (ego.v_mps <= 0.0 && to_zone > 0.0) {
    out.a_mps2 = 0.0;  // hold before the zone
    return out;
  }
  if (to_zone > 0.0 && brakingDistance(ego, limits, dt_s) <= to_zone) {
    const double d = to_zone - options.stop_margin_m;
    out.a_mps2 = d <= 0.05
                     ? -limits.emergency_decel_mps2
                     : -std::min(ego.v_mps * ego.v_mps / (2.0 * d), limits.emergency_decel_mps2);
    return out;
  }
  // Too close to stop before the zone (or already in it).
  if (timeAtFullThrottle(ego, zone.s_out_m, limits, dt_s, t_agent_in) < t_agent_in) {
    out.go = true;
    out.a_mps2 = limits.max_accel_mps2;
    return out;
  }
  out.a_mps2 = ego.v_mps <= 0.0 ? 0.0 : -limits.emergency_decel_mps2;
  return out;
}

}  // namespace srq::eval
