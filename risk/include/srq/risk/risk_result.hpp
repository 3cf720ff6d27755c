#pragma once
// The result of one risk assessment: nodes, phantom zones, and the risk profile along the route.

#include <optional>
#include <vector>

#include "srq/risk/nodes.hpp"
#include "srq/risk/phantom_zones.hpp"
#include "srq/risk/risk_options.hpp"

namespace srq::risk {

/// Risk sampled along the route, one sample every RiskOptions::route_step_m from route s = 0 to
/// the route's end. risk = vehicle_risk + pedestrian_risk. Each sample is the risk field of
/// paper eq. r(s, d) evaluated at the route path point (see risk_map.hpp for the definition), so
/// it equals the RiskMap read at the route path.
struct RouteRiskProfile {
  std::vector<double> s_m;              ///< [m] route s of each sample
  std::vector<double> risk;             ///< total risk (SRQ: [m^2/s]; set-based: 0/1)
  std::vector<double> vehicle_risk;     ///< share of phantom vehicles
  std::vector<double> pedestrian_risk;  ///< share of phantom pedestrians
  std::size_t size() const { return s_m.size(); }
  /// Samples every `step_m` [m] from s = 0 along a route of `length_m` [m] (a sample within
  /// 1e-9 steps of the end counts), every risk 0: the one sampling computeRouteProfile() and
  /// sampleRouteRisk() fill, so that their profiles line up sample for sample.
  static RouteRiskProfile zeros(double length_m, double step_m);
  /// The number of samples zeros() lays out: floor(length_m / step_m + 1e-9) + 1.
  static std::size_t sampleCount(double length_m, double step_m);
};

/// Everything assessRisk() produces for one frame.
struct RiskResult {
  RiskMethod method = RiskMethod::kSrq;
  double ego_route_s_m = 0.0;           ///< [m] ego projected onto the route
  double ego_reach_m = 0.0;             ///< [m] length of FRS(x_ego, T_pred) along the route
  double filter_distance_m = 0.0;       ///< [m] filter distance ahead of the ego
  std::vector<IntersectingNode> nodes;  ///< SRQ and set-based; empty for particles
  std::size_t excluded_node_count = 0;  ///< nodes dropped by the clearance rule
  std::vector<DynamicPvs> dynamic_pvs;  ///< SRQ: dynamic PVS; baselines: occluded lane sets
  std::size_t filtered_pvs_count = 0;   ///< dynamic PVS dropped by the filter
  std::optional<StaticPvs> static_pvs;  ///< the stop point (SRQ and set-based)
  PedestrianZone ppz;
  RouteRiskProfile route_profile;
};

}  // namespace srq::risk
