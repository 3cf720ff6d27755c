#pragma once
// The risk field of a RiskResult: evaluated at points, along the route, and painted into a raster.
//
// Definition (paper eq. r(s, d)). For a dynamic PVS the risk at a map point
// x is o(s) w(d), where (s, d) is x's Frenet position relative to the phantom's lane pieces
// (occluded stretch and reachable stretch over every successor branch); a point near several
// pieces of the same PVS takes the largest value (one phantom, so branches do not add up). For
// a pedestrian approach line the risk is sum over its occluded runs of (u_e - u_s) g(u) along the
// line, painted one route step wide. Contributions of different PVS and of the left and right
// pedestrian lines add up. The route profile is this field at the route path, so on the route
// a PVS appears around its conflict point(s) weighted by w(d) of the lateral offset between the
// route and the phantom's lane, and a pedestrian line at its target point.

#include "srq/base/grid.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk {

/// Risk of one dynamic PVS at a map point (max over its pieces).
double pvsRiskAt(const DynamicPvs& pvs, const LaneMap& map, const RiskOptions& options,
                 const Position2d& p_m);

/// Risk of the phantom vehicles of `result` at a map point (sum over its dynamic PVS).
double vehicleRiskAt(const RiskResult& result, const LaneMap& map, const RiskOptions& options,
                     const Position2d& p_m);

/// Fills result.route_profile from result.dynamic_pvs and result.ppz.
RouteRiskProfile computeRouteProfile(const RiskResult& result, const LaneMap& map,
                                     const Route& route, const RiskOptions& options);

/// Paints the RiskMap: a float raster of `geometry` holding the risk field at each cell (phantom
/// vehicles sampled along their pieces every half cell across +-lateral cutoff, pedestrians along
/// their lines). Cells outside every set are 0.
FloatGrid paintRiskMap(const RiskResult& result, const LaneMap& map, const Route& route,
                       const GridGeometry& geometry, const RiskOptions& options);

/// The RiskMap's two classes apart, as paintRiskMap paints them (units: docs/risk_units.md).
struct RiskLayers {
  FloatGrid vehicle;     ///< phantom vehicles' field r(s, d) [m^2/s]
  FloatGrid pedestrian;  ///< phantom pedestrian lines [m^3/s per metre of route]
};

/// paintRiskMap() per class: `vehicle` holds only the dynamic PVS, `pedestrian` only the
/// pedestrian lines (each capped at 1 for the set-based method). Their sum is the RiskMap up to
/// float rounding; a consumer that clusters per class (the planner service) needs them apart.
RiskLayers paintRiskLayers(const RiskResult& result, const LaneMap& map,
                           const GridGeometry& geometry, const RiskOptions& options);

}  // namespace srq::risk
