#include "srq/services/frame_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "services/sample_input.hpp"
#include "services/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/risk_map.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

const std::string kSample = SRQ_DATA_DIR "/samples/av2_7fab2350";

using test::inputOf;

LaneMap sampleLanes(const Recording& rec) { return services::loadSceneLaneMap(rec.lane_map); }

/// Both sweeps of the bundled sample through one pipeline (fusing), computed once.
class SamplePipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rec_ = new Recording(loadRecording(kSample));
    pipeline_ = new FramePipeline(defaultConfig(), sampleLanes(*rec_), rec_->route);
    for (std::size_t k = 0; k < rec_->frames.size(); ++k) {
      outputs_.push_back(pipeline_->process(inputOf(*rec_, k)));
    }
  }
  static void TearDownTestSuite() {
    delete pipeline_;
    delete rec_;
    outputs_.clear();
  }
  static Recording* rec_;
  static FramePipeline* pipeline_;
  static std::vector<FrameOutput> outputs_;
};
Recording* SamplePipeline::rec_ = nullptr;
FramePipeline* SamplePipeline::pipeline_ = nullptr;
std::vector<FrameOutput> SamplePipeline::outputs_;

// Every output shares the visibility raster's geometry (100 m x 100 m at 0.2 m around the sensor)
// and the counts agree with the rasters.
TEST_F(SamplePipeline, OutputsAreConsistent) {
  ASSERT_EQ(outputs_.size(), 2u);
  EXPECT_EQ(pipeline_->framesMapped(), 2u);
  for (const FrameOutput& o : outputs_) {
    const GridGeometry& g = o.visibility.geometry;
    EXPECT_EQ(g.width, 500);
    EXPECT_EQ(g.height, 500);
    EXPECT_DOUBLE_EQ(g.resolution_m, 0.2);
    // Centred on the sensor: the up_lidar origin in the map frame.
    const Position2d centre = g.origin_m + 0.5 * g.resolution_m * Position2d(g.width, g.height);
    EXPECT_LT((centre - o.sensor_origin_map.head<2>()).norm(), g.resolution_m);
    EXPECT_EQ(o.risk_map.geometry.width, g.width);
    EXPECT_EQ(o.risk_map.geometry.height, g.height);
    EXPECT_EQ(o.risk_map.geometry.origin_m, g.origin_m);
    EXPECT_EQ(o.counts.cells_occupied + o.counts.cells_visible + o.counts.cells_occluded,
              g.cellCount());
    EXPECT_EQ(o.counts.cells_occupied, o.visibility.count(CellState::kOccupied));
    EXPECT_EQ(o.counts.risk_cells, static_cast<std::size_t>(std::count_if(
                                       o.risk_map.values.begin(), o.risk_map.values.end(),
                                       [](float v) { return v > 0.0F; })));
    EXPECT_EQ(o.counts.nodes, o.risk.nodes.size());
    EXPECT_GT(o.counts.points_in, 90000u);
    EXPECT_GT(o.counts.points_mapped, 0u);
    EXPECT_LT(o.counts.points_mapped, o.counts.points_in);
  }
}

// The ego's route s is its projection onto the route, and limits and plan start there.
TEST_F(SamplePipeline, PlanStartsAtTheEgoOnTheRoute) {
  for (const FrameOutput& o : outputs_) {
    const FrenetPoint f = pipeline_->route().projectEgo(o.ego.position_m);
    EXPECT_DOUBLE_EQ(o.ego_route_s_m, f.s_m);
    EXPECT_LT(std::abs(o.ego_route_d_m), 1.0) << "the ego drives in the route's first lanes";
    ASSERT_FALSE(o.profile.s_m.empty());
    EXPECT_DOUBLE_EQ(o.profile.s_m.front(), o.ego_route_s_m);
    EXPECT_DOUBLE_EQ(o.profile.v_mps.front(), o.ego.speed_mps);
    EXPECT_TRUE(o.profile.summary.usable) << planning::toString(o.profile.summary.status);
    EXPECT_DOUBLE_EQ(o.speed_limit_mps, o.limits.vLimitAt(o.ego_route_s_m));
    EXPECT_LE(o.min_limit_ahead_mps, o.speed_limit_mps);
    // Every knot of the plan respects the combined limit (within 0.05 m/s).
    for (std::size_t k = 0; k < o.profile.s_m.size(); ++k) {
      EXPECT_LE(o.profile.v_mps[k], o.limits.vLimitAt(o.profile.s_m[k]) + 0.05) << k;
    }
  }
}

// The sample's route passes occlusion: a phantom vehicle set with risk on the route, which
// becomes a cluster with an occlusion speed limit below the AV2 road default (11.18 m/s).
TEST_F(SamplePipeline, SampleRouteHasOcclusionRiskAndASpeedLimit) {
  for (const FrameOutput& o : outputs_) {
    EXPECT_GT(o.counts.pvsCount(o.risk.static_pvs.has_value()), 0u);
    EXPECT_GT(o.counts.risk_cells, 0u);
    const double route_max =
        *std::max_element(o.risk.route_profile.risk.begin(), o.risk.route_profile.risk.end());
    EXPECT_GT(route_max, 0.0);
    const bool limited = std::any_of(o.limits.clusters.begin(), o.limits.clusters.end(),
                                     [](const auto& c) { return c.hasLimit(); });
    EXPECT_TRUE(limited);
    EXPECT_LT(o.min_limit_ahead_mps, 11.18);
  }
}

// assess() is a pure function of the mapped frame: the same visibility raster through
// assessVisibility() (the simulator's entry point) gives bit-identical risk and limits.
TEST_F(SamplePipeline, AssessVisibilityReproducesProcess) {
  const FrameOutput& o = outputs_.back();
  const FrameOutput again =
      pipeline_->assessVisibility(o.visibility, o.ego, o.stamp_s, {}, &o.visibility_vehicle);
  EXPECT_EQ(again.risk_map.values, o.risk_map.values);
  EXPECT_EQ(again.risk.route_profile.risk, o.risk.route_profile.risk);
  EXPECT_EQ(again.limits.v_limit_mps, o.limits.v_limit_mps);
  EXPECT_EQ(again.profile.v_mps, o.profile.v_mps);
  EXPECT_EQ(again.counts.nodes, o.counts.nodes);
}

// Fusion: the second frame's raster comes from a map that holds both sweeps; a fresh pipeline
// that maps only the second sweep gives a different raster (fusion changed something), while
// re-running both sweeps in a new pipeline reproduces the first run exactly.
TEST_F(SamplePipeline, FusionAcrossFramesIsDeterministic) {
  FramePipeline fresh(defaultConfig(), sampleLanes(*rec_), rec_->route);
  const FrameOutput only_second = fresh.process(inputOf(*rec_, 1));
  EXPECT_NE(only_second.visibility.cells, outputs_[1].visibility.cells);

  FramePipeline again(defaultConfig(), sampleLanes(*rec_), rec_->route);
  again.process(inputOf(*rec_, 0));
  const FrameOutput second = again.process(inputOf(*rec_, 1));
  EXPECT_EQ(second.visibility.cells, outputs_[1].visibility.cells);
  EXPECT_EQ(second.risk_map.values, outputs_[1].risk_map.values);

  test::TempDir dir("fused");
  again.writeFusedMap(dir.file("map.bt"));
  const std::string bt = test::readText(dir.file("map.bt"));
  EXPECT_EQ(bt.rfind("# Octomap OcTree binary file", 0), 0u);
}

/// The fields assess() fills before its finishing stages, compared exactly (same code on the same
/// inputs gives the same bits; the fusion test below relies on the same determinism).
void expectLimitsStageEqual(const FrameOutput& got, const FrameOutput& full) {
  EXPECT_EQ(got.stamp_s, full.stamp_s);
  EXPECT_EQ(got.ego.position_m, full.ego.position_m);
  EXPECT_EQ(got.ego.yaw_rad, full.ego.yaw_rad);
  EXPECT_EQ(got.ego.speed_mps, full.ego.speed_mps);
  EXPECT_EQ(got.ego.accel_mps2, full.ego.accel_mps2);
  EXPECT_EQ(got.visibility.geometry.origin_m, full.visibility.geometry.origin_m);
  EXPECT_EQ(got.visibility.geometry.width, full.visibility.geometry.width);
  EXPECT_EQ(got.visibility.geometry.height, full.visibility.geometry.height);
  EXPECT_EQ(got.visibility.geometry.resolution_m, full.visibility.geometry.resolution_m);
  EXPECT_EQ(got.visibility.cells, full.visibility.cells);
  EXPECT_EQ(got.sensor_origin_map, full.sensor_origin_map);

  const risk::RiskResult& r = got.risk;
  const risk::RiskResult& e = full.risk;
  EXPECT_EQ(r.method, e.method);
  EXPECT_EQ(r.ego_route_s_m, e.ego_route_s_m);
  EXPECT_EQ(r.ego_reach_m, e.ego_reach_m);
  EXPECT_EQ(r.filter_distance_m, e.filter_distance_m);
  ASSERT_EQ(r.nodes.size(), e.nodes.size());
  for (std::size_t k = 0; k < r.nodes.size(); ++k) {
    EXPECT_EQ(r.nodes[k].position_m, e.nodes[k].position_m) << k;
    EXPECT_EQ(r.nodes[k].lane_id, e.nodes[k].lane_id) << k;
    EXPECT_EQ(r.nodes[k].route_s_m, e.nodes[k].route_s_m) << k;
    EXPECT_EQ(r.nodes[k].is_static, e.nodes[k].is_static) << k;
    EXPECT_EQ(r.nodes[k].is_relevant, e.nodes[k].is_relevant) << k;
    EXPECT_EQ(r.nodes[k].conflict_route_s_m, e.nodes[k].conflict_route_s_m) << k;
  }
  EXPECT_EQ(r.excluded_node_count, e.excluded_node_count);
  ASSERT_EQ(r.dynamic_pvs.size(), e.dynamic_pvs.size());
  for (std::size_t k = 0; k < r.dynamic_pvs.size(); ++k) {
    EXPECT_EQ(r.dynamic_pvs[k].lane_id, e.dynamic_pvs[k].lane_id) << k;
    EXPECT_EQ(r.dynamic_pvs[k].s_start_m, e.dynamic_pvs[k].s_start_m) << k;
    EXPECT_EQ(r.dynamic_pvs[k].s_end_m, e.dynamic_pvs[k].s_end_m) << k;
    EXPECT_EQ(r.dynamic_pvs[k].conflict_route_s_m, e.dynamic_pvs[k].conflict_route_s_m) << k;
  }
  EXPECT_EQ(r.filtered_pvs_count, e.filtered_pvs_count);
  ASSERT_EQ(r.static_pvs.has_value(), e.static_pvs.has_value());
  if (r.static_pvs) {
    EXPECT_EQ(r.static_pvs->stop_route_s_m, e.static_pvs->stop_route_s_m);
    EXPECT_EQ(r.static_pvs->lane_id, e.static_pvs->lane_id);
  }
  EXPECT_EQ(r.ppz.lines.size(), e.ppz.lines.size());
  EXPECT_EQ(r.route_profile.s_m, e.route_profile.s_m);
  EXPECT_EQ(r.route_profile.risk, e.route_profile.risk);
  EXPECT_EQ(r.route_profile.vehicle_risk, e.route_profile.vehicle_risk);
  EXPECT_EQ(r.route_profile.pedestrian_risk, e.route_profile.pedestrian_risk);

  EXPECT_EQ(got.limits.s_m, full.limits.s_m);
  EXPECT_EQ(got.limits.v_limit_mps, full.limits.v_limit_mps);
  EXPECT_EQ(got.limits.base_limit_mps, full.limits.base_limit_mps);
  EXPECT_EQ(got.limits.stop_s_m, full.limits.stop_s_m);
  EXPECT_EQ(got.limits.stop_decel_mps2, full.limits.stop_decel_mps2);
  EXPECT_EQ(got.limits.stop_margin_m, full.limits.stop_margin_m);
  ASSERT_EQ(got.limits.clusters.size(), full.limits.clusters.size());
  for (std::size_t k = 0; k < got.limits.clusters.size(); ++k) {
    const planning::RiskCluster& c = got.limits.clusters[k];
    const planning::RiskCluster& f = full.limits.clusters[k];
    EXPECT_EQ(c.s_begin_m, f.s_begin_m) << k;
    EXPECT_EQ(c.s_end_m, f.s_end_m) << k;
    EXPECT_EQ(c.weighted_s_m, f.weighted_s_m) << k;
    EXPECT_EQ(c.total_risk, f.total_risk) << k;
    EXPECT_EQ(c.num_points, f.num_points) << k;
    EXPECT_EQ(c.v_limit_mps, f.v_limit_mps) << k;
    EXPECT_EQ(c.apply_begin_m, f.apply_begin_m) << k;
    EXPECT_EQ(c.apply_end_m, f.apply_end_m) << k;
  }
  EXPECT_EQ(got.ego_route_s_m, full.ego_route_s_m);
  EXPECT_EQ(got.ego_route_d_m, full.ego_route_d_m);
  EXPECT_EQ(got.speed_limit_mps, full.speed_limit_mps);
  EXPECT_EQ(got.min_limit_ahead_mps, full.min_limit_ahead_mps);

  const FrameCounts& n = got.counts;
  const FrameCounts& m = full.counts;
  EXPECT_EQ(n.points_in, m.points_in);
  EXPECT_EQ(n.points_mapped, m.points_mapped);
  EXPECT_EQ(n.cells_occupied, m.cells_occupied);
  EXPECT_EQ(n.cells_visible, m.cells_visible);
  EXPECT_EQ(n.cells_occluded, m.cells_occluded);
  EXPECT_EQ(n.nodes, m.nodes);
  EXPECT_EQ(n.nodes_static, m.nodes_static);
  EXPECT_EQ(n.nodes_relevant, m.nodes_relevant);
  EXPECT_EQ(n.dynamic_pvs, m.dynamic_pvs);
  EXPECT_EQ(n.pedestrian_lines, m.pedestrian_lines);
}

void expectSameProfile(const planning::SpeedProfile& got, const planning::SpeedProfile& want) {
  EXPECT_EQ(got.t_s, want.t_s);
  EXPECT_EQ(got.s_m, want.s_m);
  EXPECT_EQ(got.v_mps, want.v_mps);
  EXPECT_EQ(got.a_mps2, want.a_mps2);
  EXPECT_EQ(got.j_mps3, want.j_mps3);
  EXPECT_EQ(got.summary.status, want.summary.status);
  EXPECT_EQ(got.summary.termination, want.summary.termination);
  EXPECT_EQ(got.summary.iterations, want.summary.iterations);
  EXPECT_EQ(got.summary.outer_iterations, want.summary.outer_iterations);
  EXPECT_EQ(got.summary.final_cost, want.summary.final_cost);
  EXPECT_EQ(got.summary.max_limit_violation_mps, want.summary.max_limit_violation_mps);
  EXPECT_EQ(got.summary.usable, want.summary.usable);
}

// The perception service's path: both sweeps through a fresh pipeline with the finishing stages
// off give, field by field, what process() gives up to the speed limits, and nothing of the
// finishing stages (empty risk map and profile, their counts and times untouched). Finishing
// later, in either order, gives process()'s risk map and profile exactly.
TEST_F(SamplePipeline, LimitsOnlyThenFinishingEqualsProcess) {
  AssessOptions limits_only;
  limits_only.paint_risk_map = false;
  limits_only.plan_speed = false;
  ASSERT_TRUE(limits_only.IsValid(nullptr));
  FramePipeline staged(defaultConfig(), sampleLanes(*rec_), rec_->route);
  for (std::size_t k = 0; k < outputs_.size(); ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const FrameOutput& full = outputs_[k];
    EXPECT_TRUE(full.painted);
    EXPECT_TRUE(full.planned);
    FrameOutput o = staged.process(inputOf(*rec_, k), limits_only);
    expectLimitsStageEqual(o, full);
    EXPECT_FALSE(o.painted);
    EXPECT_FALSE(o.planned);
    EXPECT_TRUE(o.risk_map.values.empty());
    EXPECT_TRUE(o.profile.v_mps.empty());
    EXPECT_EQ(o.counts.risk_cells, 0u);
    EXPECT_EQ(o.times.paint_ms, 0.0);
    EXPECT_EQ(o.times.plan_ms, 0.0);

    // Frame 0 paints first (as the service does), frame 1 plans first: the stages are
    // independent of each other.
    if (k == 0) {
      staged.paintRiskMap(o);
      staged.planSpeedProfile(o);
    } else {
      staged.planSpeedProfile(o);
      staged.paintRiskMap(o);
    }
    EXPECT_TRUE(o.painted);
    EXPECT_TRUE(o.planned);
    EXPECT_EQ(o.risk_map.geometry.origin_m, full.risk_map.geometry.origin_m);
    EXPECT_EQ(o.risk_map.geometry.width, full.risk_map.geometry.width);
    EXPECT_EQ(o.risk_map.values, full.risk_map.values);
    EXPECT_EQ(o.counts.risk_cells, full.counts.risk_cells);
    EXPECT_GT(o.counts.risk_cells, 0u) << "the sample has risk: the comparison is not vacuous";
    expectSameProfile(o.profile, full.profile);
    ASSERT_FALSE(o.profile.v_mps.empty());
    expectLimitsStageEqual(o, full);  // the finishing stages touch nothing else
  }
}

// One stage at a time through assessVisibility(): painting alone leaves the plan empty and
// vice versa, and each stage's result equals the full chain's.
TEST_F(SamplePipeline, AssessOptionsSelectEachFinishingStage) {
  const FrameOutput& full = outputs_.back();
  AssessOptions paint_only;
  paint_only.plan_speed = false;
  const FrameOutput p = pipeline_->assessVisibility(full.visibility, full.ego, full.stamp_s,
                                                    paint_only, &full.visibility_vehicle);
  EXPECT_TRUE(p.painted);
  EXPECT_FALSE(p.planned);
  EXPECT_EQ(p.risk_map.values, full.risk_map.values);
  EXPECT_TRUE(p.profile.s_m.empty());

  AssessOptions plan_only;
  plan_only.paint_risk_map = false;
  const FrameOutput q = pipeline_->assessVisibility(full.visibility, full.ego, full.stamp_s,
                                                    plan_only, &full.visibility_vehicle);
  EXPECT_FALSE(q.painted);
  EXPECT_TRUE(q.planned);
  EXPECT_TRUE(q.risk_map.values.empty());
  expectSameProfile(q.profile, full.profile);
  EXPECT_EQ(q.limits.v_limit_mps, full.limits.v_limit_mps);
}

//   +--------------------+   every cell VISIBLE: the only visible/occluded boundary left is the
//   |  visible           |   raster's border (outside counts as never observed), so every node
//   |     ego ->         |   lies on the border and the occlusion risk is smaller than with the
//   +--------------------+   sample's real occluders.
TEST_F(SamplePipeline, FullyVisibleSceneHasNodesOnlyAtTheBorder) {
  const FrameOutput& o = outputs_.front();
  const GridGeometry& g = o.visibility.geometry;
  const VisibilityGrid visible = VisibilityGrid::filled(g, CellState::kVisible);
  const FrameOutput clear = pipeline_->assessVisibility(visible, o.ego, o.stamp_s);
  EXPECT_EQ(clear.counts.cells_visible, g.cellCount());
  for (const auto& n : clear.risk.nodes) {
    const Position2d rel = n.position_m - g.origin_m;
    const double to_border = std::min({rel.x(), rel.y(), g.width * g.resolution_m - rel.x(),
                                       g.height * g.resolution_m - rel.y()});
    EXPECT_LT(to_border, 2 * g.resolution_m) << "node of lane " << n.lane_id;
  }
  EXPECT_FALSE(clear.risk.static_pvs.has_value());
  EXPECT_LT(clear.counts.risk_cells, o.counts.risk_cells);
  EXPECT_GE(clear.min_limit_ahead_mps, o.min_limit_ahead_mps);
}

// The occlusion memory (risk.memory): off by default; on, the first frame is the memoryless
// result bit for bit, the second carries the first over and only ever turns OCCLUDED cells
// VISIBLE in the rasters the risk stage reads.
TEST_F(SamplePipeline, OcclusionMemoryIsOffByDefault) {
  for (const FrameOutput& o : outputs_) {
    EXPECT_FALSE(o.memory.enabled);
    EXPECT_TRUE(o.memory.vehicle.cells.empty());
    EXPECT_EQ(o.times.memory_ms, 0.0);
  }
  EXPECT_FALSE(pipeline_->occlusionMemory().valid);
}

TEST_F(SamplePipeline, OcclusionMemoryCarriesTheFirstSweepOver) {
  SrqConfig cfg = defaultConfig();
  cfg.risk.memory.enabled = true;
  FramePipeline mem(cfg, sampleLanes(*rec_), rec_->route);
  const FrameOutput first = mem.process(inputOf(*rec_, 0));
  ASSERT_TRUE(first.memory.enabled);
  EXPECT_EQ(first.memory.reset, risk::MemoryReset::kFirstFrame);
  EXPECT_EQ(first.memory.vehicle.cells, outputs_[0].visibility_vehicle.cells);
  EXPECT_EQ(first.memory.pedestrian.cells, outputs_[0].visibility.cells);
  EXPECT_EQ(first.risk.route_profile.vehicle_risk, outputs_[0].risk.route_profile.vehicle_risk);
  EXPECT_EQ(first.risk.route_profile.pedestrian_risk,
            outputs_[0].risk.route_profile.pedestrian_risk);
  EXPECT_EQ(first.limits.v_limit_mps, outputs_[0].limits.v_limit_mps);

  const FrameOutput second = mem.process(inputOf(*rec_, 1));
  EXPECT_EQ(second.memory.reset, risk::MemoryReset::kNone);  // sweeps 0.1 s apart
  EXPECT_TRUE(mem.occlusionMemory().valid);
  EXPECT_EQ(second.visibility.cells, outputs_[1].visibility.cells);  // published: the plain one
  std::size_t ped_changed = 0;
  std::size_t veh_changed = 0;
  for (std::size_t i = 0; i < second.visibility.cells.size(); ++i) {
    if (second.memory.pedestrian.cells[i] != second.visibility.cells[i]) {
      ASSERT_EQ(second.visibility.cells[i], CellState::kOccluded);
      ASSERT_EQ(second.memory.pedestrian.cells[i], CellState::kVisible);
      ++ped_changed;
    }
    if (second.memory.vehicle.cells[i] != second.visibility_vehicle.cells[i]) {
      ASSERT_EQ(second.visibility_vehicle.cells[i], CellState::kOccluded);
      ASSERT_EQ(second.memory.vehicle.cells[i], CellState::kVisible);
      ++veh_changed;
    }
  }
  EXPECT_EQ(ped_changed, second.memory.pedestrian_cells_cleared);
  EXPECT_EQ(veh_changed, second.memory.vehicle_cells_cleared);
  // The ego drove on: cells the first sweep saw and the second does not are cleared.
  EXPECT_GT(ped_changed + veh_changed, 0U);
}

TEST_F(SamplePipeline, OcclusionMemoryResetsOnARepeatedStamp) {
  SrqConfig cfg = defaultConfig();
  cfg.risk.memory.enabled = true;
  FramePipeline mem(cfg, sampleLanes(*rec_), rec_->route);
  mem.process(inputOf(*rec_, 0));
  FrameInput again = inputOf(*rec_, 1);
  again.stamp_s = rec_->frames[0].stamp_s;  // stamps must increase
  const FrameOutput o = mem.process(again);
  EXPECT_EQ(o.memory.reset, risk::MemoryReset::kStampNotIncreasing);
  EXPECT_EQ(o.risk.route_profile.vehicle_risk, outputs_[1].risk.route_profile.vehicle_risk);
  EXPECT_EQ(o.risk.route_profile.pedestrian_risk, outputs_[1].risk.route_profile.pedestrian_risk);
  EXPECT_EQ(o.risk_map.values, outputs_[1].risk_map.values);
  // resetOcclusionMemory(): the next frame is a first frame.
  mem.resetOcclusionMemory();
  EXPECT_FALSE(mem.occlusionMemory().valid);
}

// A misregistered frame (here: the cloud placed 100 m off the lanes, the ego where it was) says
// nothing that can be placed: the memory drops its state, so the frame after it starts from
// "everything unseen is possible" rather than from what the misplaced scan cleared.
TEST_F(SamplePipeline, OcclusionMemoryDropsItsStateOnAMisregisteredFrame) {
  SrqConfig cfg = defaultConfig();
  cfg.risk.memory.enabled = true;
  FramePipeline mem(cfg, sampleLanes(*rec_), rec_->route);
  mem.process(inputOf(*rec_, 0));
  ASSERT_TRUE(mem.occlusionMemory().valid);

  FrameInput off = inputOf(*rec_, 1);
  off.cloud_pose_map.translation() += Position3d(100.0, 0.0, 0.0);
  const FrameOutput bad = mem.process(off);
  ASSERT_TRUE(bad.misregistered());
  EXPECT_EQ(bad.memory.reset, risk::MemoryReset::kMisregistered);
  EXPECT_EQ(bad.memory.vehicle_cells_cleared + bad.memory.pedestrian_cells_cleared, 0U);
  EXPECT_FALSE(mem.occlusionMemory().valid);
  EXPECT_EQ(bad.speed_limit_mps, 0.0);

  // The next good frame (the same sweep, placed right) is a first frame: the rasters the risk
  // stage reads are the plain ones, nothing cleared.
  const FrameOutput next = mem.process(inputOf(*rec_, 1));
  ASSERT_FALSE(next.misregistered());
  EXPECT_EQ(next.memory.reset, risk::MemoryReset::kFirstFrame);
  EXPECT_EQ(next.memory.vehicle.cells, next.visibility_vehicle.cells);
  EXPECT_EQ(next.memory.pedestrian.cells, next.visibility.cells);
  EXPECT_TRUE(mem.occlusionMemory().valid);
}

TEST(FramePipeline, RejectsAnInvalidConfigAndABadRoute) {
  const Recording rec = loadRecording(kSample);
  SrqConfig cfg = defaultConfig();
  cfg.risk.t_pred_s = -1.0;
  EXPECT_THROW(FramePipeline(cfg, sampleLanes(rec), rec.route), ConfigError);
  EXPECT_THROW(FramePipeline(defaultConfig(), sampleLanes(rec), {38114426, 38109824}), RouteError);
}

// The risk map -> limits chain on the bundled sample. The pipeline's limits are clustered from
// its painted class layers (what rt/occlusion_risk/grid carries) sampled along the route; that
// profile reproduces the assessed route profile within what the sampling allows
// (docs/route_sampling.md: the raster holds the field at cell centres, at most resolution /
// sqrt(2) = 0.14 m from the route point), and so do the limits and the plan the direct route
// profile would give.
TEST_F(SamplePipeline, LimitsAreSampledFromThePaintedRiskMap) {
  const SrqConfig& cfg = pipeline_->config();
  for (const FrameOutput& o : outputs_) {
    SCOPED_TRACE("frame " + std::to_string(o.stamp_s));
    // The class layers add up to the RiskMap (float rounding only).
    ASSERT_EQ(o.risk_layers.vehicle.values.size(), o.risk_map.values.size());
    ASSERT_EQ(o.risk_layers.pedestrian.values.size(), o.risk_map.values.size());
    for (std::size_t i = 0; i < o.risk_map.values.size(); ++i) {
      ASSERT_NEAR(o.risk_layers.vehicle.values[i] + o.risk_layers.pedestrian.values[i],
                  o.risk_map.values[i], 1e-5 * (1.0 + o.risk_map.values[i]))
          << i;
    }
    // The route lies inside the sample's raster: every sample is read from the map.
    EXPECT_EQ(o.samples_beyond_map, 0U);
    const risk::RouteRiskProfile& got = o.limits_profile;
    const risk::RouteRiskProfile& ref = o.risk.route_profile;
    ASSERT_EQ(got.s_m, ref.s_m);
    double veh_int = 0.0;
    double veh_int_ref = 0.0;
    double ped_int = 0.0;
    double ped_int_ref = 0.0;
    double max_dv = 0.0;
    double max_dp = 0.0;
    for (std::size_t k = 0; k < ref.size(); ++k) {
      veh_int += got.vehicle_risk[k];
      veh_int_ref += ref.vehicle_risk[k];
      ped_int += got.pedestrian_risk[k];
      ped_int_ref += ref.pedestrian_risk[k];
      max_dv = std::max(max_dv, std::abs(got.vehicle_risk[k] - ref.vehicle_risk[k]));
      max_dp = std::max(max_dp, std::abs(got.pedestrian_risk[k] - ref.pedestrian_risk[k]));
    }
    // Measured: vehicle +2 %, pedestrian +3.3 / +3.7 % (the painted pedestrian field reads up to
    // 0.1 m^3/s more than the lines at s 44-49, where the zone ahead of the ego's front is a few
    // small pockets), largest sample difference 7 m^2/s of the vehicle field (a cell centre 0.14
    // m from the route point on a steep flank of w(d)).
    ASSERT_GT(veh_int_ref, 0.0);
    ASSERT_GT(ped_int_ref, 0.0);
    EXPECT_NEAR(veh_int / veh_int_ref, 1.0, 0.03);
    EXPECT_NEAR(ped_int / ped_int_ref, 1.0, 0.05);
    EXPECT_LT(max_dv, 10.0);
    EXPECT_LT(max_dp, 2.0);

    // The pipeline's limits are the ones the map's profile gives under the configured law.
    std::optional<double> stop_s;
    if (o.risk.static_pvs) {
      stop_s = o.risk.static_pvs->stop_route_s_m;
    }
    const planning::SpeedLimitProfile from_map =
        planning::computeSpeedLimits(got.s_m, got.vehicle_risk, got.pedestrian_risk, stop_s,
                                     &pipeline_->route(), cfg.speed_limits);
    EXPECT_EQ(from_map.v_limit_mps, o.limits.v_limit_mps);
    ASSERT_TRUE(o.limits.stop_s_m.has_value() == from_map.stop_s_m.has_value());
    // The sampling's effect through a law and the plan, against the direct chain (assessed
    // profile -> limits -> plan). On a law of the test's own whose graded range holds the
    // sample's vehicle clusters (r_c ~1600-2100 m^3/s; the shipped law saturates them at
    // v_occ_min, where any sampling error vanishes, and its low pedestrian c_th_min sits
    // within the sampling's 3 % of a small cluster, where one flips).
    planning::SpeedLimitOptions law = cfg.speed_limits;
    law.vehicle = planning::OcclusionLaw{50.0, 5000.0, 8.33, 2.78};
    law.pedestrian = planning::OcclusionLaw{50.0, 5000.0, 8.33, 2.78};
    const planning::SpeedLimitProfile mapped = planning::computeSpeedLimits(
        got.s_m, got.vehicle_risk, got.pedestrian_risk, stop_s, &pipeline_->route(), law);
    const planning::SpeedLimitProfile direct = planning::computeSpeedLimits(
        ref.s_m, ref.vehicle_risk, ref.pedestrian_risk, stop_s, &pipeline_->route(), law);
    ASSERT_EQ(direct.s_m, mapped.s_m);
    double max_dl = 0.0;
    for (std::size_t k = 0; k < mapped.s_m.size(); ++k) {
      max_dl = std::max(max_dl, std::abs(direct.v_limit_mps[k] - mapped.v_limit_mps[k]));
    }
    const planning::EgoOnRoute ego{o.ego_route_s_m, o.ego.speed_mps, o.ego.accel_mps2};
    const planning::SpeedProfile plan = planning::planFromLimits(direct, ego, cfg.planner);
    const planning::SpeedProfile plan_mapped = planning::planFromLimits(mapped, ego, cfg.planner);
    ASSERT_EQ(plan.v_mps.size(), plan_mapped.v_mps.size());
    double max_dplan = 0.0;
    for (std::size_t k = 0; k < plan.v_mps.size(); ++k) {
      max_dplan = std::max(max_dplan, std::abs(plan.v_mps[k] - plan_mapped.v_mps[k]));
    }
    // Measured: limits 0.045 m/s, plan 0.025 m/s at most.
    EXPECT_EQ(direct.clusters.size(), mapped.clusters.size());
    if (direct.stop_s_m) {
      EXPECT_NEAR(*mapped.stop_s_m, *direct.stop_s_m, 1e-9);
    }
    EXPECT_LE(max_dl, 0.1);
    EXPECT_LE(max_dplan, 0.05);
    EXPECT_GT(max_dl, 0.0) << "the limits do come from the map, not the assessed profile";
    EXPECT_TRUE(o.profile.summary.usable);
  }
}

// A consumer of the map (the planner service) runs the same chain on the same layers and gets
// the pipeline's limits and plan exactly: the stop point travels as a position, the route is
// inside the raster, so no sample needs the producer's profile.
TEST_F(SamplePipeline, AConsumerOfTheMapGetsThePipelinesLimitsAndPlanExactly) {
  const SrqConfig& cfg = pipeline_->config();
  planning::RiskMapChainOptions chain;
  chain.sampling.step_m = cfg.risk.route_step_m;
  chain.limits = cfg.speed_limits;
  chain.planner = cfg.planner;
  for (const FrameOutput& o : outputs_) {
    SCOPED_TRACE("frame " + std::to_string(o.stamp_s));
    risk::RiskGridLayers grid;
    grid.geometry = o.visibility.geometry;
    grid.vehicle_risk = o.risk_layers.vehicle.values;
    grid.pedestrian_risk = o.risk_layers.pedestrian.values;
    planning::RiskMapFrame frame;
    frame.grid = &grid;
    if (o.risk.static_pvs) {
      frame.stop_m = pipeline_->route().path().pointAt(o.risk.static_pvs->stop_route_s_m);
    }
    frame.ego = {o.ego_route_s_m, o.ego.speed_mps, o.ego.accel_mps2};
    const planning::RiskMapPlan p = planning::planRiskMapFrame(frame, pipeline_->route(), chain);
    EXPECT_EQ(p.limits.basis, planning::LimitsBasis::kRiskMap);
    EXPECT_TRUE(p.limits.rejection.empty()) << p.limits.rejection;
    EXPECT_EQ(p.limits.profile.vehicle_risk, o.limits_profile.vehicle_risk);
    EXPECT_EQ(p.limits.profile.pedestrian_risk, o.limits_profile.pedestrian_risk);
    EXPECT_EQ(p.limits.limits.v_limit_mps, o.limits.v_limit_mps);
    EXPECT_EQ(p.limits.limits.stop_s_m, o.limits.stop_s_m);
    EXPECT_EQ(p.profile.v_mps, o.profile.v_mps);
    EXPECT_EQ(p.profile.s_m, o.profile.s_m);
  }
}

// A rejected map's limit: never above the lowest v_occ_min anywhere on the route (the road
// speed would take absence of evidence for free road), and the road / curvature limit where that
// is lower; no stop point.
TEST_F(SamplePipeline, ConservativeLimitsCapTheRouteAtTheLowestOcclusionLimit) {
  const SrqConfig& cfg = pipeline_->config();
  const Route& route = pipeline_->route();
  const double v_min =
      std::min(cfg.speed_limits.vehicle.v_occ_min_mps, cfg.speed_limits.pedestrian.v_occ_min_mps);
  const planning::SpeedLimitProfile road =
      planning::computeSpeedLimits({0.0}, {0.0}, {}, std::nullopt, &route, cfg.speed_limits);
  const planning::SpeedLimitProfile c = planning::conservativeLimits(route, 12.0, cfg.speed_limits);
  EXPECT_FALSE(c.stop_s_m.has_value());
  ASSERT_EQ(c.clusters.size(), 1U);
  EXPECT_TRUE(std::isfinite(c.clusters[0].total_risk)) << "the limits message carries it";
  bool road_above = false;
  for (double s = -5.0; s <= route.length_m() + 5.0; s += 0.25) {
    EXPECT_LE(c.vLimitAt(s), v_min) << s;
    EXPECT_DOUBLE_EQ(c.vLimitAt(s), std::min(v_min, road.vLimitAt(s))) << s;
    road_above = road_above || road.vLimitAt(s) > v_min + 1.0;
  }
  EXPECT_TRUE(road_above) << "the cap is not vacuous";
  for (std::size_t k = 0; k < c.s_m.size(); ++k) {
    EXPECT_LE(c.v_limit_mps[k], v_min);
  }
}

}  // namespace
}  // namespace srq::services
