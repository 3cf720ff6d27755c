#include "srq/services/dds/perception_node.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "srq/base/point_cloud.hpp"
#include "srq/risk/risk_map.hpp"
#include "srq/risk/route_sampling.hpp"
#include "srq/services/bounded_queue.hpp"
#include "srq/services/dds/convert_planning.hpp"
#include "srq/services/dds/ego_history.hpp"
#include "srq/services/dds/ego_input.hpp"
#include "srq/services/dds/input_monitor.hpp"
#include "srq/services/dds/reader.hpp"
#include "srq/services/dds/serve_loop.hpp"
#include "srq/services/dds/topics.hpp"
#include "srq/services/dds/waitset.hpp"
#include "srq/services/dds/writer.hpp"
#include "srq/services/heatmap.hpp"

namespace srq::dds {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kNode = "srq_perception";

}  // namespace

services::FrameInput makeFrameInput(const services::Recording& scene, StampedCloud cloud,
                                    const StampedEgoState& ego) {
  services::RecordingFrame f;
  f.stamp_s = cloud.header.stamp_s;
  f.ego_pose_map = ego.pose_map;
  f.speed_mps = ego.speed_mps;
  f.accel_mps2 = ego.accel_mps2;
  f.yaw_rad = yawOf(ego.pose_map);
  services::FrameInput in;
  in.cloud = std::move(cloud.cloud);
  in.cloud_pose_map = scene.cloudPoseMap(f);
  in.sensor_origin_cloud = scene.sensorOriginCloud();
  in.ego = scene.egoState(f);
  in.stamp_s = f.stamp_s;
  return in;
}

struct PerceptionNode::Impl {
  explicit Impl(const services::ServiceConfig& c)
      : cfg(c),
        scene(c.requireScene(
            "for the perception service (a recording manifest or lane_map/route/sensor)")),
        pipeline(c.srq, services::loadSceneLaneMap(scene.lane_map), scene.route),
        participant(c.dds.domain_id),
        t_points(participant, topics::kPoints),
        t_route(participant, topics::kRoute),
        r_points(participant, t_points, sensorQos()),
        ego_in(participant, c.dds),
        r_route(participant, t_route, qos(topics::kRoute)),
        w_risk(participant, topics::kRisk, qos(topics::kRisk)),
        w_heatmap(participant, topics::kHeatmap, qos(topics::kHeatmap)),
        w_visibility(participant, topics::kVisibility, qos(topics::kVisibility)),
        w_grid(participant, topics::kGridMap, qos(topics::kGridMap)),
        w_route_grid(participant, topics::kRouteGrid, qos(topics::kRouteGrid)),
        w_stop(participant, topics::kRiskMapStop, qos(topics::kRiskMapStop)),
        w_costmap(participant, topics::kCostmap, qos(topics::kCostmap)),
        w_limits(participant, topics::kSpeedLimits, qos(topics::kSpeedLimits)),
        w_status(participant, topics::kStatus, qos(topics::kStatus)),
        waitset(participant),
        guard(kNode),
        gate(StampGateOptions{c.dds.max_lag_s}),
        monitor(topics::kPoints, InputMonitorOptions{.stall_s = c.dds.max_lag_s}) {
    waitset.attach(r_points);
    ego_in.attachTo(waitset);
    waitset.attach(r_route);
    heatmap_options.pixels_per_cell = 1;  // 500 x 500 cells -> ~0.9 MB rgb8 per frame
  }

  Qos qos(const char* topic) const {
    return topics::qosFor(topic, cfg.dds.history_depth, cfg.dds.partition);
  }
  Qos sensorQos() const {
    return topics::sensorInputQos(cfg.dds.history_depth, cfg.dds.partition,
                                  cfg.dds.sensor_reliability == "reliable");
  }

  void takeInputs() {
    // The route first: one that came with a cloud applies to that cloud.
    r_route.take([&](const msg::Route& m, const SampleInfo&) {
      guard.accept(topics::kRoute, [&] { replaceRoute(fromRoute(m)); });
    });
    ego_in.take(guard, [&](const StampedEgoState& e) {
      gate.admit(ego_in.topic(), e.stamp_s);
      egos.push(e);
    });
    r_points.take([&](const msg::PointCloud2& m, const SampleInfo&) {
      guard.accept(topics::kPoints, [&] {
        StampedCloud c = fromPointCloud2(m);
        gate.admit(topics::kPoints, c.header.stamp_s);
        noteInput(kNode, monitor, c.header.stamp_s);
        if (c.dropped_non_finite > 0) {
          spdlog::debug("{}: cloud {:.6f}: dropped {} non-finite points", kNode, c.header.stamp_s,
                        c.dropped_non_finite);
        }
        pending.push_back({std::move(c), Clock::now()});
      });
    });
  }

  /// A route received at run time replaces the old one from the next frame. The publisher
  /// thread paints with the pipeline's route, so it is drained first (routes are rare).
  /// @throws ValidationError naming the lane when the ids are no route of the lane map; the old
  /// route stays.
  void replaceRoute(const std::vector<LaneId>& ids) {
    // The route is set on this (the producer's) thread: nothing is pushed meanwhile.
    outputs.waitIdle();
    try {
      pipeline.setRoute(ids);
    } catch (const RouteError& e) {
      throw ValidationError(std::string("Route.lane_ids: ") + e.what() + "; the old route stays");
    }
    std::string list;
    for (const LaneId id : ids) {
      list += (list.empty() ? "" : ", ") + std::to_string(id);
    }
    spdlog::info("{}: route replaced from the next frame: {} lanes [{}]", kNode, ids.size(), list);
  }

  void processPending() {
    while (!pending.empty()) {
      Pending& p = pending.front();
      const double stamp = p.cloud.header.stamp_s;
      const StampedEgoState* matched = egos.matching(stamp, cfg.dds.ego_match_s);
      if (matched == nullptr) {
        const StampedEgoState* ego = egos.nearest(stamp);
        const bool timed_out =
            Clock::now() - p.arrived > std::chrono::duration<double>(cfg.dds.ego_wait_s);
        if (!egos.passed(stamp, cfg.dds.ego_match_s) && !timed_out) {
          return;  // the ego state may still come
        }
        guard.reject(
            topics::kPoints,
            "header.stamp: no ego state within ego_match_s " + std::to_string(cfg.dds.ego_match_s) +
                " s of the cloud stamp " + std::to_string(stamp) +
                (ego != nullptr ? " (nearest " + std::to_string(ego->stamp_s - stamp) + " s)"
                                : std::string(" (none received)")));
        pending.pop_front();
        status_dirty = true;
        continue;
      }
      const StampedEgoState e = *matched;
      StampedCloud cloud = std::move(p.cloud);
      pending.pop_front();
      processFrame(std::move(cloud), e);
    }
  }

  void processFrame(StampedCloud cloud, const StampedEgoState& ego) {
    const HeaderValue header{cloud.header.stamp_s, "map"};
    try {
      const auto t0 = Clock::now();
      // Only mapping, risk and limits on this thread: the limits are the planner's input, the
      // critical path. Painting runs in the publisher thread (only the risk image and heatmap
      // need it). The plan is never made here: nothing this service publishes reads
      // FrameOutput::profile (limits, risk image, visibility, heatmap, status), and the planner
      // service plans from the limits itself.
      services::AssessOptions stages;
      stages.paint_risk_map = false;
      stages.plan_speed = false;
      services::FrameOutput out =
          pipeline.process(makeFrameInput(scene, std::move(cloud), ego), stages);
      // A misregistered frame is not assessed; its limits are the stop limit (0 m/s), which is
      // what goes out, so the planner stops instead of driving at the road speed.
      if (out.misregistered()) {
        ++misregistered;
        if (!last_frame_misregistered) {  // once per episode, not at every frame
          spdlog::warn("{}: frame {:.6f}: misregistered, not assessed, publishing a stop: {}",
                       kNode, header.stamp_s, out.registration.reason);
        }
        last_misregistration = out.registration.reason;
      } else if (last_frame_misregistered) {
        spdlog::info("{}: frame {:.6f}: registration ok again", kNode, header.stamp_s);
      }
      last_frame_misregistered = out.misregistered();
      if (cfg.dds.publish_speed_limits) {
        SpeedLimitsMessage limits = toSpeedLimits(out.limits, out.ego_route_s_m, header);
        w_limits.write(limits.view());
      }
      publishPlannerInputs(out, header);
      guard.countPublished();
      if (out.scan_degenerate) {
        // Blocked or failing lidar: the rasters are OCCLUDED but for the sensor's cell.
        ++degenerate;
        monitor.note("frame " + std::to_string(header.stamp_s) + ": degenerate scan (" +
                     std::to_string(out.counts.points_in) +
                     " points; too few returns or azimuths with returns): assessed all OCCLUDED");
        spdlog::warn("{}: {}", kNode, monitor.lastFault());
      }
      if (out.memory.enabled && out.memory.reset != risk::MemoryReset::kNone) {
        // Not a fault: the frame is assessed as without memory (the conservative result).
        spdlog::info("{}: frame {:.6f}: occlusion memory restarts ({})", kNode, header.stamp_s,
                     risk::toString(out.memory.reset));
      }
      const services::FrameStageTimes& t = out.times;
      // One info line per frame: what a user watching the service wants to see it do.
      spdlog::info(
          "{}: frame {:.6f} {}: {} points, {} nodes, limit {:.2f} m/s at the ego, min ahead "
          "{:.2f} m/s; limits out after {:.1f} ms (mapping {:.1f}, risk {:.1f}, limits {:.1f})",
          kNode, header.stamp_s, out.misregistered() ? "misregistered" : "ok", out.counts.points_in,
          out.counts.nodes, out.speed_limit_mps, out.min_limit_ahead_mps,
          std::chrono::duration<double, std::milli>(Clock::now() - t0).count(), t.mapping_ms,
          t.risk_ms, t.limits_ms);
      // The megabyte outputs go out from the publisher thread while the next cloud is mapped.
      outputs.push(std::move(out));
    } catch (const std::exception& e) {
      guard.countFailure();
      spdlog::error("{}: frame {:.6f} failed: {}", kNode, header.stamp_s, e.what());
    }
    status_dirty = true;
  }

  /// Publisher thread: risk image, visibility grid, costmap, grid map and heatmap of each frame,
  /// in order.
  void publisherLoop() {
    while (auto out = outputs.pop()) {
      publishMaps(*out);
      outputs.taskDone();
    }
  }

  /// Paints the frame's RiskMap (left out of the service thread's assess()) and publishes it with
  /// the whole grid map, the visibility grid, costmap and heatmap.
  void publishMaps(services::FrameOutput& out) {
    const HeaderValue header{out.stamp_s, "map"};
    try {
      const auto t0 = Clock::now();
      pipeline.paintRiskMap(out);  // const, thread-safe with map() on the service thread
      if (cfg.dds.publish_grid_map) {
        // The classes apart, for a planner that clusters per class (docs/route_sampling.md):
        // the layers the pipeline's own limits were sampled from.
        // With the occlusion memory on, where phantoms can still be (docs/grid_map.md).
        TrackedRasters tracked;
        if (out.memory.enabled) {
          tracked = {&out.memory.vehicle, &out.memory.pedestrian};
        }
        GridMapMessage grid =
            toGridMap(out.visibility, out.risk_map, header, &out.risk_layers.vehicle,
                      &out.risk_layers.pedestrian, tracked);
        w_grid.write(grid.view());
      }
      ImageMessage risk = toRiskImage(out.risk_map, header);
      w_risk.write(risk.view());
      OccupancyGridMessage vis = toOccupancyGrid(out.visibility, header);
      w_visibility.write(vis.view());
      // The outputs a viewer or planner can place on the map (docs/grid_map.md).
      OccupancyGridMessage cost =
          toRiskCostmap(out.risk_map, out.visibility, cfg.dds.costmap_full_scale_risk, header);
      w_costmap.write(cost.view());
      if (cfg.dds.publish_heatmap) {
        services::HeatmapOverlay overlay;
        for (const planning::RiskCluster& c : out.limits.clusters) {
          if (c.hasLimit()) {
            overlay.speed_limits.emplace_back(c.weighted_s_m, c.v_limit_mps);
          }
        }
        int w = 0;
        int h = 0;
        const std::vector<std::uint8_t> rgb =
            services::renderHeatmapRgb(out.visibility, out.risk_map, out.risk, pipeline.laneMap(),
                                       pipeline.route(), out.ego, overlay, heatmap_options, &w, &h);
        ImageMessage heat =
            toRgbImage(static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), rgb, header);
        w_heatmap.write(heat.view());
      }
      spdlog::debug("{}: frame {:.6f}: maps out in {:.1f} ms (paint {:.1f})", kNode, header.stamp_s,
                    std::chrono::duration<double, std::milli>(Clock::now() - t0).count(),
                    out.times.paint_ms);
    } catch (const std::exception& e) {
      ++publish_failures;
      spdlog::error("{}: frame {:.6f}: publishing the maps failed: {}", kNode, header.stamp_s,
                    e.what());
    }
  }

  /// What a planner on the risk map reads, from the service thread right after the limits (the
  /// class layers the limits were sampled from exist by then; the viewers' outputs follow from
  /// the publisher thread): the stop message, then the route grid. A failure is logged and
  /// counted; the frame's other outputs still go out.
  void publishPlannerInputs(const services::FrameOutput& out, const HeaderValue& header) {
    try {
      if (cfg.dds.publish_grid_map || cfg.dds.publish_route_grid) {
        // What the maps cannot carry, on its own topic with their stamp: whether the frame was
        // assessed, and the stop point (docs/grid_map.md).
        RiskMapStopMessage stop;
        stop.header = header;
        stop.assessed = !out.misregistered();
        if (out.risk.static_pvs) {
          const Position2d p = pipeline.route().path().pointAt(out.risk.static_pvs->stop_route_s_m);
          stop.has_stop = true;
          stop.x_m = p.x();
          stop.y_m = p.y();
        }
        w_stop.write(stop.view());
      }
      if (cfg.dds.publish_route_grid) {
        publishRouteGrid(out, header);
      }
    } catch (const std::exception& e) {
      ++publish_failures;
      spdlog::error("{}: frame {:.6f}: publishing the stop and route grid failed: {}", kNode,
                    header.stamp_s, e.what());
    }
  }

  /// The planner's input: the class layers over the cells a planner on the route reads, a
  /// tenth of the whole map (docs/grid_map.md). A route that misses the raster gets the whole
  /// raster, which the planner rejects (the route leaves it) for the conservative limit.
  void publishRouteGrid(const services::FrameOutput& out, const HeaderValue& header) {
    const GridGeometry& g = out.risk_layers.vehicle.geometry;
    risk::RouteSamplingOptions sampling;
    sampling.step_m = cfg.srq.risk.route_step_m;
    sampling.corridor_half_width_m = cfg.dds.risk_map_corridor_half_width_m;
    CellWindow window = risk::routeSamplingWindow(g, pipeline.route().path(), sampling,
                                                  cfg.dds.route_grid_margin_m);
    if (window.empty()) {
      window = {CellIndex(0, 0), CellIndex(g.width - 1, g.height - 1)};
    }
    GridMapMessage m =
        toRouteGridMap(out.risk_layers.vehicle, out.risk_layers.pedestrian, window, header);
    w_route_grid.write(m.view());
  }

  void stopPublisher() {
    outputs.producerDone();
    if (publisher.joinable()) {
      publisher.join();
    }
  }

  void publishStatus() {
    ServiceStatusMessage s = serviceStatus(kNode, guard, monitor);
    s.failed += publish_failures.load();
    s.misregistered = misregistered;
    s.last_misregistration = last_misregistration;
    s.degenerate = degenerate;
    w_status.write(s.view());
    last_status = Clock::now();
    status_dirty = false;
  }

  /// Frames whose maps wait for the publisher thread; beyond this the pipeline waits (no drop).
  static constexpr std::size_t kMaxQueuedOutputs = 2;
  struct Pending {
    StampedCloud cloud;
    Clock::time_point arrived;
  };

  services::ServiceConfig cfg;
  services::Recording scene;
  services::FramePipeline pipeline;
  services::HeatmapOptions heatmap_options;
  Participant participant;
  Topic<msg::PointCloud2> t_points;
  Topic<msg::Route> t_route;
  Reader<msg::PointCloud2> r_points;
  EgoInput ego_in;
  Reader<msg::Route> r_route;
  Publication<msg::Image> w_risk;
  Publication<msg::Image> w_heatmap;
  Publication<msg::OccupancyGrid> w_visibility;
  Publication<msg::GridMap> w_grid;
  Publication<msg::GridMap> w_route_grid;
  Publication<msg::RiskMapStop> w_stop;
  Publication<msg::OccupancyGrid> w_costmap;
  Publication<msg::SpeedLimits> w_limits;
  Publication<msg::ServiceStatus> w_status;
  WaitSet waitset;
  BoundaryGuard guard;
  StampGate gate;
  InputMonitor monitor;  // rt/points: gaps and stalls
  EgoHistory egos;
  std::deque<Pending> pending;
  Clock::time_point last_status{};
  bool status_dirty = true;
  services::BoundedQueue<services::FrameOutput> outputs{kMaxQueuedOutputs};
  std::atomic<std::uint64_t> publish_failures{0};
  std::uint64_t misregistered = 0;   // service thread only
  std::uint64_t degenerate = 0;      // service thread only
  std::string last_misregistration;  // service thread only
  bool last_frame_misregistered = false;
  std::thread publisher;  // last member: started once everything else exists
};

PerceptionNode::PerceptionNode(const services::ServiceConfig& config)
    : impl_(std::make_unique<Impl>(config)) {
  impl_->publisher = std::thread([this] { impl_->publisherLoop(); });
}

PerceptionNode::~PerceptionNode() { impl_->stopPublisher(); }

const BoundaryGuard& PerceptionNode::guard() const { return impl_->guard; }

std::uint64_t PerceptionNode::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  spdlog::info("{}: serving {} and {} on domain {}{}; route of {} lanes (replaced by {})", kNode,
               topics::kPoints, s.ego_in.topic(), s.participant.domainId(),
               s.cfg.dds.partition.empty() ? "" : ", partition " + s.cfg.dds.partition,
               s.scene.route.size(), topics::kRoute);
  s.publishStatus();
  serveUntilStopped(kNode, s, stop, [&s] { s.processPending(); });
  s.stopPublisher();  // drains the queued maps first
  spdlog::info("{}: stopping: received {}, rejected {}, published {}, failed {}", kNode,
               s.guard.received(), s.guard.rejected(), s.guard.published(),
               s.guard.failed() + s.publish_failures.load());
  return s.guard.published();
}

}  // namespace srq::dds
