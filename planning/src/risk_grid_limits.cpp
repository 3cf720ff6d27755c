#include "srq/planning/risk_grid_limits.hpp"

#include <algorithm>

namespace srq::planning {

RiskGridLimits limitsFromRiskGrid(const risk::RiskGridLayers& grid, const Route& route,
                                  std::optional<double> stop_s_m,
                                  const risk::RouteSamplingOptions& sampling,
                                  const SpeedLimitOptions& options) {
  risk::validateRiskGrid(grid);
  RiskGridLimits out;
  out.profile = risk::sampleRouteRisk(grid, route.path(), sampling);
  // Same call as the frame pipeline's on its assessed profile: one clustering and law.
  out.limits = computeSpeedLimits(out.profile.s_m, out.profile.vehicle_risk,
                                  out.profile.pedestrian_risk, stop_s_m, &route, options);
  return out;
}

SpeedLimitProfile conservativeLimits(const Route& route, double ego_s_m,
                                     const SpeedLimitOptions& options) {
  SpeedLimitProfile p = computeSpeedLimits({0.0}, {0.0}, {}, std::nullopt, &route, options);
  RiskCluster c;
  c.risk_class = RiskClass::kVehicle;
  // Beyond the route's ends too (the sampled limits hold their end values there, and a plan
  // from near the end reaches past it).
  c.s_begin_m = std::min(0.0, ego_s_m) - options.extend_beyond_m;
  c.s_end_m = std::max(route.length_m(), ego_s_m) + options.extend_beyond_m;
  c.weighted_s_m = c.s_begin_m;
  // The risk at which the law reaches v_occ_min (finite: the limits message carries it).
  c.total_risk = std::max(options.vehicle.c_th_max, options.pedestrian.c_th_max);
  c.v_limit_mps = std::min(options.vehicle.v_occ_min_mps, options.pedestrian.v_occ_min_mps);
  c.apply_begin_m = c.s_begin_m;
  c.apply_end_m = c.s_end_m;
  p.clusters = {c};
  for (double& v : p.v_limit_mps) {
    v = std::min(v, c.v_limit_mps);
  }
  return p;
}

}  // namespace srq::planning
