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

/// The limit of a frame whose risk map was rejected (stale, wrong frame, the route outside it,
/// bad values): its risk is unknown, and unknown is not free. The route's road and curvature
/// limits capped over the whole route by the lowest v_occ_min of the two laws, i.e. as if one
/// cluster at c_th_max covered it (one "occlusion" cluster of risk max c_th_max); no stop point
/// (none is known). Not the road speed, and not a stop either: a dropped map makes the ego crawl
/// until the next good one (a misregistered frame, which is known to be wrong, stops).
/// @param ego_s_m the ego's route s; the cluster covers [min(0, ego_s), max(length, ego_s)]
///        widened by options.extend_beyond_m at both ends
SpeedLimitProfile conservativeLimits(const Route& route, double ego_s_m,
                                     const SpeedLimitOptions& options);

}  // namespace srq::planning
