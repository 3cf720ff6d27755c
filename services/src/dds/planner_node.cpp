#include "srq/services/dds/planner_node.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>

#include "srq/base/errors.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/ego_history.hpp"
#include "srq/services/dds/ego_input.hpp"
#include "srq/services/dds/input_monitor.hpp"
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/serve_loop.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/dds/writer.hpp"

namespace srq::dds {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kNode = "srq_planner";

/// The frame of the lane map, which the risk map must be given in.
constexpr const char* kMapFrame = "map";
/// Stop messages kept for pairing with maps of the same stamp.
constexpr std::size_t kMaxStops = 64;

bool riskMapInput(const services::ServiceConfig& c) { return c.dds.planner_input == "risk_map"; }

}  // namespace

planning::PlannerState plannerStart(double ego_s_m, const StampedEgoState& ego,
                                    const planning::PlannerOptions& options) {
  // The same rule as FramePipeline's plan, so both services plan from the same start.
  return planning::startFromMeasured(ego_s_m, ego.speed_mps, ego.accel_mps2, options);
}

struct PlannerNode::Impl {
  /// A received risk map (planner_input: risk_map).
  struct QueuedMap {
    std::optional<double> stamp_s;        ///< header.stamp, if it was valid
    std::optional<StampedRiskGrid> grid;  ///< empty: rejected, plan the conservative limit
    Clock::time_point arrived;
  };
  explicit Impl(const services::ServiceConfig& c)
      : cfg(c),
        participant(c.dds.domain_id),
        t_limits(participant, topics::kSpeedLimits),
        ego_in(participant, c.dds),
        w_profile(participant, topics::kSpeedProfile, qos(topics::kSpeedProfile)),
        w_status(participant, topics::kStatus, qos(topics::kStatus)),
        waitset(participant),
        guard(kNode),
        gate(StampGateOptions{c.dds.max_lag_s}),
        monitor(riskMapInput(c) ? c.dds.risk_map_topic : topics::kSpeedLimits,
                InputMonitorOptions{.stall_s = c.dds.max_lag_s}) {
    if (riskMapInput(c)) {
      // The risk map in, the limits out on rt/speed_limits (for viewers, as perception would).
      scene = c.requireScene(
          "for the planner with dds.planner_input: risk_map (the lane map and route it samples "
          "the risk map along)");
      lanes = services::loadSceneLaneMap(scene->lane_map);
      route = Route::build(*lanes, scene->route);
      chain.sampling.step_m = c.srq.risk.route_step_m;
      chain.sampling.corridor_half_width_m = c.dds.risk_map_corridor_half_width_m;
      chain.limits = c.srq.speed_limits;
      chain.planner = c.srq.planner;
      // The cropped class layers by default (rt/occlusion_risk/route_grid), or a whole map.
      t_grid = std::make_unique<Topic<msg::GridMap>>(participant, c.dds.risk_map_topic);
      t_stop = std::make_unique<Topic<msg::RiskMapStop>>(participant, topics::kRiskMapStop);
      t_route = std::make_unique<Topic<msg::Route>>(participant, topics::kRoute);
      r_grid = std::make_unique<Reader<msg::GridMap>>(participant, *t_grid,
                                                      qos(c.dds.risk_map_topic.c_str()));
      r_stop = std::make_unique<Reader<msg::RiskMapStop>>(participant, *t_stop,
                                                          qos(topics::kRiskMapStop));
      r_route = std::make_unique<Reader<msg::Route>>(participant, *t_route, qos(topics::kRoute));
      w_limits = std::make_unique<Writer<msg::SpeedLimits>>(participant, t_limits,
                                                            qos(topics::kSpeedLimits));
      waitset.attach(*r_grid);
      waitset.attach(*r_stop);
      waitset.attach(*r_route);
    } else {
      r_limits = std::make_unique<Reader<msg::SpeedLimits>>(participant, t_limits,
                                                            qos(topics::kSpeedLimits));
      waitset.attach(*r_limits);
    }
    ego_in.attachTo(waitset);
  }

  Qos qos(const char* topic) const {
    return topics::qosFor(topic, cfg.dds.history_depth, cfg.dds.partition);
  }

  void takeInputs() {
    ego_in.take(guard, [&](const StampedEgoState& e) {
      gate.admit(ego_in.topic(), e.stamp_s);
      egos.push(e);
    });
    if (r_limits) {
      r_limits->take([&](const msg::SpeedLimits& m, const SampleInfo&) {
        guard.accept(topics::kSpeedLimits, [&] {
          StampedLimits l = fromSpeedLimits(m);
          gate.admit(topics::kSpeedLimits, l.header.stamp_s);
          noteInput(kNode, monitor, l.header.stamp_s);
          queue.push_back({std::move(l), Clock::now()});
        });
      });
    }
    if (r_grid) {
      takeRiskMapInputs();
    }
  }

  // ---- planner_input: risk_map ----------------------------------------------------------------

  void takeRiskMapInputs() {
    // The route first: one that came with a map applies to that map.
    r_route->take([&](const msg::Route& m, const SampleInfo&) {
      guard.accept(topics::kRoute, [&] {
        const std::vector<LaneId> ids = fromRoute(m);
        try {
          route = Route::build(*lanes, ids);  // built first: a RouteError changes nothing
        } catch (const RouteError& e) {
          throw ValidationError(std::string("Route.lane_ids: ") + e.what() +
                                "; the old route stays");
        }
        spdlog::info("{}: route replaced from the next map: {} lanes", kNode, ids.size());
      });
    });
    r_stop->take([&](const msg::RiskMapStop& m, const SampleInfo&) {
      guard.accept(topics::kRiskMapStop, [&] {
        stops.push_back(fromRiskMapStop(m));
        if (stops.size() > kMaxStops) {
          stops.pop_front();
        }
      });
    });
    r_grid->take([&](const msg::GridMap& m, const SampleInfo&) {
      QueuedMap q;
      q.arrived = Clock::now();
      try {
        q.stamp_s = validateStamp(m.header.stamp, "GridMap.header");
      } catch (const ValidationError&) {
        q.stamp_s = std::nullopt;  // planned at the newest ego state's stamp
      }
      guard.accept(cfg.dds.risk_map_topic, [&] {
        StampedRiskGrid g = fromGridMap(m);
        if (g.frame_id != kMapFrame) {
          throw ValidationError("GridMap.header.frame_id: '" + g.frame_id +
                                "' is not the lane map's frame '" + kMapFrame + "'");
        }
        gate.admit(cfg.dds.risk_map_topic, g.stamp_s);  // stale beyond max_lag_s, out of order
        noteInput(kNode, monitor, g.stamp_s);
        q.grid = std::move(g);
      });
      // A rejected map is still answered: with the conservative limit, not the road speed.
      maps.push_back(std::move(q));
    });
  }

  const StampedRiskMapStop* stopFor(double stamp) const {
    // Exact: both stamps come from the same header.stamp through validateStamp.
    const auto it = std::find_if(stops.rbegin(), stops.rend(),
                                 [&](const StampedRiskMapStop& s) { return s.stamp_s == stamp; });
    return it == stops.rend() ? nullptr : &*it;
  }

  /// Plans the queued maps in order; a head without its ego state or stop message waits
  /// (bounded by ego_wait_s).
  void planReadyMaps() {
    while (!maps.empty()) {
      QueuedMap& q = maps.front();
      const bool waited_out = waitedOut(q.arrived);
      const StampedEgoState* ego = q.stamp_s ? egoFor(*q.stamp_s, waited_out) : egos.newest();
      if (ego == nullptr) {
        if (!waited_out) {
          return;
        }
        guard.reject(cfg.dds.risk_map_topic, "header.stamp: no ego state received to plan from");
        maps.pop_front();
        status_dirty = true;
        continue;
      }
      const double stamp = q.stamp_s ? *q.stamp_s : ego->stamp_s;
      std::optional<StampedRiskMapStop> stop;
      if (q.grid) {
        if (const StampedRiskMapStop* s = stopFor(stamp)) {
          stop = *s;
        } else if (!waited_out) {
          return;
        } else {
          // Without it the map may hide a static phantom or an unassessed frame.
          guard.reject(topics::kRiskMapStop, "no stop message with the map's stamp " +
                                                 std::to_string(stamp) +
                                                 " (planning the conservative limit)");
          q.grid.reset();
        }
      }
      planMap(q, stamp, *ego, stop);
      maps.pop_front();
    }
  }

  void planMap(const QueuedMap& q, double stamp, const StampedEgoState& ego,
               const std::optional<StampedRiskMapStop>& stop) {
    const auto t0 = Clock::now();
    // The ego on the route as the perception service's pipeline places it.
    const risk::EgoState e = makeFrameInput(*scene, StampedCloud{}, ego).ego;
    const double ego_s = route->projectEgo(e.position_m).s_m;
    // The chain's limits step (planning::riskMapLimits), as the frame pipeline runs it on the
    // map it paints: a map that fails validation or does not cover the route is rejected.
    planning::RiskMapFrame frame;
    frame.grid = q.grid ? &q.grid->layers : nullptr;
    // Only a map with its stop message says whether the producer assessed the frame.
    frame.assessed = !q.grid || stop->assessed;
    if (q.grid && stop->stop_m) {
      frame.stop_m = *stop->stop_m;
    }
    frame.ego = {ego_s, e.speed_mps, e.accel_mps2};
    planning::RiskMapLimits r = planning::riskMapLimits(frame, *route, chain);
    if (!r.rejection.empty()) {
      guard.reject(cfg.dds.risk_map_topic, r.rejection + " (planning the conservative limit)");
    }
    const char* basis = r.basis == planning::LimitsBasis::kRiskMap ? "risk map"
                        : r.basis == planning::LimitsBasis::kStop  ? "stop (frame not assessed)"
                                                                   : "conservative (map rejected)";
    const double limits_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    StampedLimits l{{stamp, kMapFrame}, ego_s, std::move(r.limits)};
    try {
      SpeedLimitsMessage m = toSpeedLimits(l.limits, l.ego_s_m, l.header);
      w_limits->write(m.view());
    } catch (const std::exception& err) {
      guard.countFailure();
      spdlog::error("{}: map {:.6f}: publishing the limits failed: {}", kNode, stamp, err.what());
    }
    spdlog::info("{}: map {:.6f}: limits from {}: {:.2f} m/s at the ego ({:.2f} ms)", kNode, stamp,
                 basis, l.limits.vLimitAt(ego_s), limits_ms);
    plan(l, ego);
  }

  /// The ego state to plan a message stamped `stamp` from: the nearest within ego_match_s. Topics
  /// are not ordered among themselves, so the limits (or map) can overtake their ego state: while
  /// none matches, no newer one has come and the message has waited less than ego_wait_s, this
  /// is nullptr (wait). After that, the newest state (nullptr only if none was ever received).
  const StampedEgoState* egoFor(double stamp, bool waited_out) const {
    if (const StampedEgoState* e = egos.matching(stamp, cfg.dds.ego_match_s)) {
      return e;
    }
    return egos.passed(stamp, cfg.dds.ego_match_s) || waited_out ? egos.newest() : nullptr;
  }

  /// True when a message that arrived at `arrived` has waited ego_wait_s for its ego state.
  bool waitedOut(Clock::time_point arrived) const {
    return Clock::now() - arrived > std::chrono::duration<double>(cfg.dds.ego_wait_s);
  }

  /// Plans the queued limits in order; a head without any ego state waits (bounded).
  void planReady() {
    planReadyMaps();
    while (!queue.empty()) {
      const double stamp = queue.front().limits.header.stamp_s;
      const bool waited_out = waitedOut(queue.front().arrived);
      const StampedEgoState* ego = egoFor(stamp, waited_out);
      if (ego == nullptr) {
        if (!waited_out) {
          return;
        }
        guard.reject(topics::kSpeedLimits, "header.stamp: no ego state received to plan from (" +
                                               std::to_string(stamp) + ")");
        queue.pop_front();
        status_dirty = true;
        continue;
      }
      const StampedLimits limits = std::move(queue.front().limits);
      queue.pop_front();
      plan(limits, *ego);
    }
  }

  void plan(const StampedLimits& limits, const StampedEgoState& ego) {
    const double stamp = limits.header.stamp_s;
    try {
      const auto t0 = Clock::now();
      // The chain's plan step, as FramePipeline::planSpeedProfile runs it.
      const planning::SpeedProfile profile = planning::planFromLimits(
          limits.limits, {limits.ego_s_m, ego.speed_mps, ego.accel_mps2}, cfg.srq.planner);
      SpeedProfileMessage m = toSpeedProfile(profile, {stamp, "map"});
      w_profile.write(m.view());
      guard.countPublished();
      spdlog::info("{}: profile {:.6f}: v {:.2f} -> {:.2f} m/s over {:.1f} m, {} ({:.1f} ms)",
                   kNode, stamp, profile.v_mps.empty() ? 0.0 : profile.v_mps.front(),
                   profile.v_mps.empty() ? 0.0 : profile.v_mps.back(),
                   profile.s_m.empty() ? 0.0 : profile.s_m.back() - profile.s_m.front(),
                   planning::toString(profile.summary.status),
                   std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (!profile.summary.usable) {
        spdlog::warn("{}: profile {:.6f} is not usable: {} ({})", kNode, stamp,
                     planning::toString(profile.summary.status), profile.summary.termination);
      }
    } catch (const std::exception& e) {
      guard.countFailure();
      spdlog::error("{}: limits {:.6f}: planning failed: {}", kNode, stamp, e.what());
    }
    status_dirty = true;
  }

  void publishStatus() {
    ServiceStatusMessage s = serviceStatus(kNode, guard, monitor);
    w_status.write(s.view());
    last_status = Clock::now();
    status_dirty = false;
  }

  services::ServiceConfig cfg;
  Participant participant;
  Topic<msg::SpeedLimits> t_limits;
  std::unique_ptr<Reader<msg::SpeedLimits>> r_limits;  // planner_input: limits
  EgoInput ego_in;
  Publication<msg::SpeedProfile> w_profile;
  Publication<msg::ServiceStatus> w_status;
  WaitSet waitset;
  BoundaryGuard guard;
  StampGate gate;
  InputMonitor monitor;  // rt/speed_limits or the risk map: gaps and stalls (a stalled perception)
  EgoHistory egos;
  struct Queued {
    StampedLimits limits;
    Clock::time_point arrived;
  };
  std::deque<Queued> queue;

  // planner_input: risk_map (else empty / null).
  std::optional<services::Recording> scene;
  std::optional<LaneMap> lanes;
  std::optional<Route> route;
  planning::RiskMapChainOptions chain;
  std::unique_ptr<Topic<msg::GridMap>> t_grid;
  std::unique_ptr<Topic<msg::RiskMapStop>> t_stop;
  std::unique_ptr<Topic<msg::Route>> t_route;
  std::unique_ptr<Reader<msg::GridMap>> r_grid;
  std::unique_ptr<Reader<msg::RiskMapStop>> r_stop;
  std::unique_ptr<Reader<msg::Route>> r_route;
  std::unique_ptr<Writer<msg::SpeedLimits>> w_limits;
  std::deque<QueuedMap> maps;
  std::deque<StampedRiskMapStop> stops;
  Clock::time_point last_status{};
  bool status_dirty = true;
};

PlannerNode::PlannerNode(const services::ServiceConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}

PlannerNode::~PlannerNode() = default;

std::uint64_t PlannerNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  spdlog::info("{}: serving {} on domain {}{}", kNode,
               s.r_grid ? s.cfg.dds.risk_map_topic : topics::kSpeedLimits, s.participant.domainId(),
               s.cfg.dds.partition.empty() ? "" : ", partition " + s.cfg.dds.partition);
  s.publishStatus();
  serveUntilStopped(kNode, s, stop, [&s] { s.planReady(); });
  spdlog::info("{}: stopping: received {}, rejected {}, published {}, failed {}", kNode,
               s.guard.received(), s.guard.rejected(), s.guard.published(), s.guard.failed());
  return s.guard.published();
}

}  // namespace srq::dds
