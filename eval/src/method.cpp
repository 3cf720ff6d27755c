#include "srq/eval/method.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "srq/base/errors.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/risk_map.hpp"

namespace srq::eval {

std::string_view toString(Method method) {
  switch (method) {
    case Method::kProposed:
      return "proposed";
    case Method::kBaseline1:
      return "baseline1";
    case Method::kBaseline2:
      return "baseline2";
    case Method::kBaseline3:
      return "baseline3";
    case Method::kProposedMemory:
      return "proposed-memory";
  }
  return "?";
}

std::optional<Method> parseMethod(std::string_view text) {
  for (Method m : knownMethods()) {
    if (toString(m) == text) {
      return m;
    }
  }
  return std::nullopt;
}

std::vector<Method> allMethods() {
  return {Method::kProposed, Method::kBaseline1, Method::kBaseline2, Method::kBaseline3};
}

std::vector<Method> knownMethods() {
  std::vector<Method> m = allMethods();
  m.push_back(Method::kProposedMemory);
  return m;
}

bool hasFrameState(Method method) {
  return method == Method::kProposedMemory || method == Method::kBaseline2;
}

risk::EgoState riskEgoState(const Scenario& scenario, const FrameContext& ctx) {
  risk::EgoState ego;
  ego.position_m = ctx.ego_xy_m;
  ego.yaw_rad = ctx.ego_yaw_rad;
  ego.speed_mps = ctx.ego.v_mps;
  ego.accel_mps2 = ctx.ego.a_mps2;
  ego.length_m = scenario.ego.length_m;
  ego.width_m = scenario.ego.width_m;
  return ego;
}

FrameDebug planFrameDebug(Method method, const Scenario& sc, const MethodOptions& o,
                          const FrameContext& ctx, FrameState* state) {
  FrameDebug out;
  risk::OcclusionMemory* memory =
      state != nullptr && method == Method::kProposedMemory ? &state->memory : nullptr;
  risk::ParticleFilterState* particles =
      state != nullptr && method == Method::kBaseline2 ? &state->particles : nullptr;
  // The planner's ego: the simulator's route s (exact; the pipeline projects its pose) and the
  // measured v, a as the chain's plan step takes them (startFromMeasured, the configured v_ref).
  const planning::EgoOnRoute ego_on_route{ctx.ego.s_m, ctx.ego.v_mps, ctx.ego.a_mps2};
  // A stop line to serve is a stop point like the static phantom's: the limits hold the ego
  // centre stop_margin_m before a stop point, so the rule's centre position goes in that far on.
  const std::optional<double> rule_stop_s_m =
      ctx.stop_s_m ? std::optional<double>(*ctx.stop_s_m + o.limits.stop_margin_m) : std::nullopt;
  if (method == Method::kBaseline1) {
    // No risk producer: the road and curvature limits alone, planned by the same plan step.
    out.limits = planning::computeSpeedLimits({}, {}, {}, rule_stop_s_m, &sc.route, o.limits);
    out.rule_stop = rule_stop_s_m.has_value();
    out.profile = planning::planFromLimits(out.limits, ego_on_route, o.planner);
    return out;
  }
  const risk::EgoState ego = riskEgoState(sc, ctx);
  const risk::RiskMethod rm = method == Method::kProposed || method == Method::kProposedMemory
                                  ? risk::RiskMethod::kSrq
                              : method == Method::kBaseline2 ? risk::RiskMethod::kParticles
                                                             : risk::RiskMethod::kSetBased;
  const auto t0 = std::chrono::steady_clock::now();
  // Lidar sensing gives two rasters: vehicle stages on the vehicle one, pedestrian zones on
  // the pedestrian one (ctx.grid).
  const VisibilityGrid& veh = ctx.grid_vehicle != nullptr ? *ctx.grid_vehicle : *ctx.grid;
  risk::RiskResult rr;
  if (memory != nullptr && o.risk.memory.enabled) {
    // The occlusion memory as FramePipeline::trackOcclusion runs it, on the simulator's stamps.
    risk::OcclusionMemoryUpdate u = risk::updateOcclusionMemory(
        *memory, sc.lanes, sc.route, veh, *ctx.grid, ego, ctx.t_s, false, o.risk, o.risk.memory);
    *memory = std::move(u.memory);
    rr = risk::assessRisk(sc.lanes, sc.route, u.vehicle, ego, o.risk, rm, &u.pedestrian);
  } else if (particles != nullptr) {
    // Yu et al. 2019's filter: the particles carried from the previous frame of this run.
    const risk::RiskScene scene(sc.lanes, sc.route, veh, ego, o.risk,
                                ctx.grid_vehicle != nullptr ? ctx.grid : nullptr);
    risk::ParticleFilterUpdate u = risk::updateParticleFilter(*particles, scene, ctx.t_s);
    *particles = std::move(u.state);
    rr = std::move(u.result);
  } else {
    rr = ctx.grid_vehicle != nullptr
             ? risk::assessRisk(sc.lanes, sc.route, veh, ego, o.risk, rm, ctx.grid)
             : risk::assessRisk(sc.lanes, sc.route, veh, ego, o.risk, rm);
  }
  out.risk_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // Risk map -> limits -> plan: the chain the frame pipeline and the planner service run
  // (planning::riskMapLimits / planFromLimits), on the class layers painted on the frame's
  // raster, with the assessed profile where the route's corridor leaves the raster.
  risk::RiskLayers painted = risk::paintRiskLayers(rr, sc.lanes, ctx.grid->geometry, o.risk);
  risk::RiskGridLayers grid;
  grid.geometry = ctx.grid->geometry;
  grid.vehicle_risk = std::move(painted.vehicle.values);
  grid.pedestrian_risk = std::move(painted.pedestrian.values);
  planning::RiskMapFrame frame;
  frame.grid = &grid;
  std::optional<double> stop_s_m = rule_stop_s_m;
  if (rr.static_pvs && (!stop_s_m || rr.static_pvs->stop_route_s_m < *stop_s_m)) {
    stop_s_m = rr.static_pvs->stop_route_s_m;
  }
  if (stop_s_m) {
    frame.stop_m = sc.route.path().pointAt(*stop_s_m);
  }
  out.rule_stop = rule_stop_s_m && stop_s_m == rule_stop_s_m;
  frame.beyond_map = &rr.route_profile;
  frame.ego = ego_on_route;
  planning::RiskMapChainOptions chain;
  chain.sampling.step_m = o.risk.route_step_m;
  chain.limits = o.limits;
  chain.planner = o.planner;
  planning::RiskMapPlan plan = planning::planRiskMapFrame(frame, sc.route, chain);
  out.risk_s_m = std::move(plan.limits.profile.s_m);
  out.risk = std::move(plan.limits.profile.risk);
  out.vehicle_risk = std::move(plan.limits.profile.vehicle_risk);
  out.pedestrian_risk = std::move(plan.limits.profile.pedestrian_risk);
  out.limits = std::move(plan.limits.limits);
  out.profile = std::move(plan.profile);
  return out;
}

void markOcclusionLimits(const planning::SpeedLimitProfile& limits, double ego_s_m,
                         double ego_speed_mps, const planning::SpeedLimitOptions& options,
                         FramePlan& plan, bool stop_is_occlusion) {
  // "Just ahead": 5 m (more than the stop margin, so a stop point ahead of a standing ego
  // counts) plus one second of travel (the cluster lead-in's time: a limit the ego is already
  // slowing down for).
  constexpr double kAheadM = 5.0;
  constexpr double kAheadS = 1.0;
  const double s1 = ego_s_m + kAheadM + kAheadS * std::max(0.0, ego_speed_mps);
  double occ = std::numeric_limits<double>::infinity();
  double at_ego = std::numeric_limits<double>::infinity();
  const planning::OcclusionLaw* law_at_ego = nullptr;
  for (const planning::RiskCluster& c : limits.clusters) {
    if (!c.hasLimit() || c.apply_end_m < ego_s_m || c.apply_begin_m > s1) {
      continue;
    }
    occ = std::min(occ, c.v_limit_mps);
    if (c.v_limit_mps < at_ego) {
      at_ego = c.v_limit_mps;
      law_at_ego = &options.law(c.risk_class);
    }
  }
  if (limits.stop_s_m && stop_is_occlusion) {
    occ = std::min(occ, planning::stopPointLimit(s1, *limits.stop_s_m, limits.stop_decel_mps2,
                                                 limits.stop_margin_m));
  }
  // Binding: the occlusion part is what the combined limit is over that stretch.
  const double combined = limits.minOver(ego_s_m, s1);
  plan.occlusion_binding = std::isfinite(occ) && occ <= combined + 1e-9;
  plan.cluster_limited = law_at_ego != nullptr;
  plan.cluster_graded = law_at_ego != nullptr && at_ego > law_at_ego->v_occ_min_mps + 1e-9 &&
                        at_ego < law_at_ego->v_occ_max_mps - 1e-9;
}

FramePlanner makePlanner(Method method, const Scenario& scenario, const MethodOptions& options) {
  std::string why;
  if (!options.risk.IsValid(&why) || !options.limits.IsValid(&why) ||
      !options.planner.IsValid(&why)) {
    throw InvalidArgument(std::string("method ") + std::string(toString(method)) + ": " + why);
  }
  // proposed-memory: the occlusion memory lives with the planner (one per run, like the
  // pipeline's state per input stream); baseline2: its particle filter, likewise.
  auto state = std::make_shared<FrameState>();
  return [method, &scenario, options, state](const FrameContext& ctx) {
    FrameDebug d = planFrameDebug(method, scenario, options, ctx, state.get());
    FramePlan plan;
    plan.t_s = std::move(d.profile.t_s);
    plan.v_mps = std::move(d.profile.v_mps);
    plan.a_mps2 = std::move(d.profile.a_mps2);
    plan.usable = d.profile.summary.usable;
    plan.risk_ms = d.risk_ms;
    markOcclusionLimits(d.limits, ctx.ego.s_m, ctx.ego.v_mps, options.limits, plan, !d.rule_stop);
    return plan;
  };
}

}  // namespace srq::eval
