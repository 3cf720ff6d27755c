#pragma once
// One call from frame inputs to the risk result (paper IV-A..IV-D), for every method.

#include "srq/base/grid.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/nodes.hpp"
#include "srq/risk/phantom_zones.hpp"
#include "srq/risk/risk_map.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/risk_scene.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk {

/// Runs the risk stage without painting: SRQ = findNodes -> inferPhantomZones ->
/// computeRouteProfile; or one of the baselines (particles.hpp, set_based.hpp). `grid` and
/// `pedestrian_grid` as for RiskScene (nullptr: one raster for both).
/// @throws InvalidArgument if options are invalid (message names the field).
RiskResult assessRisk(const LaneMap& map, const Route& route, const VisibilityGrid& grid,
                      const EgoState& ego, const RiskOptions& options,
                      RiskMethod method = RiskMethod::kSrq,
                      const VisibilityGrid* pedestrian_grid = nullptr);

/// The same on a prepared scene (lets callers time the stages separately).
RiskResult assessRisk(const RiskScene& scene, RiskMethod method = RiskMethod::kSrq);

}  // namespace srq::risk
