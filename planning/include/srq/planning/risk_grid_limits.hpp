#pragma once
// "Risk map -> limits": the route risk profile sampled from a georeferenced risk raster, clustered
// per class and combined with the stop point, curvature and lane limits (paper IV-E). The one
// function every consumer of a risk map plans from (the planner service on rt/occlusion_risk/grid,
// the offline check against the assessed profile), so there is no second copy of the chain.

#include <optional>

#include "srq/planning/speed_limits.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/route.hpp"
#include "srq/risk/route_sampling.hpp"

namespace srq::planning {

/// What limitsFromRiskGrid() gives: the sampled profile and the limits built from it.
struct RiskGridLimits {
  risk::RouteRiskProfile profile;  ///< sampled from the raster (risk::sampleRouteRisk)
  SpeedLimitProfile limits;        ///< computeSpeedLimits on the profile's two classes
};

/// Validates the raster (risk::validateRiskGrid), samples it along the route path
/// (risk::sampleRouteRisk) and builds the combined limit from the vehicle and pedestrian
/// profiles, the stop point and the route's curvature and lane limits (computeSpeedLimits).
/// @param stop_s_m the static phantom vehicle's stop point on the route, if there is one
/// @throws ValidationError if the raster is malformed or the route leaves it (naming the layer,
///         cell or route s); InvalidArgument on invalid options.
RiskGridLimits limitsFromRiskGrid(const risk::RiskGridLayers& grid, const Route& route,
                                  std::optional<double> stop_s_m,
                                  const risk::RouteSamplingOptions& sampling,
                                  const SpeedLimitOptions& options);

}  // namespace srq::planning
