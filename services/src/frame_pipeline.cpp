#include "srq/services/frame_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "srq/base/clock.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/risk_map.hpp"

namespace srq::services {
namespace {

using Clock = std::chrono::steady_clock;

planning::EgoOnRoute egoOnRoute(const FrameOutput& out) {
  return {out.ego_route_s_m, out.ego.speed_mps, out.ego.accel_mps2};
}

/// The planner's start from the ego state at its route position.
planning::PlannerState plannerStart(const FrameOutput& out, const planning::PlannerOptions& opts) {
  const planning::EgoOnRoute e = egoOnRoute(out);
  return planning::startFromMeasured(e.s_m, e.speed_mps, e.accel_mps2, opts);
}

/// The chain's options from the pipeline's config: the map is read on the risk stage's route
/// step with the default corridor (the planner service's dds.risk_map_corridor_half_width_m
/// default), so its limits are the planner's on the same map.
planning::RiskMapChainOptions chainOptions(const SrqConfig& cfg) {
  planning::RiskMapChainOptions o;
  o.sampling.step_m = cfg.risk.route_step_m;
  o.limits = cfg.speed_limits;
  o.planner = cfg.planner;
  return o;
}

/// Paints the frame's two class layers and runs the chain's limits step on them, as a consumer
/// of rt/occlusion_risk/grid would; where the route's corridor leaves the raster the assessed
/// profile stands in (the risk stage assessed there, the raster merely ends).
void mapLimits(FrameOutput& out, const LaneMap& lanes, const Route& route, const SrqConfig& cfg) {
  out.risk_layers = risk::paintRiskLayers(out.risk, lanes, out.visibility.geometry, cfg.risk);
  // The layers move into the chain's value type and back: no copy of the rasters.
  risk::RiskGridLayers grid;
  grid.geometry = out.visibility.geometry;
  grid.vehicle_risk = std::move(out.risk_layers.vehicle.values);
  grid.pedestrian_risk = std::move(out.risk_layers.pedestrian.values);
  planning::RiskMapFrame frame;
  frame.grid = &grid;
  frame.assessed = !out.misregistered();
  if (out.risk.static_pvs) {
    // As a position, the way the map's stop message carries it.
    frame.stop_m = route.path().pointAt(out.risk.static_pvs->stop_route_s_m);
  }
  frame.beyond_map = &out.risk.route_profile;
  frame.ego = egoOnRoute(out);
  planning::RiskMapLimits l = planning::riskMapLimits(frame, route, chainOptions(cfg));
  out.risk_layers.vehicle.values = std::move(grid.vehicle_risk);
  out.risk_layers.pedestrian.values = std::move(grid.pedestrian_risk);
  // A rejection (kConservative) cannot come from the pipeline's own raster, which is finite,
  // non-negative and read with the assessed profile beyond its edge; were it to, the limits are
  // the planner service's answer to the same map.
  out.limits = std::move(l.limits);
  out.limits_profile = std::move(l.profile);
  out.samples_beyond_map = l.samples_beyond_map;
}

}  // namespace

struct FramePipeline::Impl {
  SrqConfig config;
  LaneMap lanes;
  Route route;
  risk::RiskMethod method = risk::RiskMethod::kSrq;
  mapping::MappingPipeline mapping;
  risk::OcclusionMemory memory;  // the occlusion memory across frames (risk.memory)

  Impl(const SrqConfig& c, LaneMap l, const std::vector<LaneId>& ids, risk::RiskMethod m)
      : config(c.forMethod(m)),
        lanes(std::move(l)),
        route(Route::build(lanes, ids)),
        method(m),
        mapping(c.mapping) {}
};

FramePipeline::FramePipeline(const SrqConfig& config, LaneMap lanes,
                             const std::vector<LaneId>& route, risk::RiskMethod method) {
  std::string why;
  if (!config.IsValid(&why)) {
    throw ConfigError(config.source + ": " + why);
  }
  impl_ = std::make_unique<Impl>(config, std::move(lanes), route, method);
}

FramePipeline::~FramePipeline() = default;
FramePipeline::FramePipeline(FramePipeline&&) noexcept = default;
FramePipeline& FramePipeline::operator=(FramePipeline&&) noexcept = default;

FrameOutput FramePipeline::process(const FrameInput& in, const AssessOptions& options) {
  return assess(map(in), options);
}

MappedFrame FramePipeline::map(const FrameInput& in) {
  const auto t0 = Clock::now();
  mapping::MappingFrameResult r =
      impl_->mapping.processFrame(in.cloud, in.cloud_pose_map, in.sensor_origin_cloud);
  MappedFrame out;
  out.times.mapping_ms = msSince(t0);
  out.stamp_s = in.stamp_s;
  out.ego = in.ego;
  out.sensor_origin_map = r.sensor_origin_map;
  out.counts.points_in = in.cloud.size();
  out.counts.points_mapped = r.preprocess.points_out;
  out.counts.cells_occupied = r.cells_occupied;
  out.counts.cells_visible = r.cells_visible;
  out.counts.cells_occluded = r.cells_occluded;
  out.visibility = std::move(r.visibility);
  out.visibility_vehicle = std::move(r.visibility_vehicle);
  out.scan_degenerate = r.scan_degenerate;
  trackOcclusion(out);
  return out;
}

void FramePipeline::trackOcclusion(MappedFrame& m) {
  const risk::RiskOptions& ro = impl_->config.risk;
  if (!ro.memory.enabled) {
    return;
  }
  const auto t0 = Clock::now();
  const VisibilityGrid& veh =
      m.visibility_vehicle.cells.empty() ? m.visibility : m.visibility_vehicle;
  // A frame that fails the registration check is not assessed (assess() gives the stop limit),
  // and what it saw cannot be placed on the map: carrying it over would clear phantom space on
  // the strength of a wrong pose. The state is dropped, so the next frame starts from
  // "everything unseen is possible".
  if (!risk::checkRegistration(impl_->lanes, impl_->route, m.visibility, m.ego,
                               impl_->config.registration)
           .ok()) {
    impl_->memory = risk::OcclusionMemory{};
    m.memory.enabled = true;
    m.memory.reset = risk::MemoryReset::kMisregistered;
    m.memory.vehicle_cells_cleared = 0;
    m.memory.pedestrian_cells_cleared = 0;
    m.memory.vehicle = veh;
    m.memory.pedestrian = m.visibility;
    m.times.memory_ms = msSince(t0);
    return;
  }
  risk::OcclusionMemoryUpdate u =
      risk::updateOcclusionMemory(impl_->memory, impl_->lanes, impl_->route, veh, m.visibility,
                                  m.ego, m.stamp_s, m.scan_degenerate, ro, ro.memory);
  impl_->memory = std::move(u.memory);
  m.memory.enabled = true;
  m.memory.reset = u.reset;
  m.memory.vehicle_cells_cleared = u.vehicle_cells_cleared;
  m.memory.pedestrian_cells_cleared = u.pedestrian_cells_cleared;
  m.memory.vehicle = std::move(u.vehicle);
  m.memory.pedestrian = std::move(u.pedestrian);
  m.times.memory_ms = msSince(t0);
}

void FramePipeline::resetOcclusionMemory() { impl_->memory = risk::OcclusionMemory{}; }

const risk::OcclusionMemory& FramePipeline::occlusionMemory() const { return impl_->memory; }

FrameOutput FramePipeline::assessVisibility(const VisibilityGrid& visibility,
                                            const risk::EgoState& ego, double stamp_s,
                                            const AssessOptions& options,
                                            const VisibilityGrid* vehicle_visibility) const {
  MappedFrame m;
  m.stamp_s = stamp_s;
  m.ego = ego;
  m.visibility = visibility;
  if (vehicle_visibility != nullptr) {
    m.visibility_vehicle = *vehicle_visibility;
  }
  m.counts.cells_occupied = visibility.count(CellState::kOccupied);
  m.counts.cells_visible = visibility.count(CellState::kVisible);
  m.counts.cells_occluded = visibility.count(CellState::kOccluded);
  return assess(std::move(m), options);
}

FrameOutput FramePipeline::assess(MappedFrame mapped, const AssessOptions& options) const {
  const SrqConfig& cfg = impl_->config;
  FrameOutput out;
  out.stamp_s = mapped.stamp_s;
  out.ego = mapped.ego;
  out.sensor_origin_map = mapped.sensor_origin_map;
  out.times = mapped.times;
  out.counts = mapped.counts;
  out.visibility = std::move(mapped.visibility);
  out.visibility_vehicle = std::move(mapped.visibility_vehicle);
  out.scan_degenerate = mapped.scan_degenerate;
  out.memory = std::move(mapped.memory);

  // Ego on the route: the planner's s origin is the route's, so limits and profile share it.
  const FrenetPoint ego_f = impl_->route.projectEgo(out.ego.position_m);
  out.ego_route_s_m = ego_f.s_m;
  out.ego_route_d_m = ego_f.d_m;

  // Registration first: on a scene whose ego, route, lanes and raster do not line up, SRQ finds
  // no nodes and would report zero risk, i.e. the road speed. Such a frame is not assessed and
  // gets the stop limit (risk/registration.hpp).
  auto t0 = Clock::now();
  out.registration = risk::checkRegistration(impl_->lanes, impl_->route, out.visibility, out.ego,
                                             cfg.registration);
  if (out.misregistered()) {
    out.risk.method = impl_->method;
    out.risk.ego_route_s_m = ego_f.s_m;
    out.times.risk_ms = msSince(t0);
    t0 = Clock::now();
    mapLimits(out, impl_->lanes, impl_->route, cfg);  // the stop limit over the route
    out.times.limits_ms = msSince(t0);
    out.speed_limit_mps = 0.0;
    out.min_limit_ahead_mps = 0.0;
    if (options.paint_risk_map) {
      paintRiskMap(out);
    }
    if (options.plan_speed) {
      planSpeedProfile(out);
    }
    return out;
  }

  // Risk (paper IV-A..IV-D): nodes, zones and the risk profile along the route; the vehicle
  // stages on the vehicle raster, the pedestrian zones on the pedestrian raster.
  // With the occlusion memory on, both read the memory's rasters instead: OCCLUDED cells no
  // phantom of the class can have reached since they were seen are VISIBLE there.
  if (out.memory.enabled) {
    out.risk = risk::assessRisk(impl_->lanes, impl_->route, out.memory.vehicle, out.ego, cfg.risk,
                                impl_->method, &out.memory.pedestrian);
  } else {
    const bool two_rasters = !out.visibility_vehicle.cells.empty();
    out.risk = risk::assessRisk(impl_->lanes, impl_->route,
                                two_rasters ? out.visibility_vehicle : out.visibility, out.ego,
                                cfg.risk, impl_->method, two_rasters ? &out.visibility : nullptr);
  }
  out.times.risk_ms = msSince(t0);

  // Speed limits (paper IV-E) from the risk map, as its consumers compute them: the class layers
  // sampled along the route, clusters, the static stop point, curvature, road. The summed
  // RiskMap (the image) is not needed for them, so its painting can come later.
  t0 = Clock::now();
  mapLimits(out, impl_->lanes, impl_->route, cfg);
  out.times.limits_ms = msSince(t0);

  out.speed_limit_mps = out.limits.vLimitAt(out.ego_route_s_m);
  const double lookahead_s = std::min(kLookahead_s, cfg.planner.horizon_s);
  const double lookahead_m =
      std::max(plannerStart(out, cfg.planner).v_mps, cfg.planner.v_ref_mps) * lookahead_s +
      cfg.risk.route_step_m;
  out.min_limit_ahead_mps = out.limits.minOver(out.ego_route_s_m, out.ego_route_s_m + lookahead_m);

  out.counts.nodes = out.risk.nodes.size();
  for (const auto& n : out.risk.nodes) {
    out.counts.nodes_static += n.is_static ? 1 : 0;
    out.counts.nodes_relevant += n.is_relevant ? 1 : 0;
  }
  out.counts.dynamic_pvs = out.risk.dynamic_pvs.size();
  out.counts.pedestrian_lines = out.risk.ppz.lines.size();

  if (options.paint_risk_map) {
    paintRiskMap(out);
  }
  if (options.plan_speed) {
    planSpeedProfile(out);
  }
  return out;
}

void FramePipeline::paintRiskMap(FrameOutput& out) const {
  // The RiskMap on the visibility raster's geometry (paper IV-D r(s, d) per cell).
  const auto t0 = Clock::now();
  out.risk_map = risk::paintRiskMap(out.risk, impl_->lanes, impl_->route, out.visibility.geometry,
                                    impl_->config.risk);
  out.times.paint_ms = msSince(t0);
  out.counts.risk_cells = static_cast<std::size_t>(std::count_if(
      out.risk_map.values.begin(), out.risk_map.values.end(), [](float v) { return v > 0.0F; }));
  out.painted = true;
}

void FramePipeline::planSpeedProfile(FrameOutput& out) const {
  // The chain's plan step, as the planner service runs it (paper IV-E).
  const planning::PlannerOptions& opts = impl_->config.planner;
  const auto t0 = Clock::now();
  out.profile = planning::planFromLimits(out.limits, egoOnRoute(out), opts);
  out.times.plan_ms = msSince(t0);
  out.planned = true;
}

void FramePipeline::writeFusedMap(const std::string& path) const {
  impl_->mapping.map().writeBt(path);
}

const SrqConfig& FramePipeline::config() const { return impl_->config; }
const LaneMap& FramePipeline::laneMap() const { return impl_->lanes; }
const Route& FramePipeline::route() const { return impl_->route; }

void FramePipeline::setRoute(const std::vector<LaneId>& route) {
  impl_->route = Route::build(impl_->lanes, route);  // built first: a RouteError changes nothing
}
risk::RiskMethod FramePipeline::method() const { return impl_->method; }
std::size_t FramePipeline::framesMapped() const { return impl_->mapping.framesProcessed(); }

}  // namespace srq::services
