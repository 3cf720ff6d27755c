#include "srq/planning/risk_grid_limits.hpp"

#include <algorithm>

#include "srq/base/errors.hpp"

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

std::optional<FieldError> RiskMapChainOptions::Validate() const {
  if (auto e = nestedError("sampling", sampling.Validate())) {
    return e;
  }
  if (auto e = nestedError("limits", limits.Validate())) {
    return e;
  }
  return nestedError("planner", planner.Validate());
}

const char* toString(LimitsBasis basis) {
  switch (basis) {
    case LimitsBasis::kRiskMap:
      return "risk map";
    case LimitsBasis::kConservative:
      return "conservative";
    case LimitsBasis::kStop:
      return "stop";
  }
  return "?";
}

namespace {

/// The map sampled along the route; where the corridor leaves it, the producer's own profile.
/// @throws ValidationError (an InputError) if the map is malformed or, without `beyond_map`,
///         does not cover the route.
risk::RouteRiskProfile sampleMap(const RiskMapFrame& frame, const Route& route,
                                 const risk::RouteSamplingOptions& sampling,
                                 std::size_t* samples_beyond_map) {
  risk::validateRiskGrid(*frame.grid);
  if (frame.beyond_map == nullptr) {
    return risk::sampleRouteRisk(*frame.grid, route.path(), sampling);
  }
  std::vector<bool> covered;
  risk::RouteRiskProfile p = risk::sampleRouteRisk(*frame.grid, route.path(), sampling, &covered);
  const risk::RouteRiskProfile& b = *frame.beyond_map;
  if (b.s_m.size() != p.s_m.size() || b.vehicle_risk.size() != p.s_m.size() ||
      b.pedestrian_risk.size() != p.s_m.size()) {
    throw InvalidArgument("riskMapLimits: beyond_map has " + std::to_string(b.s_m.size()) +
                          " samples, the sampling gives " + std::to_string(p.s_m.size()) +
                          " (its step_m must be the producer's route step)");
  }
  for (std::size_t k = 0; k < covered.size(); ++k) {
    if (!covered[k]) {
      p.vehicle_risk[k] = b.vehicle_risk[k];
      p.pedestrian_risk[k] = b.pedestrian_risk[k];
      p.risk[k] = p.vehicle_risk[k] + p.pedestrian_risk[k];
      ++*samples_beyond_map;
    }
  }
  return p;
}

}  // namespace

RiskMapLimits riskMapLimits(const RiskMapFrame& frame, const Route& route,
                            const RiskMapChainOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("riskMapLimits: " + why);
  }
  const SpeedLimitOptions& lo = options.limits;
  const double ego_s = frame.ego.s_m;
  RiskMapLimits out;
  if (!frame.assessed) {
    // The producer says its risk is wrong (misregistered): stop, whatever the map shows.
    out.basis = LimitsBasis::kStop;
    out.limits = stopLimits(std::min(0.0, ego_s), std::max(route.length_m(), ego_s), lo);
    return out;
  }
  if (frame.grid != nullptr) {
    try {
      out.profile = sampleMap(frame, route, options.sampling, &out.samples_beyond_map);
      std::optional<double> stop_s;
      if (frame.stop_m) {
        stop_s = route.path().project(*frame.stop_m).s_m;
      }
      // Per-class clusters and laws, the stop point, curvature and lane limits (paper IV-E).
      out.limits = computeSpeedLimits(out.profile.s_m, out.profile.vehicle_risk,
                                      out.profile.pedestrian_risk, stop_s, &route, lo);
      out.basis = LimitsBasis::kRiskMap;
      return out;
    } catch (const InputError& e) {
      out.rejection = e.what();
      out.profile = {};
      out.samples_beyond_map = 0;
    }
  }
  // Unknown risk is not free: the conservative limit, not the road speed.
  out.basis = LimitsBasis::kConservative;
  out.limits = conservativeLimits(route, ego_s, lo);
  return out;
}

SpeedProfile planFromLimits(const SpeedLimitProfile& limits, const EgoOnRoute& ego,
                            const PlannerOptions& options) {
  // Piecewise-jerk speed profile, limits as hard constraints (paper IV-E), from the measured
  // state brought inside the planner's bounds, towards the configured cruise speed.
  return planSpeedProfile(limits,
                          startFromMeasured(ego.s_m, ego.speed_mps, ego.accel_mps2, options),
                          options.v_ref_mps, options);
}

RiskMapPlan planRiskMapFrame(const RiskMapFrame& frame, const Route& route,
                             const RiskMapChainOptions& options) {
  RiskMapPlan out;
  out.limits = riskMapLimits(frame, route, options);
  out.profile = planFromLimits(out.limits.limits, frame.ego, options.planner);
  return out;
}

}  // namespace srq::planning
