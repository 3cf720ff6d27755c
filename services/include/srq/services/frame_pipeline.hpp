#pragma once
// One frame through the whole srq chain (DESIGN data flow): mapping with OctoMap fusion across
// frames -> risk assessment -> RiskMap painting -> speed limits -> speed profile. The offline tool
// (`srq process`), the DDS perception service and the closed-loop simulator all call this, so
// their risk images agree for the same inputs.
//
// Threading: map() is sequential (it fuses into one OctoMap); assess() is const and may run on
// another thread while map() processes the next frame (`srq process --workers 2`).

#include <cstddef>
#include <memory>
#include <string>

#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/mapping/point_cloud.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/grid.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/route.hpp"
#include "srq/services/config.hpp"

namespace srq::services {

/// Inputs of one frame.
struct FrameInput {
  mapping::PointCloud cloud;                                     ///< in its own frame
  mapping::Pose3d cloud_pose_map = mapping::Pose3d::Identity();  ///< T_map_cloud
  Position3d sensor_origin_cloud = Position3d::Zero();           ///< [m] lidar origin, cloud frame
  risk::EgoState ego;                                            ///< map frame
  double stamp_s = 0.0;                                          ///< [s]
};

/// Wall-clock time of each stage [ms].
struct FrameStageTimes {
  double mapping_ms = 0.0;  ///< MappingPipeline::processFrame (preprocess, OctoMap, raster)
  double risk_ms = 0.0;     ///< risk::assessRisk (nodes, zones, route profile)
  double paint_ms = 0.0;    ///< risk::paintRiskMap
  double limits_ms = 0.0;   ///< planning::computeSpeedLimits
  double plan_ms = 0.0;     ///< planning::planSpeedProfile
  double total() const { return mapping_ms + risk_ms + paint_ms + limits_ms + plan_ms; }
};

/// Sizes of one frame's results.
struct FrameCounts {
  std::size_t points_in = 0;      ///< points of the input cloud
  std::size_t points_mapped = 0;  ///< non-ground points inserted into the OctoMap
  std::size_t cells_occupied = 0;
  std::size_t cells_visible = 0;
  std::size_t cells_occluded = 0;
  std::size_t nodes = 0;  ///< intersecting nodes (after the clearance rule)
  std::size_t nodes_static = 0;
  std::size_t nodes_relevant = 0;
  std::size_t dynamic_pvs = 0;       ///< dynamic PVS kept after the filter
  std::size_t pedestrian_lines = 0;  ///< phantom pedestrian approach lines with occluded runs
  std::size_t risk_cells = 0;        ///< RiskMap cells with risk > 0
  /// PVS count reported in frames.csv: dynamic PVS + (1 if there is a static PVS).
  std::size_t pvsCount(bool has_static) const { return dynamic_pvs + (has_static ? 1 : 0); }
};

/// The mapping stage's result (the input of assess()).
struct MappedFrame {
  double stamp_s = 0.0;
  risk::EgoState ego;
  VisibilityGrid visibility;
  Position3d sensor_origin_map = Position3d::Zero();
  FrameCounts counts;     ///< mapping counts filled
  FrameStageTimes times;  ///< mapping_ms filled
};

/// Everything one frame produces.
struct FrameOutput {
  double stamp_s = 0.0;
  risk::EgoState ego;
  VisibilityGrid visibility;
  Position3d sensor_origin_map = Position3d::Zero();
  FloatGrid risk_map;  ///< same geometry as `visibility`
  risk::RiskResult risk;
  planning::SpeedLimitProfile limits;
  planning::SpeedProfile profile;
  double ego_route_s_m = 0.0;  ///< [m] ego projected onto the route
  double ego_route_d_m = 0.0;  ///< [m] signed lateral offset from the route (> 0 left)
  /// [m/s] combined speed limit at the ego's route position (v_limit(ego s)).
  double speed_limit_mps = 0.0;
  /// [m/s] smallest combined limit over the next `FramePipeline::kLookahead_s` of the plan.
  double min_limit_ahead_mps = 0.0;
  FrameStageTimes times;
  FrameCounts counts;
};

/// The per-frame chain with its state (the fused OctoMap).
class FramePipeline {
 public:
  /// [s] horizon over which FrameOutput::min_limit_ahead_mps is taken (the planner's horizon is
  /// used when it is shorter).
  static constexpr double kLookahead_s = 8.0;

  /// @param route lane ids of the route, each a successor of the one before
  /// @throws ConfigError if !config.IsValid(); RouteError if the route cannot be built
  FramePipeline(const SrqConfig& config, LaneMap lanes, const std::vector<LaneId>& route,
                risk::RiskMethod method = risk::RiskMethod::kSrq);
  ~FramePipeline();
  FramePipeline(FramePipeline&&) noexcept;
  FramePipeline& operator=(FramePipeline&&) noexcept;
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  /// map() then assess().
  FrameOutput process(const FrameInput& in);

  /// The mapping stage: fuses the cloud into the OctoMap and rasterises visibility around the
  /// current sensor origin. Sequential (not thread-safe with itself or writeFusedMap()).
  MappedFrame map(const FrameInput& in);

  /// Risk, painting, speed limits and planning for a mapped frame. Const and thread-safe: it reads
  /// only the lane map, route and config.
  FrameOutput assess(MappedFrame mapped) const;

  /// The same chain from a ready visibility raster (simulators, `srq risk` scenarios with a PGM).
  FrameOutput assessVisibility(const VisibilityGrid& visibility, const risk::EgoState& ego,
                               double stamp_s) const;

  /// Writes the fused OctoMap as a binary .bt (octovis opens it). @throws IoError naming the file.
  void writeFusedMap(const std::string& path) const;

  const SrqConfig& config() const;
  const LaneMap& laneMap() const;
  const Route& route() const;
  risk::RiskMethod method() const;
  std::size_t framesMapped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::services
