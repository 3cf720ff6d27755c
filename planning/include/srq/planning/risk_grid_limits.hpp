#pragma once
// "Risk map -> limits -> plan": the route risk profile sampled from a georeferenced risk raster,
// clustered per class and combined with the stop point, curvature and lane limits (paper IV-E),
// then the Ceres plan from the measured ego state. planRiskMapFrame() is the one chain: the
// planner service runs it on its risk_map_topic (default rt/occlusion_risk/route_grid), the frame
// pipeline (`srq process`, the perception service's rt/speed_limits) on the raster it paints
// itself, and the closed-loop eval on its simulated frames, so the three agree for the same map
// (docs/route_sampling.md).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/base/types.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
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

/// Parameters of the chain "risk map -> limits -> plan" (planRiskMapFrame()).
struct RiskMapChainOptions : Validatable<RiskMapChainOptions> {
  /// How the map is read along the route. Its step_m must be the producer's risk.route_step_m
  /// (0.5 m) where a frame supplies `beyond_map`.
  risk::RouteSamplingOptions sampling;
  SpeedLimitOptions limits;  ///< clustering, per-class laws, stop point, curvature, road
  /// The Ceres plan; its v_ref_mps is the plan's reference speed (srq.yaml: 13.89 m/s).
  PlannerOptions planner;

  /// The first violated condition, its field nested ("sampling.step_m"); nullopt if valid.
  std::optional<FieldError> Validate() const;
};

/// The ego as the chain plans from it.
struct EgoOnRoute {
  double s_m = 0.0;         ///< [m] route s (Route::projectEgo)
  double speed_mps = 0.0;   ///< [m/s] measured; floored at 0 by startFromMeasured()
  double accel_mps2 = 0.0;  ///< [m/s^2] measured; clamped by startFromMeasured()
};

/// One frame's input to the chain: the map and what travels with it (docs/grid_map.md).
struct RiskMapFrame {
  /// The risk map. nullptr: no usable map (rejected, missing): the conservative limit.
  const risk::RiskGridLayers* grid = nullptr;
  /// The producer assessed the frame; false (misregistered): the stop limit, whatever the map.
  bool assessed = true;
  /// The static phantom vehicle's stop point as a map position (the map carries positions, not
  /// route s: a consumer projects it on its own route).
  std::optional<Position2d> stop_m;
  /// The producer's own route profile (same s layout as the sampling), read where the corridor
  /// leaves the map. The frame pipeline and the eval have it: their risk stage assessed beyond
  /// the raster's edge. nullptr (the planner service): a route the map does not cover rejects
  /// the map, because what the map does not show is unknown, not free.
  const risk::RouteRiskProfile* beyond_map = nullptr;
  EgoOnRoute ego;
};

/// Where a frame's limits came from.
enum class LimitsBasis {
  kRiskMap,       ///< sampled from the map (limitsFromRiskGrid's clustering and laws)
  kConservative,  ///< no usable map: conservativeLimits()
  kStop,          ///< the frame was not assessed: stopLimits() over the route
};
/// "risk map", "conservative", "stop".
const char* toString(LimitsBasis basis);

/// The limits step of the chain.
struct RiskMapLimits {
  LimitsBasis basis = LimitsBasis::kConservative;
  /// The profile the limits were clustered from (kRiskMap; empty otherwise).
  risk::RouteRiskProfile profile;
  /// Samples read from RiskMapFrame::beyond_map instead of the map.
  std::size_t samples_beyond_map = 0;
  SpeedLimitProfile limits;
  /// Why a given map was rejected (basis kConservative with a grid); empty otherwise.
  std::string rejection;
};

/// The chain's limits: the stop limit for a frame not assessed, else the map validated,
/// sampled along `route` (with `beyond_map` where the corridor leaves it), clustered and
/// combined with the stop point, curvature and lane limits; a map that fails validation or
/// does not cover the route (without `beyond_map`) gives the conservative limit and
/// `rejection`, as does no map. Never throws for bad map content.
/// @throws InvalidArgument on invalid options or a `beyond_map` of another length.
RiskMapLimits riskMapLimits(const RiskMapFrame& frame, const Route& route,
                            const RiskMapChainOptions& options);

/// The chain's plan: the Ceres profile under `limits` from startFromMeasured(ego) with the
/// configured reference speed options.v_ref_mps.
SpeedProfile planFromLimits(const SpeedLimitProfile& limits, const EgoOnRoute& ego,
                            const PlannerOptions& options);

/// What planRiskMapFrame() gives.
struct RiskMapPlan {
  RiskMapLimits limits;
  SpeedProfile profile;
};

/// riskMapLimits() then planFromLimits(): the whole chain for one frame.
RiskMapPlan planRiskMapFrame(const RiskMapFrame& frame, const Route& route,
                             const RiskMapChainOptions& options);

}  // namespace srq::planning
