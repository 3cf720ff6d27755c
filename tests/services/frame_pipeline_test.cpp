#include "srq/services/frame_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "services/test_utils.hpp"
#include "srq/mapping/cloud_io.hpp"
#include "srq/risk/errors.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/services/recording.hpp"

namespace srq::services {
namespace {

const std::string kSample = SRQ_DATA_DIR "/samples/av2_7fab2350";

FrameInput inputOf(const Recording& rec, std::size_t k) {
  const RecordingFrame& f = rec.frames[k];
  FrameInput in;
  in.cloud = mapping::readCloud(f.cloud_file, *mapping::cloudFormatFromName(f.format));
  in.cloud_pose_map = rec.cloudPoseMap(f);
  in.sensor_origin_cloud = rec.sensorOriginCloud();
  in.ego = rec.egoState(f);
  in.stamp_s = f.stamp_s;
  return in;
}

LaneMap sampleLanes(const Recording& rec) {
  return loadLaneMap(rec.lane_map.file, *parseLaneMapFormat(rec.lane_map.format));
}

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
    // Every knot of the plan respects the combined limit (issue 5: within 0.05 m/s).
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
  const FrameOutput again = pipeline_->assessVisibility(o.visibility, o.ego, o.stamp_s);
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

TEST(FramePipeline, RejectsAnInvalidConfigAndABadRoute) {
  const Recording rec = loadRecording(kSample);
  SrqConfig cfg = defaultConfig();
  cfg.risk.t_pred_s = -1.0;
  EXPECT_THROW(FramePipeline(cfg, sampleLanes(rec), rec.route), ConfigError);
  EXPECT_THROW(FramePipeline(defaultConfig(), sampleLanes(rec), {38114426, 38109824}), RouteError);
}

}  // namespace
}  // namespace srq::services
