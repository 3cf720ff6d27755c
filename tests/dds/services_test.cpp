// The DDS services as real processes on loopback DDS (CYCLONEDDS_URI): srq-replay ->
// srq-perception-service -> srq-planner-service, each test on its own domain and partition.
//
//   replay --rt/points, rt/ego_state--> perception --rt/speed_limits--> planner
//                                          |  rt/occlusion_risk, /heatmap,      |  rt/speed_profile
//                                          v  rt/visibility, rt/srq/status      v
//                                       this test (OutputCollector) <-----------+

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "dds/service_utils.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/services/config_dds.hpp"
#include "srq/services/dds/perception_node.hpp"
#include "srq/services/dds/planner_node.hpp"
#include "srq/services/frame_pipeline.hpp"
#include "srq/services/heatmap.hpp"

namespace srq::dds {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

constexpr auto kServiceTimeout = 120s;  // generous: the AV2 frames take ~0.1-1 s each under load

class DdsServices : public ::testing::Test {
 protected:
  void SetUp() override {
    test::useLoopbackConfig();
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = test::makeTestDir(name);
    partition_ = test::uniquePartition(name);
    config_ = test::writeServiceConfig(dir_, domain_, partition_);
  }
  void TearDown() override {
    if (!HasFailure()) {
      std::filesystem::remove_all(dir_);  // keep the logs of a failed test
    }
  }
  std::unique_ptr<ChildProcess> start(const std::string& bin, std::vector<std::string> args,
                                      const std::string& log) {
    args.insert(args.begin(), bin);
    return std::make_unique<ChildProcess>(args, dir_ + "/" + log);
  }
  std::unique_ptr<ChildProcess> startPerception() {
    return start(SRQ_PERCEPTION_BIN, {"--config", config_}, "perception.log");
  }
  std::unique_ptr<ChildProcess> startPlanner(const std::string& log = "planner.log") {
    return start(SRQ_PLANNER_BIN, {"--config", config_}, log);
  }

  std::uint32_t domain_ = test::testDomain(110, 100);
  std::string dir_, partition_, config_;
};

/// What the offline FramePipeline gives for the recording's frames fed exactly as the services
/// receive them (cloud and ego state through their DDS conversions).
std::vector<services::FrameOutput> offlineOutputs(const services::ServiceConfig& cfg) {
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  services::FramePipeline pipeline(cfg.srq, services::loadSceneLaneMap(cfg.scene->lane_map),
                                   cfg.scene->route);
  std::vector<services::FrameOutput> out;
  for (const services::RecordingFrame& f : rec.frames) {
    const srq::PointCloud cloud = f.loadCloud();
    out.push_back(test::processAsReceived(pipeline, *cfg.scene, cloud, f, f.stamp_s));
  }
  return out;
}

template <typename V>
const V* byStamp(const std::vector<V>& v, double stamp) {
  for (const V& x : v) {
    if (test::sameStamp(x.stamp_s, stamp)) {
      return &x;
    }
  }
  return nullptr;
}

// The whole chain on the AV2 sample (2 sweeps), replayed at 5 Hz.
TEST_F(DdsServices, ReplayPerceptionPlannerMatchTheOfflinePipeline) {
  test::OutputCollector out(domain_, partition_);
  auto perception = startPerception();
  auto planner = startPlanner();
  ASSERT_TRUE(out.spinUntil(
      [&] { return out.lastStatus("srq_perception") && out.lastStatus("srq_planner"); },
      kServiceTimeout))
      << perception->log() << planner->log();

  auto replay = start(SRQ_REPLAY_BIN,
                      {"--recording", test::kAv2Recording, "--rate", "5", "--domain-id",
                       std::to_string(domain_), "--partition", partition_, "--wait-readers", "1"},
                      "replay.log");
  ASSERT_TRUE(out.spinUntil(
      [&] {
        return out.risk.size() >= 2 && out.visibility.size() >= 2 && out.heatmaps.size() >= 2 &&
               out.profiles.size() >= 2;
      },
      kServiceTimeout))
      << "risk " << out.risk.size() << ", visibility " << out.visibility.size() << ", profiles "
      << out.profiles.size() << "\n"
      << perception->log() << planner->log() << replay->log();
  ASSERT_TRUE(replay->waitExit(30s));
  EXPECT_EQ(replay->exitStatus(), 0) << replay->log();

  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  const std::vector<services::FrameOutput> expected = offlineOutputs(cfg);
  ASSERT_EQ(expected.size(), 2U);
  const LaneMap lanes = services::loadSceneLaneMap(cfg.scene->lane_map);
  const Route route = Route::build(lanes, cfg.scene->route);
  const int w = static_cast<int>(
      std::lround(cfg.srq.mapping.visibility.size_x_m / cfg.srq.mapping.visibility.resolution_m));
  for (const services::FrameOutput& e : expected) {
    SCOPED_TRACE("frame " + std::to_string(e.stamp_s));
    const test::ReceivedGrid* vis = byStamp(out.visibility, e.stamp_s);
    const test::ReceivedImage* risk = byStamp(out.risk, e.stamp_s);
    const test::ReceivedImage* heat = byStamp(out.heatmaps, e.stamp_s);
    const test::ReceivedProfile* prof = byStamp(out.profiles, e.stamp_s);
    ASSERT_TRUE(vis && risk && heat && prof);

    // Geometry: 100 m x 100 m at 0.2 m -> 500 x 500 cells (srq.yaml mapping.visibility).
    EXPECT_EQ(vis->geometry.width, w);
    EXPECT_FLOAT_EQ(vis->resolution, static_cast<float>(cfg.srq.mapping.visibility.resolution_m));
    EXPECT_EQ(vis->geometry.origin_m, e.visibility.geometry.origin_m);
    EXPECT_EQ(vis->grid.cells, e.visibility.cells);  // exact: same inputs, same code

    EXPECT_EQ(risk->image.encoding, "32FC1");
    EXPECT_EQ(risk->image.width, static_cast<std::uint32_t>(vis->geometry.width));
    EXPECT_EQ(risk->image.height, static_cast<std::uint32_t>(vis->geometry.height));
    EXPECT_EQ(risk->image.step, 4U * risk->image.width);
    EXPECT_EQ(risk->image.data.size(),
              static_cast<std::size_t>(risk->image.step) * risk->image.height);
    EXPECT_EQ(heat->image.encoding, "rgb8");
    EXPECT_EQ(heat->image.step, 3U * heat->image.width);
    EXPECT_EQ(heat->image.data.size(),
              static_cast<std::size_t>(heat->image.step) * heat->image.height);
    // The heatmap equals the offline render of the same frame, byte for byte: the service paints
    // the RiskMap in its publisher thread and renders it as below (1 px per cell, a marker per
    // limited cluster).
    {
      services::HeatmapOptions opts;
      opts.pixels_per_cell = 1;
      services::HeatmapOverlay overlay;
      for (const planning::RiskCluster& c : e.limits.clusters) {
        if (c.hasLimit()) {
          overlay.speed_limits.emplace_back(c.weighted_s_m, c.v_limit_mps);
        }
      }
      int hw = 0;
      int hh = 0;
      const std::vector<std::uint8_t> want = services::renderHeatmapRgb(
          e.visibility, e.risk_map, e.risk, lanes, route, e.ego, overlay, opts, &hw, &hh);
      EXPECT_EQ(heat->image.width, static_cast<std::uint32_t>(hw));
      EXPECT_EQ(heat->image.height, static_cast<std::uint32_t>(hh));
      EXPECT_TRUE(heat->image.data == want) << "heatmap bytes differ from the offline render";
    }

    // The risk image equals the offline RiskMap. Tolerance: 1e-6 absolute (float32 values; the
    // same code on the same inputs gives identical bits, the tolerance only guards libm noise).
    ImageMessage img = risk->image;
    const FloatGrid got = fromRiskImage(img.view(), vis->geometry);
    ASSERT_EQ(got.values.size(), e.risk_map.values.size());
    double max_diff = 0.0;
    for (std::size_t i = 0; i < got.values.size(); ++i) {
      max_diff = std::max(max_diff, std::abs(double(got.values[i]) - e.risk_map.values[i]));
    }
    EXPECT_LE(max_diff, 1e-6);
    const auto risky = std::count_if(e.risk_map.values.begin(), e.risk_map.values.end(),
                                     [](float v) { return v > 0.0F; });
    EXPECT_GT(risky, 0) << "the sample route passes occlusion: some risk is expected";

    // The planner's profile equals the pipeline's plan for that frame.
    ASSERT_EQ(prof->profile.v_mps.size(), e.profile.v_mps.size());
    for (std::size_t k = 0; k < e.profile.v_mps.size(); ++k) {
      EXPECT_NEAR(prof->profile.v_mps[k], e.profile.v_mps[k], 1e-9);
      EXPECT_NEAR(prof->profile.s_m[k], e.profile.s_m[k], 1e-9);
    }
    EXPECT_EQ(prof->profile.summary.status, e.profile.summary.status);
  }

  // SIGINT and SIGTERM end the services cleanly (exit status 0).
  EXPECT_EQ(perception->terminate(SIGINT, 20s), 0) << perception->log();
  EXPECT_EQ(planner->terminate(SIGTERM, 20s), 0) << planner->log();
}

// The planner on the risk map: perception publishes no rt/speed_limits, the planner samples
// rt/occlusion_risk/grid along its route (docs/route_sampling.md), publishes the limits there
// itself and plans. Every frame gets limits and a profile, equal to the offline FramePipeline's:
// the pipeline's limits are sampled from the same class layers by the same chain
// (planning::riskMapLimits / planFromLimits), the GridMap carries the float32 cells bit for bit
// and the stop point as the position the pipeline samples with, and the sample's route lies inside
// the raster. So both are compared exactly (measured: 0 m/s on both frames; before the pipeline
// sampled its own map, 0.045 m/s for the limits and 0.025 m/s for the plan).
TEST_F(DdsServices, PlannerOnTheRiskMapMatchesTheOfflinePipeline) {
  config_ = test::writeServiceConfig(dir_, domain_, partition_,
                                     "  publish_speed_limits: false\n"
                                     "  planner_input: risk_map\n");
  test::OutputCollector out(domain_, partition_);
  auto perception = startPerception();
  auto planner = startPlanner();
  ASSERT_TRUE(out.spinUntil(
      [&] { return out.lastStatus("srq_perception") && out.lastStatus("srq_planner"); },
      kServiceTimeout))
      << perception->log() << planner->log();
  auto replay = start(SRQ_REPLAY_BIN,
                      {"--recording", test::kAv2Recording, "--rate", "5", "--domain-id",
                       std::to_string(domain_), "--partition", partition_, "--wait-readers", "1"},
                      "replay.log");
  ASSERT_TRUE(out.spinUntil([&] { return out.profiles.size() >= 2 && out.limits.size() >= 2; },
                            kServiceTimeout))
      << "limits " << out.limits.size() << ", profiles " << out.profiles.size() << "\n"
      << perception->log() << planner->log() << replay->log();
  ASSERT_TRUE(replay->waitExit(30s));
  out.spinOnce(500ms);  // a second limits message per stamp would be perception's

  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  const std::vector<services::FrameOutput> expected = offlineOutputs(cfg);
  ASSERT_EQ(expected.size(), 2U);
  EXPECT_EQ(out.limits.size(), 2U) << "only the planner publishes rt/speed_limits";
  for (const services::FrameOutput& e : expected) {
    SCOPED_TRACE("frame " + std::to_string(e.stamp_s));
    const StampedLimits* lim = nullptr;
    for (const StampedLimits& l : out.limits) {
      if (test::sameStamp(l.header.stamp_s, e.stamp_s)) {
        lim = &l;
      }
    }
    const test::ReceivedProfile* prof = byStamp(out.profiles, e.stamp_s);
    ASSERT_TRUE(lim && prof);
    EXPECT_NEAR(lim->ego_s_m, e.ego_route_s_m, 1e-9);
    // The message carries the clusters with a limit.
    ASSERT_EQ(lim->limits.clusters.size(), static_cast<std::size_t>(std::count_if(
                                               e.limits.clusters.begin(), e.limits.clusters.end(),
                                               [](const auto& c) { return c.hasLimit(); })));
    EXPECT_EQ(lim->limits.stop_s_m.has_value(), e.limits.stop_s_m.has_value());
    double max_dl = 0.0;
    for (double s = e.limits.s_m.front(); s <= e.limits.s_m.back(); s += 0.1) {
      max_dl = std::max(max_dl, std::abs(lim->limits.vLimitAt(s) - e.limits.vLimitAt(s)));
    }
    EXPECT_EQ(max_dl, 0.0);
    ASSERT_EQ(prof->profile.v_mps.size(), e.profile.v_mps.size());
    double max_dv = 0.0;
    for (std::size_t k = 0; k < e.profile.v_mps.size(); ++k) {
      max_dv = std::max(max_dv, std::abs(prof->profile.v_mps[k] - e.profile.v_mps[k]));
    }
    EXPECT_EQ(max_dv, 0.0);
    EXPECT_TRUE(prof->profile.summary.usable);
    std::printf("frame %.3f: limits max diff %.3g m/s, profile max diff %.3g m/s\n", e.stamp_s,
                max_dl, max_dv);
  }
  const test::ReceivedStatus* s = out.lastStatus("srq_planner");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->rejected, 0U) << planner->log();
  EXPECT_EQ(perception->terminate(SIGINT, 20s), 0) << perception->log();
  EXPECT_EQ(planner->terminate(SIGTERM, 20s), 0) << planner->log();
}

// Hand-made maps from this process to a planner on the risk map: each malformed map (wrong frame,
// NaN, negative, route outside it, stale) is rejected with one line naming what is wrong,
// counted, and answered with the conservative limit (the lowest v_occ_min, 2 m/s), not the
// road speed; good maps before and after give the road and curvature limit; a frame the
// producer did not assess gives a stop.
TEST_F(DdsServices, PlannerRejectsMalformedRiskMapsAndPlansTheConservativeLimit) {
  // A producer of its own publishes whole maps: the planner reads them on the topic it is given.
  config_ = test::writeServiceConfig(dir_, domain_, partition_,
                                     "  planner_input: risk_map\n"
                                     "  risk_map_topic: rt/occlusion_risk/grid\n");
  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  const services::RecordingFrame& f = rec.frames.front();
  const double v_min = std::min(cfg.srq.speed_limits.vehicle.v_occ_min_mps,
                                cfg.srq.speed_limits.pedestrian.v_occ_min_mps);

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  Topic<msg::GridMap> t_grid(p, topics::kGridMap);
  Topic<msg::RiskMapStop> t_stop(p, topics::kRiskMapStop);
  Writer<msg::EgoState> w_ego(p, t_ego, topics::qosFor(topics::kEgoState, 10, partition_));
  Writer<msg::GridMap> w_grid(p, t_grid, topics::qosFor(topics::kGridMap, 10, partition_));
  Writer<msg::RiskMapStop> w_stop(p, t_stop, topics::qosFor(topics::kRiskMapStop, 10, partition_));
  auto planner = startPlanner();
  ASSERT_TRUE(w_grid.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(w_stop.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(w_ego.waitForReaders(1, kServiceTimeout)) << planner->log();
  auto ego = [&](double stamp) {
    StampedEgoState e;
    e.stamp_s = stamp;
    e.pose_map = f.ego_pose_map;
    e.speed_mps = f.speed_mps;
    EgoStateMessage em = toEgoStateMessage(e, "map");
    w_ego.write(em.view());
  };
  ASSERT_TRUE(test::waitUntilHeard(
      out, "srq_planner", [&](int k) { ego(99.5 + 0.001 * k); }, kServiceTimeout))
      << planner->log();

  // A risk-free map of 100 m x 100 m at 0.2 m around the ego: the route is inside it.
  const Position2d ego_xy = f.ego_pose_map.translation().head<2>();
  const GridGeometry g = GridGeometry::centeredOn(ego_xy, 100.0, 100.0, 0.2);
  const VisibilityGrid vis = VisibilityGrid::filled(g, CellState::kVisible);
  const FloatGrid zero = FloatGrid::zeros(g);
  auto publish = [&](double stamp, const std::function<void(GridMapMessage&)>& spoil,
                     bool assessed = true, const GridGeometry* geometry = nullptr) {
    ego(stamp);
    RiskMapStopMessage stop;
    stop.header = {stamp, "map"};
    stop.assessed = assessed;
    w_stop.write(stop.view());
    const GridGeometry& gg = geometry != nullptr ? *geometry : g;
    const VisibilityGrid v = VisibilityGrid::filled(gg, CellState::kVisible);
    const FloatGrid z = FloatGrid::zeros(gg);
    GridMapMessage m = toGridMap(v, z, {stamp, "map"}, &z, &z);
    if (spoil) {
      spoil(m);
    }
    w_grid.write(m.view());
  };
  auto limitsAt = [&](double stamp) -> const StampedLimits* {
    for (const StampedLimits& l : out.limits) {
      if (test::sameStamp(l.header.stamp_s, stamp)) {
        return &l;
      }
    }
    return nullptr;
  };
  auto waitLimits = [&](double stamp) {
    return out.spinUntil([&] { return limitsAt(stamp) != nullptr; }, kServiceTimeout);
  };

  publish(100.0, nullptr);
  ASSERT_TRUE(waitLimits(100.0)) << planner->log();
  const GridGeometry small = GridGeometry::centeredOn(ego_xy, 10.0, 10.0, 0.2);
  // One at a time: the planner takes all ego states before the maps of a batch, so an ego state
  // published ahead would make the maps before it stale.
  publish(100.1, [](GridMapMessage& m) { m.header.frame_id = "odom"; });
  ASSERT_TRUE(waitLimits(100.1)) << planner->log();
  publish(100.2, [](GridMapMessage& m) {
    m.data[3][12345] = std::numeric_limits<float>::quiet_NaN();  // vehicle_risk
  });
  ASSERT_TRUE(waitLimits(100.2)) << planner->log();
  publish(100.3, [](GridMapMessage& m) { m.data[4][777] = -1.0F; });  // pedestrian_risk
  ASSERT_TRUE(waitLimits(100.3)) << planner->log();
  publish(100.4, nullptr, true, &small);  // the route leaves it
  ASSERT_TRUE(waitLimits(100.4)) << planner->log();
  ego(100.5);
  ego(102.0);  // the map of 100.5 is now 1.5 s behind the newest input (max_lag_s 1)
  {
    RiskMapStopMessage stop;
    stop.header = {100.5, "map"};
    w_stop.write(stop.view());
    GridMapMessage m = toGridMap(vis, zero, {100.5, "map"}, &zero, &zero);
    w_grid.write(m.view());
  }
  ASSERT_TRUE(waitLimits(100.5)) << planner->log();
  publish(102.1, nullptr);
  ASSERT_TRUE(waitLimits(102.1)) << planner->log();
  publish(102.2, nullptr, false);  // the producer did not assess this frame
  ASSERT_TRUE(waitLimits(102.2)) << planner->log();
  ASSERT_TRUE(out.spinUntil(
      [&] {
        const auto* s = out.lastStatus("srq_planner");
        return s && s->published >= 8;
      },
      kServiceTimeout))
      << planner->log();

  auto atEgo = [&](double t) {
    const StampedLimits* l = limitsAt(t);
    return l->limits.vLimitAt(l->ego_s_m);
  };
  for (double t : {100.0, 102.1}) {
    EXPECT_GT(atEgo(t), v_min + 1.0) << t << ": a risk-free map gives the road/curvature limit";
  }
  for (double t : {100.1, 100.2, 100.3, 100.4, 100.5}) {
    EXPECT_NEAR(atEgo(t), v_min, 1e-9) << t;
    const StampedLimits* l = limitsAt(t);
    EXPECT_LE(l->limits.minOver(l->ego_s_m, l->ego_s_m + 100.0), v_min) << t;
  }
  EXPECT_EQ(atEgo(102.2), 0.0);
  const test::ReceivedStatus* s = out.lastStatus("srq_planner");
  EXPECT_EQ(s->rejected, 5U) << planner->log();
  EXPECT_EQ(s->failed, 0U);
  EXPECT_EQ(s->published, 8U);
  EXPECT_EQ(planner->terminate(SIGTERM, 20s), 0);
  const std::string log = planner->log();
  EXPECT_EQ(test::countOf(log, "GridMap.header.frame_id: 'odom'"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "vehicle_risk: cell"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "pedestrian_risk: cell"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "outside the grid"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "is stale"), 1U) << log;
}

// A hand-made map from this process with one vehicle-risk blob of 100 m^2/s on the route, over
// the ten route samples s_k .. s_k+9 ahead of the ego (0.5 m apart, cells whose centre projects
// within half a sample of them, up to 2 m either side): r_c = 10 x 100 x 0.5 m = 500 m^3/s, so the
// law gives v_c = 8.33 + (2.0 - 8.33) (500 - 50) / (1000 - 50) = 5.3316 m/s in force from the
// lead-in p_c - (1 s v_c + 2 m) to the blob's last sample, and the plan keeps under it there.
TEST_F(DdsServices, PlannerSlowsBeforeARiskBlobAsTheLawPredicts) {
  // A producer of its own publishes whole maps: the planner reads them on the topic it is given.
  config_ = test::writeServiceConfig(dir_, domain_, partition_,
                                     "  planner_input: risk_map\n"
                                     "  risk_map_topic: rt/occlusion_risk/grid\n");
  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  const services::RecordingFrame& f = rec.frames.front();
  const LaneMap lanes = services::loadSceneLaneMap(cfg.scene->lane_map);
  const Route route = Route::build(lanes, cfg.scene->route);
  StampedEgoState e;
  e.stamp_s = 100.0;
  e.pose_map = f.ego_pose_map;
  e.speed_mps = f.speed_mps;
  const double ego_s = route.projectEgo(makeFrameInput(*cfg.scene, {}, e).ego.position_m).s_m;
  const double step = cfg.srq.risk.route_step_m;
  const auto k0 = static_cast<int>(std::ceil(ego_s / step)) + 10;
  const double s_first = k0 * step;
  const double s_last = (k0 + 9) * step;
  ASSERT_LT(s_last + 5.0, route.length_m());

  const Position2d ego_xy = f.ego_pose_map.translation().head<2>();
  const GridGeometry g = GridGeometry::centeredOn(ego_xy, 100.0, 100.0, 0.2);
  FloatGrid veh = FloatGrid::zeros(g);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const FrenetPoint p = route.path().project(g.cellCenter({x, y}));
      if (p.s_m > s_first - 0.5 * step && p.s_m < s_last + 0.5 * step && std::abs(p.d_m) < 2.0) {
        veh.at({x, y}) = 100.0F;
      }
    }
  }
  const FloatGrid zero = FloatGrid::zeros(g);
  const VisibilityGrid vis = VisibilityGrid::filled(g, CellState::kOccluded);

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  Topic<msg::GridMap> t_grid(p, topics::kGridMap);
  Topic<msg::RiskMapStop> t_stop(p, topics::kRiskMapStop);
  Writer<msg::EgoState> w_ego(p, t_ego, topics::qosFor(topics::kEgoState, 10, partition_));
  Writer<msg::GridMap> w_grid(p, t_grid, topics::qosFor(topics::kGridMap, 10, partition_));
  Writer<msg::RiskMapStop> w_stop(p, t_stop, topics::qosFor(topics::kRiskMapStop, 10, partition_));
  auto planner = startPlanner();
  ASSERT_TRUE(w_grid.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(w_stop.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(test::waitUntilHeard(
      out, "srq_planner",
      [&](int) {
        EgoStateMessage em = toEgoStateMessage(e, "map");
        w_ego.write(em.view());
      },
      kServiceTimeout))
      << planner->log();
  RiskMapStopMessage stop;
  stop.header = {100.0, "map"};
  w_stop.write(stop.view());
  GridMapMessage m = toGridMap(vis, veh, {100.0, "map"}, &veh, &zero);
  w_grid.write(m.view());
  ASSERT_TRUE(
      out.spinUntil([&] { return !out.limits.empty() && !out.profiles.empty(); }, kServiceTimeout))
      << planner->log();

  const StampedLimits& l = out.limits.front();
  ASSERT_EQ(l.limits.clusters.size(), 1U) << planner->log();
  const planning::RiskCluster& c = l.limits.clusters.front();
  const double v_c = 8.33 + (2.0 - 8.33) * (500.0 - 50.0) / (1000.0 - 50.0);
  const double p_c = 0.5 * (s_first + s_last);
  EXPECT_NEAR(c.total_risk, 500.0, 1e-3);
  EXPECT_NEAR(c.v_limit_mps, v_c, 1e-6);
  EXPECT_NEAR(c.apply_begin_m, p_c - (1.0 * v_c + 2.0), 1e-6);
  EXPECT_NEAR(c.apply_end_m, s_last, 1e-9);
  const planning::SpeedProfile& prof = out.profiles.front().profile;
  ASSERT_TRUE(prof.summary.usable);
  bool reached = false;
  for (std::size_t k = 0; k < prof.s_m.size(); ++k) {
    if (prof.s_m[k] >= c.apply_begin_m && prof.s_m[k] <= c.apply_end_m) {
      EXPECT_LE(prof.v_mps[k], v_c + 0.05) << "s " << prof.s_m[k];
      reached = true;
    }
  }
  EXPECT_TRUE(reached) << "the plan reaches the blob's range";
  EXPECT_EQ(planner->terminate(SIGTERM, 20s), 0);
}

// Publishing from the test: one good frame, four bad inputs, one good frame.
TEST_F(DdsServices, MalformedInputsAreRejectedCountedAndTheNextGoodFrameIsServed) {
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  const services::RecordingFrame& f = rec.frames.front();
  const srq::PointCloud cloud = f.loadCloud();

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::PointCloud2> t_points(p, topics::kPoints);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  Writer<msg::PointCloud2> w_points(p, t_points, topics::qosFor(topics::kPoints, 10, partition_));
  Writer<msg::EgoState> w_ego(p, t_ego, topics::qosFor(topics::kEgoState, 10, partition_));
  auto perception = startPerception();
  ASSERT_TRUE(w_points.waitForReaders(1, kServiceTimeout)) << perception->log();
  ASSERT_TRUE(w_ego.waitForReaders(1, kServiceTimeout)) << perception->log();
  // Ego states long before the frames (accepted, never paired with a cloud).
  ASSERT_TRUE(test::waitUntilHeard(
      out, "srq_perception",
      [&](int k) {
        StampedEgoState ego;
        ego.stamp_s = 99.5 + 0.001 * k;
        ego.pose_map = f.ego_pose_map;
        EgoStateMessage em = toEgoStateMessage(ego, "map");
        w_ego.write(em.view());
      },
      kServiceTimeout))
      << perception->log();

  auto publish = [&](double stamp, const std::function<void(PointCloud2Message&)>& spoil_cloud,
                     const std::function<void(EgoStateMessage&)>& spoil_ego) {
    StampedEgoState ego;
    ego.stamp_s = stamp;
    ego.pose_map = f.ego_pose_map;
    ego.speed_mps = f.speed_mps;
    EgoStateMessage em = toEgoStateMessage(ego, "map");
    if (spoil_ego) {
      spoil_ego(em);
    }
    w_ego.write(em.view());
    if (spoil_cloud) {
      PointCloud2Message cm = toPointCloud2(cloud, {stamp, "base_link"});
      spoil_cloud(cm);
      w_points.write(cm.view());
    }
  };
  auto good = [](PointCloud2Message&) {};

  publish(100.0, good, nullptr);
  ASSERT_TRUE(out.spinUntil([&] { return byStamp(out.risk, 100.0) != nullptr; }, kServiceTimeout))
      << perception->log();

  publish(
      100.1, [](PointCloud2Message& m) { m.row_step -= 4; }, nullptr);  // sizes do not add up
  publish(
      100.2, [](PointCloud2Message& m) { m.fields[2].name = "height"; }, nullptr);  // no z
  publish(100.3, nullptr,
          [](EgoStateMessage& m) { m.x_m = std::numeric_limits<double>::quiet_NaN(); });
  publish(99.0, good, nullptr);  // out of order (ego 99.0 too: stale, both rejected)
  publish(100.5, good, nullptr);

  ASSERT_TRUE(out.spinUntil([&] { return byStamp(out.risk, 100.5) != nullptr; }, kServiceTimeout))
      << perception->log();
  ASSERT_TRUE(out.spinUntil(
      [&] {
        const auto* s = out.lastStatus("srq_perception");
        return s && s->published >= 2;
      },
      kServiceTimeout));
  const test::ReceivedStatus* s = out.lastStatus("srq_perception");
  // Rejected: cloud 100.1 (row_step), cloud 100.2 (no z), ego 100.3 (NaN x), ego 99.0 (out of
  // order) and cloud 99.0 (out of order).
  EXPECT_EQ(s->rejected, 5U) << perception->log();
  EXPECT_EQ(s->published, 2U);
  EXPECT_EQ(s->failed, 0U);
  EXPECT_EQ(byStamp(out.risk, 100.1), nullptr);
  EXPECT_EQ(byStamp(out.risk, 99.0), nullptr);

  EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0);
  // One log line per rejection, naming the field.
  const std::string log = perception->log();
  EXPECT_EQ(test::countOf(log, "PointCloud2.row_step"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "no field named 'z'"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "EgoState.pose.position.x"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "out of order"), 2U) << log;
}

// A ROS 2 lidar driver and localisation publish with the sensor-data profile (BEST_EFFORT,
// KEEP_LAST 5, VOLATILE): the perception service matches them and publishes every output.
TEST_F(DdsServices, BestEffortSensorWritersDriveThePerceptionService) {
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  const services::RecordingFrame& f = rec.frames.front();
  const srq::PointCloud cloud = f.loadCloud();

  // The service's own default: sensors read best effort, as a ROS 2 sensor-data writer needs.
  config_ =
      test::writeServiceConfig(dir_, domain_, partition_, "  sensor_reliability: best_effort\n");
  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::PointCloud2> t_points(p, topics::kPoints);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  const Qos sensor = Qos::sensorData(5).partition(partition_);
  Writer<msg::PointCloud2> w_points(p, t_points, sensor);
  Writer<msg::EgoState> w_ego(p, t_ego, sensor);
  auto perception = startPerception();
  ASSERT_TRUE(w_points.waitForReaders(1, kServiceTimeout)) << perception->log();
  ASSERT_TRUE(w_ego.waitForReaders(1, kServiceTimeout)) << perception->log();

  // Best effort may drop a sample: resend the frame (new stamps) until its outputs come.
  double stamp = 200.0;
  ASSERT_TRUE(out.spinUntil(
      [&] {
        if (!out.limits.empty() && !out.risk.empty() && !out.visibility.empty()) {
          return true;
        }
        stamp += 0.1;
        StampedEgoState ego;
        ego.stamp_s = stamp;
        ego.pose_map = f.ego_pose_map;
        ego.speed_mps = f.speed_mps;
        EgoStateMessage em = toEgoStateMessage(ego, "map");
        w_ego.write(em.view());
        PointCloud2Message cm = toPointCloud2(cloud, {stamp, "base_link"});
        w_points.write(cm.view());
        out.spinOnce(500ms);
        return false;
      },
      kServiceTimeout))
      << perception->log();
  EXPECT_GT(out.limits.front().header.stamp_s, 200.0);
  EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0) << perception->log();
}

// With `ego_input: odometry` the perception service takes its ego pose from nav_msgs/Odometry
// (BEST_EFFORT, as a localisation stack publishes it). Odometry in the wrong frame, of the wrong
// body, or with a NaN pose is rejected with one log line naming the field, counted, and the next
// good frame is served.
TEST_F(DdsServices, OdometryEgoInputDrivesPerceptionAndMalformedOdometryIsRejected) {
  // Sensors read best effort, as the service's default: the writers here are sensor-data ones.
  config_ = test::writeServiceConfig(dir_, domain_, partition_,
                                     "  ego_input: odometry\n  sensor_reliability: best_effort\n");
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  const services::RecordingFrame& f = rec.frames.front();
  const srq::PointCloud cloud = f.loadCloud();

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::PointCloud2> t_points(p, topics::kPoints);
  Topic<msg::Odometry> t_odom(p, "rt/localization/kinematic_state");
  const Qos sensor = Qos::sensorData(5).partition(partition_);
  Writer<msg::PointCloud2> w_points(p, t_points, sensor);
  Writer<msg::Odometry> w_odom(p, t_odom, sensor);
  auto perception = startPerception();
  ASSERT_TRUE(w_points.waitForReaders(1, kServiceTimeout)) << perception->log();
  ASSERT_TRUE(w_odom.waitForReaders(1, kServiceTimeout)) << perception->log();

  const Eigen::Quaterniond q(f.ego_pose_map.linear());
  auto odometry = [&](double stamp) {
    OdometryMessage m;
    m.header = {stamp, "map"};
    m.child_frame_id = "base_link";
    const Eigen::Vector3d t = f.ego_pose_map.translation();
    m.x_m = t.x();
    m.y_m = t.y();
    m.z_m = t.z();
    m.qx = q.x();
    m.qy = q.y();
    m.qz = q.z();
    m.qw = q.w();
    m.vx_mps = f.speed_mps;
    return m;
  };
  // Best effort: a frame whose sample was lost is replaced by the next one. The next frame goes
  // out only after 5 s without an output, so a slow (sanitized) service builds no backlog that
  // the stamps of the second phase, 1 s ahead, would make stale.
  double stamp = 300.0;
  std::uint64_t frames_written = 0;
  auto serveGoodFrame = [&] {
    const std::size_t before = out.limits.size();
    return out.spinUntil(
        [&] {
          if (out.limits.size() > before) {
            return true;
          }
          stamp += 0.1;
          OdometryMessage om = odometry(stamp);
          w_odom.write(om.view());
          PointCloud2Message cm = toPointCloud2(cloud, {stamp, "base_link"});
          w_points.write(cm.view());
          ++frames_written;
          return out.spinUntil([&] { return out.limits.size() > before; }, 5s);
        },
        kServiceTimeout);
  };
  ASSERT_TRUE(serveGoodFrame()) << perception->log();
  // Every sample written so far taken (or lost) before the malformed ones follow.
  out.spinUntil(
      [&] {
        const auto* st = out.lastStatus("srq_perception");
        return st != nullptr && st->received >= 2 * frames_written;
      },
      10s);
  ASSERT_TRUE(out.spinUntil([&] { return out.lastStatus("srq_perception") != nullptr; }, 10s));
  const std::uint64_t rejected_before = out.lastStatus("srq_perception")->rejected;
  const std::uint64_t published_before = out.limits.size();

  OdometryMessage wrong_frame = odometry(stamp + 1.0);
  wrong_frame.header.frame_id = "odom";
  w_odom.write(wrong_frame.view());
  OdometryMessage wrong_child = odometry(stamp + 1.1);
  wrong_child.child_frame_id = "lidar";
  w_odom.write(wrong_child.view());
  OdometryMessage nan_pose = odometry(stamp + 1.2);
  nan_pose.x_m = std::numeric_limits<double>::quiet_NaN();
  w_odom.write(nan_pose.view());
  stamp += 1.2;
  ASSERT_TRUE(serveGoodFrame()) << perception->log();
  ASSERT_TRUE(out.spinUntil(
      [&] {
        const auto* s = out.lastStatus("srq_perception");
        return s && s->rejected >= rejected_before + 3 && s->published >= out.limits.size();
      },
      30s))
      << perception->log();
  const test::ReceivedStatus* s = out.lastStatus("srq_perception");
  EXPECT_EQ(s->rejected, rejected_before + 3) << perception->log();
  EXPECT_EQ(s->failed, 0U);
  EXPECT_GT(out.limits.size(), published_before);
  EXPECT_NE(s->last_rejection.find("Odometry.pose.pose.position.x"), std::string::npos)
      << s->last_rejection;

  EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0);
  const std::string log = perception->log();
  EXPECT_EQ(test::countOf(log, "Odometry.header.frame_id: 'odom'"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "Odometry.child_frame_id: 'lidar'"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "Odometry.pose.pose.position.x"), 1U) << log;
}

// The route at run time (rt/srq/route, TRANSIENT_LOCAL + RELIABLE): a route published before the
// service starts reaches it; a new route replaces the old one from the next frame; an invalid one
// (unknown lane, not a successor) is rejected with one log line, counted, and the old one stays.
// The routes are told apart by registration: the recording's route without its first three lanes
// starts 12.8 m ahead of the ego, so its frames are misregistered (see the test below).
TEST_F(DdsServices, RouteAtRunTimeReplacesTheOldOneAndInvalidRoutesAreRejected) {
  const std::vector<std::int64_t> full = {38114426, 38114349, 38114428, 38114332, 38109824};
  const std::vector<std::int64_t> ahead = {38114332, 38109824};
  const services::Recording rec = services::loadRecording(test::kAv2Recording);
  ASSERT_EQ(rec.route, full);
  const services::RecordingFrame& f = rec.frames.front();
  const srq::PointCloud cloud = f.loadCloud();

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::Route> t_route(p, topics::kRoute);
  Topic<msg::PointCloud2> t_points(p, topics::kPoints);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  Writer<msg::Route> w_route(p, t_route, topics::qosFor(topics::kRoute, 10, partition_));
  Writer<msg::PointCloud2> w_points(p, t_points, topics::qosFor(topics::kPoints, 10, partition_));
  Writer<msg::EgoState> w_ego(p, t_ego, topics::qosFor(topics::kEgoState, 10, partition_));
  auto sendRoute = [&](const std::vector<std::int64_t>& ids) {
    RouteMessage m;
    m.header = {1.0, "map"};
    m.lane_ids = ids;
    w_route.write(m.view());
  };
  sendRoute(ahead);  // before the service exists: kept for it by TRANSIENT_LOCAL

  auto perception = startPerception();
  // The route and at least one probe ego state heard (the probes are long before the frames).
  ASSERT_TRUE(test::waitUntilHeard(
      out, "srq_perception",
      [&](int k) {
        StampedEgoState ego;
        ego.stamp_s = 50.0 + 0.001 * k;
        ego.pose_map = f.ego_pose_map;
        EgoStateMessage em = toEgoStateMessage(ego, "map");
        w_ego.write(em.view());
      },
      kServiceTimeout, 2))
      << perception->log();
  auto frame = [&](double stamp) {
    StampedEgoState ego;
    ego.stamp_s = stamp;
    ego.pose_map = f.ego_pose_map;
    ego.speed_mps = f.speed_mps;
    EgoStateMessage em = toEgoStateMessage(ego, "map");
    w_ego.write(em.view());
    PointCloud2Message cm = toPointCloud2(cloud, {stamp, "base_link"});
    w_points.write(cm.view());
    return out.spinUntil(
        [&] {
          return std::ranges::any_of(out.limits, [&](const StampedLimits& l) {
            return test::sameStamp(l.header.stamp_s, stamp);
          });
        },
        kServiceTimeout);
  };
  auto status = [&] { return *out.lastStatus("srq_perception"); };
  auto waitReceived = [&](std::uint64_t n) {
    return out.spinUntil([&] { return status().received >= n; }, kServiceTimeout);
  };

  ASSERT_TRUE(frame(100.0)) << perception->log();
  ASSERT_TRUE(out.spinUntil([&] { return status().published >= 1; }, kServiceTimeout));
  EXPECT_EQ(status().misregistered, 1U) << "the late-joining service did not get the route";
  EXPECT_EQ(out.limits.back().limits.vLimitAt(out.limits.back().ego_s_m), 0.0);

  std::uint64_t received = status().received;
  sendRoute(full);
  ASSERT_TRUE(waitReceived(received + 1));
  ASSERT_TRUE(frame(100.1)) << perception->log();
  ASSERT_TRUE(out.spinUntil([&] { return status().published >= 2; }, kServiceTimeout));
  EXPECT_EQ(status().misregistered, 1U) << "frame 100.1 still ran on the old route";
  EXPECT_GT(out.limits.back().limits.vLimitAt(out.limits.back().ego_s_m), 0.0);

  const std::uint64_t rejected = status().rejected;
  received = status().received;
  sendRoute({38114426, 12345});     // unknown lane id
  sendRoute({38114426, 38109824});  // 38109824 is no successor of 38114426
  ASSERT_TRUE(waitReceived(received + 2));
  ASSERT_TRUE(frame(100.2)) << perception->log();
  ASSERT_TRUE(out.spinUntil([&] { return status().published >= 3; }, kServiceTimeout));
  EXPECT_EQ(status().rejected, rejected + 2);
  EXPECT_EQ(status().misregistered, 1U) << "the old route did not stay";
  EXPECT_GT(out.limits.back().limits.vLimitAt(out.limits.back().ego_s_m), 0.0);
  EXPECT_NE(status().last_rejection.find("Route.lane_ids"), std::string::npos)
      << status().last_rejection;

  EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0);
  const std::string log = perception->log();
  EXPECT_EQ(test::countOf(log, "rejected rt/srq/route: Route.lane_ids"), 2U) << log;
  EXPECT_EQ(test::countOf(log, "12345"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "route replaced"), 2U) << log;
}

// Limits published by the test; the planner is killed (SIGKILL, a crash) and restarted.
TEST_F(DdsServices, PlannerResumesWithTheNextLimitsAfterARestart) {
  // Limits without a route: a risk cluster at s 30..34 m (see convert_planning_test).
  std::vector<double> s;
  std::vector<double> r;
  for (int k = 0; k <= 120; ++k) {
    s.push_back(0.5 * k);
    r.push_back(s.back() >= 30.0 && s.back() <= 34.0 ? 10.0 : 0.0);
  }
  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  const planning::SpeedLimitProfile limits =
      planning::computeSpeedLimits(s, r, std::nullopt, nullptr, cfg.srq.speed_limits);

  test::OutputCollector out(domain_, partition_);
  Participant p(domain_);
  Topic<msg::SpeedLimits> t_limits(p, topics::kSpeedLimits);
  Topic<msg::EgoState> t_ego(p, topics::kEgoState);
  Writer<msg::SpeedLimits> w_limits(p, t_limits,
                                    topics::qosFor(topics::kSpeedLimits, 10, partition_));
  Writer<msg::EgoState> w_ego(p, t_ego, topics::qosFor(topics::kEgoState, 10, partition_));
  auto publish = [&](double stamp, double ego_s, double v) {
    StampedEgoState ego;
    ego.stamp_s = stamp;
    ego.speed_mps = v;
    EgoStateMessage em = toEgoStateMessage(ego, "map");
    w_ego.write(em.view());
    SpeedLimitsMessage lm = toSpeedLimits(limits, ego_s, {stamp, "map"});
    w_limits.write(lm.view());
  };

  auto planner = startPlanner("planner1.log");
  ASSERT_TRUE(w_limits.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(w_ego.waitForReaders(1, kServiceTimeout)) << planner->log();
  ASSERT_TRUE(test::waitUntilHeard(
      out, "srq_planner",
      [&](int k) {
        StampedEgoState ego;
        ego.stamp_s = 0.5 + 0.001 * k;
        ego.speed_mps = 8.0;
        EgoStateMessage em = toEgoStateMessage(ego, "map");
        w_ego.write(em.view());
      },
      kServiceTimeout))
      << planner->log();
  publish(1.0, 5.0, 8.0);
  ASSERT_TRUE(out.spinUntil([&] { return byStamp(out.profiles, 1.0) != nullptr; }, kServiceTimeout))
      << planner->log();
  // Same as planning offline from the same limits and start.
  StampedEgoState ego1;
  ego1.speed_mps = 8.0;
  const planning::SpeedProfile want = planning::planSpeedProfile(
      limits, plannerStart(5.0, ego1, cfg.srq.planner), cfg.srq.planner.v_ref_mps, cfg.srq.planner);
  const planning::SpeedProfile& got = byStamp(out.profiles, 1.0)->profile;
  ASSERT_EQ(got.v_mps.size(), want.v_mps.size());
  for (std::size_t k = 0; k < want.v_mps.size(); ++k) {
    EXPECT_NEAR(got.v_mps[k], want.v_mps[k], 1e-9);
  }

  EXPECT_EQ(planner->terminate(SIGKILL, 5s), -SIGKILL);
  publish(2.0, 10.0, 7.0);  // while no planner runs (the limits are kept by TRANSIENT_LOCAL)
  auto restarted = startPlanner("planner2.log");
  // The restarted planner first re-plans the TRANSIENT_LOCAL limits history (stamp 2.0). Its ego
  // reader is a VOLATILE sensor input (it must match BEST_EFFORT localisation writers), so it
  // gets no past ego state: the ego state 2.0 is repeated, as a localisation stream would send
  // the next one, until the profile comes (the repeats are rejected as duplicates). Waiting for
  // that profile, not for a matched reader (the killed planner's reader stays matched until its
  // lease ends), makes 3.0 a live sample.
  ASSERT_TRUE(out.spinUntil(
      [&] {
        StampedEgoState ego;
        ego.stamp_s = 2.0;
        ego.speed_mps = 7.0;
        EgoStateMessage em = toEgoStateMessage(ego, "map");
        w_ego.write(em.view());
        return byStamp(out.profiles, 2.0) != nullptr;
      },
      kServiceTimeout))
      << restarted->log();
  // Topics are not ordered among themselves: the limits 3.0 overtake their ego state (sent
  // 100 ms later here). The planner waits for it rather than plan from the older 7 m/s state.
  {
    SpeedLimitsMessage lm = toSpeedLimits(limits, 15.0, {3.0, "map"});
    w_limits.write(lm.view());
    std::this_thread::sleep_for(100ms);
    StampedEgoState ego;
    ego.stamp_s = 3.0;
    ego.speed_mps = 6.0;
    EgoStateMessage em = toEgoStateMessage(ego, "map");
    w_ego.write(em.view());
  }
  ASSERT_TRUE(out.spinUntil([&] { return byStamp(out.profiles, 3.0) != nullptr; }, kServiceTimeout))
      << restarted->log();
  const planning::SpeedProfile& after = byStamp(out.profiles, 3.0)->profile;
  ASSERT_FALSE(after.s_m.empty());
  EXPECT_NEAR(after.s_m.front(), 15.0, 1e-9);  // planned from the new limits' ego s
  EXPECT_NEAR(after.v_mps.front(), 6.0, 1e-9);
  EXPECT_EQ(restarted->terminate(SIGTERM, 20s), 0) << restarted->log();
}

}  // namespace
}  // namespace srq::dds

namespace srq::dds {
namespace {

// A perception service whose scene does not line up with the replayed frames (its route starts
// 12.8 m ahead of the ego: the recording's route without its first three lanes) must not publish
// the road speed: every frame is misregistered, counted on rt/srq/status, and its rt/speed_limits
// are the stop limit (0 m/s everywhere), which the planner turns into a stop.
TEST_F(DdsServices, MisregisteredSceneIsCountedAndPublishesTheStopLimit) {
  std::string manifest;
  {
    std::ifstream in(test::kAv2Recording);
    std::stringstream ss;
    ss << in.rdbuf();
    manifest = ss.str();
  }
  const std::string data = std::string(SRQ_DATA_DIR) + "/av2_7fab2350";
  for (std::size_t p = manifest.find("../../av2_7fab2350"); p != std::string::npos;
       p = manifest.find("../../av2_7fab2350")) {
    manifest.replace(p, std::strlen("../../av2_7fab2350"), data);
  }
  const std::string route = "route: [38114426, 38114349, 38114428, 38114332, 38109824]";
  const std::size_t r = manifest.find(route);
  ASSERT_NE(r, std::string::npos);
  manifest.replace(r, route.size(), "route: [38114332, 38109824]");
  const std::string scene = dir_ + "/misregistered_recording.yaml";
  {
    std::ofstream f(scene);
    f << manifest;
  }
  {
    std::ofstream f(config_);
    f << "srq_config: " << test::kSrqYaml << "\n"
      << "dds:\n  domain_id: " << domain_ << "\n  partition: " << partition_ << "\n"
      << "  ego_wait_s: 5.0\n  status_period_s: 0.5\n  sensor_reliability: reliable\n"
      << "scene:\n  recording: " << scene << "\n";
  }
  test::OutputCollector out(domain_, partition_);
  auto perception = startPerception();
  auto planner = startPlanner();
  ASSERT_TRUE(out.spinUntil(
      [&] { return out.lastStatus("srq_perception") && out.lastStatus("srq_planner"); },
      kServiceTimeout))
      << perception->log() << planner->log();
  auto replay = start(SRQ_REPLAY_BIN,
                      {"--recording", test::kAv2Recording, "--rate", "5", "--domain-id",
                       std::to_string(domain_), "--partition", partition_, "--wait-readers", "1"},
                      "replay.log");
  ASSERT_TRUE(out.spinUntil(
      [&] {
        const test::ReceivedStatus* s = out.lastStatus("srq_perception");
        return out.limits.size() >= 2 && out.profiles.size() >= 2 && s != nullptr &&
               s->misregistered >= 2;
      },
      kServiceTimeout))
      << "limits " << out.limits.size() << ", profiles " << out.profiles.size() << "\n"
      << perception->log() << planner->log() << replay->log();
  ASSERT_TRUE(replay->waitExit(30s));

  const test::ReceivedStatus* s = out.lastStatus("srq_perception");
  EXPECT_EQ(s->misregistered, 2U);
  EXPECT_NE(s->last_misregistration.find("route_starts_ahead"), std::string::npos)
      << s->last_misregistration;
  for (const StampedLimits& l : out.limits) {
    SCOPED_TRACE("frame " + std::to_string(l.header.stamp_s));
    EXPECT_EQ(l.limits.vLimitAt(l.ego_s_m), 0.0);
    EXPECT_EQ(l.limits.minOver(l.ego_s_m - 100.0, l.ego_s_m + 100.0), 0.0);
  }
  for (const test::ReceivedProfile& p : out.profiles) {
    ASSERT_FALSE(p.profile.v_mps.empty());
    EXPECT_NEAR(p.profile.v_mps.back(), 0.0, 1e-9);  // the plan ends at standstill
  }
  EXPECT_NE(perception->log().find("misregistered"), std::string::npos) << perception->log();
}

// With risk.memory on, rt/occlusion_risk/grid carries where phantoms can still be
// (phantom_vehicle_space, phantom_pedestrian_space): the offline pipeline's tracked rasters on the
// same inputs, cell for cell. The AV2 sample's second sweep carries the first one's memory over.
TEST_F(DdsServices, GridMapCarriesTheOcclusionMemoryAsTheOfflinePipelineTracksIt) {
  {
    std::ifstream in(test::kSrqYaml);
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const std::string off = "    enabled: false             # [bool] track phantom space";
    const std::size_t at = yaml.find(off);
    ASSERT_NE(at, std::string::npos) << "srq.yaml: risk.memory.enabled line";
    yaml.replace(at, yaml.find('\n', at) - at, "    enabled: true");
    std::ofstream(dir_ + "/srq_memory.yaml") << yaml;
    std::ifstream svc(config_);
    std::stringstream st;
    st << svc.rdbuf();
    std::string service = st.str();
    service.replace(service.find(test::kSrqYaml), test::kSrqYaml.size(), dir_ + "/srq_memory.yaml");
    std::ofstream(config_) << service;
  }
  const services::ServiceConfig cfg = services::loadServiceConfig(config_);
  ASSERT_TRUE(cfg.srq.risk.memory.enabled);
  const std::vector<services::FrameOutput> expected = offlineOutputs(cfg);
  ASSERT_EQ(expected.size(), 2U);
  ASSERT_TRUE(expected[1].memory.enabled);
  ASSERT_EQ(expected[1].memory.reset, risk::MemoryReset::kNone) << "the memory carries over";

  Participant p(domain_);
  Topic<msg::GridMap> t_grid(p, topics::kGridMap);
  Reader<msg::GridMap> r_grid(p, t_grid, topics::qosFor(topics::kGridMap, 4, partition_));
  struct Tracked {
    double stamp_s = 0.0;
    std::vector<float> vehicle, pedestrian;
  };
  std::vector<Tracked> got;
  auto perception = startPerception();
  ASSERT_TRUE(r_grid.waitForWriters(1, kServiceTimeout)) << perception->log();
  auto replay = start(SRQ_REPLAY_BIN,
                      {"--recording", test::kAv2Recording, "--rate", "5", "--domain-id",
                       std::to_string(domain_), "--partition", partition_, "--wait-readers", "1"},
                      "replay.log");
  const auto deadline = std::chrono::steady_clock::now() + kServiceTimeout;
  while (got.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(50ms);
    r_grid.take([&](const msg::GridMap& m, const SampleInfo&) {
      Tracked t;
      t.stamp_s = toSeconds(m.header.stamp);
      for (std::uint32_t l = 0; l < m.layers._length && l < m.data._length; ++l) {
        const msg::Float32MultiArray& a = m.data._buffer[l];
        const std::vector<float> v(a.data._buffer, a.data._buffer + a.data._length);
        if (std::strcmp(m.layers._buffer[l], grid_layers::kPhantomVehicleSpace) == 0) {
          t.vehicle = v;
        } else if (std::strcmp(m.layers._buffer[l], grid_layers::kPhantomPedestrianSpace) == 0) {
          t.pedestrian = v;
        }
      }
      got.push_back(std::move(t));
    });
  }
  ASSERT_EQ(got.size(), 2U) << perception->log() << replay->log();
  for (const services::FrameOutput& e : expected) {
    SCOPED_TRACE("frame " + std::to_string(e.stamp_s));
    const Tracked* t = byStamp(got, e.stamp_s);
    ASSERT_NE(t, nullptr);
    const std::size_t n = e.memory.vehicle.cells.size();
    ASSERT_EQ(t->vehicle.size(), n);
    ASSERT_EQ(t->pedestrian.size(), n);
    std::size_t mismatches = 0;
    std::size_t cleared = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t cell = n - 1 - k;  // grid_map's order: the raster's reversed
      const float want_v = e.memory.vehicle.cells[cell] == CellState::kOccluded ? 1.0F : 0.0F;
      const float want_p = e.memory.pedestrian.cells[cell] == CellState::kOccluded ? 1.0F : 0.0F;
      mismatches += (t->vehicle[k] != want_v ? 1U : 0U) + (t->pedestrian[k] != want_p ? 1U : 0U);
      cleared += e.visibility.cells[cell] == CellState::kOccluded && want_p == 0.0F ? 1U : 0U;
    }
    EXPECT_EQ(mismatches, 0U);
    EXPECT_EQ(cleared, e.memory.pedestrian_cells_cleared);
  }
  EXPECT_GT(expected[1].memory.pedestrian_cells_cleared, 0U)
      << "the second sweep clears space the first one saw";
  EXPECT_TRUE(replay->waitExit(30s)) << replay->log();
  EXPECT_EQ(perception->terminate(SIGTERM, 20s), 0) << perception->log();
  const std::string log = perception->log();
  EXPECT_EQ(test::countOf(log, "occlusion memory restarts (first-frame)"), 1U) << log;
  EXPECT_EQ(test::countOf(log, "occlusion memory restarts"), 1U) << log;
}

}  // namespace
}  // namespace srq::dds
