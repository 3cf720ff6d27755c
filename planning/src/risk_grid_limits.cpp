#include "srq/planning/risk_grid_limits.hpp"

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

}  // namespace srq::planning
