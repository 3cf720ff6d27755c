#pragma once
// One frame through the whole srq chain: mapping with OctoMap fusion across
// frames -> risk assessment -> risk map (the two class layers) -> speed limits -> speed profile.
// The offline tool (`srq process`) and the DDS perception service call this, so their risk images
// agree for the same inputs. The "risk map -> limits -> plan" part is
// planning::riskMapLimits / planFromLimits (srq/planning/risk_grid_limits.hpp), the same
// functions the planner service runs on the received map and the closed-loop eval runs on its
// frames: one chain.
//
// Threading: map() is sequential (it fuses into one OctoMap); assess(), paintRiskMap() and
// planSpeedProfile() are const and may run on other threads while map() processes the next frame
// (`srq process --workers 2`, the perception service's publisher thread).
//
// Stages after mapping: assess() always runs risk -> speed limits (the limits need only the
// route risk profile, not the painted RiskMap); AssessOptions selects whether the two finishing
// stages, RiskMap painting and the Ceres speed plan, run inside assess() too (the default, which
// process() and `srq process` use) or are left for the caller to run later with paintRiskMap() /
// planSpeedProfile() on the same FrameOutput. Either way each field gets the same value: the
// finishing stages are pure functions of fields the limits stage fills.

#include <cstddef>
#include <memory>
#include <string>

#include "srq/base/grid.hpp"
#include "srq/base/point_cloud.hpp"
#include "srq/mapping/mapping_pipeline.hpp"
#include "srq/planning/risk_grid_limits.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/occlusion_memory.hpp"
#include "srq/risk/registration.hpp"
#include "srq/risk/risk_map.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/risk/risk_result.hpp"
#include "srq/risk/route.hpp"
#include "srq/services/config.hpp"

namespace srq::services {

/// Inputs of one frame.
struct FrameInput {
  srq::PointCloud cloud;                                 ///< in its own frame
  srq::Pose3d cloud_pose_map = srq::Pose3d::Identity();  ///< T_map_cloud
  Position3d sensor_origin_cloud = Position3d::Zero();   ///< [m] lidar origin, cloud frame
  risk::EgoState ego;                                    ///< map frame
  double stamp_s = 0.0;                                  ///< [s]
};

/// Wall-clock time of each stage [ms].
struct FrameStageTimes {
  double mapping_ms = 0.0;  ///< MappingPipeline::processFrame (preprocess, OctoMap, raster)
  double memory_ms = 0.0;   ///< risk::updateOcclusionMemory (0 when risk.memory is off)
  double risk_ms = 0.0;     ///< risk::assessRisk (nodes, zones, route profile)
  double paint_ms = 0.0;    ///< risk::paintRiskMap
  double limits_ms = 0.0;   ///< risk::paintRiskLayers + planning::riskMapLimits
  double plan_ms = 0.0;     ///< planning::planFromLimits
  double total() const { return mapping_ms + memory_ms + risk_ms + paint_ms + limits_ms + plan_ms; }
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

/// The occlusion memory's part of a frame (risk.memory; docs/occlusion_memory.md). With the
/// memory on, the risk stage reads `vehicle` and `pedestrian` instead of the plain rasters.
struct FrameMemory {
  bool enabled = false;  ///< risk.memory.enabled: the fields below are filled
  risk::MemoryReset reset = risk::MemoryReset::kNone;  ///< kNone: carried over from the last frame
  std::size_t vehicle_cells_cleared = 0;     ///< OCCLUDED cells no phantom vehicle can be in
  std::size_t pedestrian_cells_cleared = 0;  ///< OCCLUDED cells no phantom pedestrian can be in
  VisibilityGrid vehicle;     ///< the vehicle raster the risk stage reads (cleared cells VISIBLE)
  VisibilityGrid pedestrian;  ///< the pedestrian raster the risk stage reads
};

/// The mapping stage's result (the input of assess()).
struct MappedFrame {
  double stamp_s = 0.0;
  risk::EgoState ego;
  VisibilityGrid visibility;  ///< the pedestrian raster (the one written and published)
  /// The vehicle raster (dynamic PVS); empty = `visibility` serves both (a ready raster).
  VisibilityGrid visibility_vehicle;
  bool scan_degenerate = false;  ///< mapping::MappingFrameResult::scan_degenerate
  Position3d sensor_origin_map = Position3d::Zero();
  FrameMemory memory;     ///< the occlusion memory after this frame (map() with risk.memory on)
  FrameCounts counts;     ///< mapping counts filled
  FrameStageTimes times;  ///< mapping_ms filled
};

/// Which stages after the speed limits assess() runs before returning. The defaults run the whole
/// chain; a caller that needs the limits early (the DDS perception service publishes
/// rt/speed_limits first) turns stages off and runs them later with FramePipeline::paintRiskMap()
/// / planSpeedProfile(), or never (that service does not publish the plan).
struct AssessOptions : Validatable<AssessOptions> {
  /// risk::paintRiskMap -> FrameOutput::risk_map and counts.risk_cells (~0.1-0.7 ms at 500 x 500
  /// cells, risk benchmark). Default true: every output complete, as `srq process` writes it.
  bool paint_risk_map = true;
  /// planning::planSpeedProfile (Ceres) -> FrameOutput::profile (2-11 ms in
  /// the planning benchmark).
  /// Default true, as above.
  bool plan_speed = true;
  /// Never an error: every combination is meaningful.
  // NOLINTNEXTLINE(readability-convert-member-functions-to-static): same shape as every Options
  std::optional<FieldError> Validate() const { return std::nullopt; }
};

/// Everything one frame produces. After assess() with stages turned off, the fields those stages
/// fill keep their defaults (empty risk_map / profile, counts.risk_cells 0, times 0) until the
/// stage runs; `painted` and `planned` say which ran.
struct FrameOutput {
  double stamp_s = 0.0;
  risk::EgoState ego;
  /// The pedestrian raster (mapping::MappingFrameResult::visibility): the pedestrian zones read
  /// it, and it is the raster `srq process` writes and rt/visibility carries.
  VisibilityGrid visibility;
  /// The vehicle raster the dynamic PVS read; empty = `visibility` served both.
  VisibilityGrid visibility_vehicle;
  /// The scan was degenerate (blocked or failing lidar): everything but the sensor's cell and
  /// the footprint is OCCLUDED in both rasters.
  bool scan_degenerate = false;
  Position3d sensor_origin_map = Position3d::Zero();
  /// The occlusion memory (risk.memory): tracked rasters the risk stage read, the reset, counts.
  FrameMemory memory;
  FloatGrid risk_map;  ///< same geometry as `visibility`
  /// The risk map's two class layers on `visibility`'s geometry (risk::paintRiskLayers), always
  /// painted: the limits are sampled from them, and rt/occlusion_risk/grid carries them.
  risk::RiskLayers risk_layers;
  risk::RiskResult risk;
  /// planning::riskMapLimits on `risk_layers` along the route (the assessed route profile where
  /// the corridor leaves the raster), as the planner service computes them from the map.
  planning::SpeedLimitProfile limits;
  /// The route profile the limits were clustered from (sampled from `risk_layers`); empty for a
  /// misregistered frame.
  risk::RouteRiskProfile limits_profile;
  std::size_t samples_beyond_map = 0;  ///< route samples read from risk.route_profile
  planning::SpeedProfile profile;
  double ego_route_s_m = 0.0;  ///< [m] ego projected onto the route
  double ego_route_d_m = 0.0;  ///< [m] signed lateral offset from the route (> 0 left)
  /// [m/s] combined speed limit at the ego's route position (v_limit(ego s)).
  double speed_limit_mps = 0.0;
  /// [m/s] smallest combined limit over the next `FramePipeline::kLookahead_s` of the plan.
  double min_limit_ahead_mps = 0.0;
  FrameStageTimes times;
  FrameCounts counts;
  /// The registration check (risk/registration.hpp) run before the risk stage. When it fails the
  /// frame is `misregistered`: risk is not assessed (risk holds no nodes, zones or profile) and
  /// limits is planning::stopLimits(), so speed_limit_mps and min_limit_ahead_mps are 0.
  risk::RegistrationCheck registration;
  bool painted = false;  ///< risk_map and counts.risk_cells are filled (paintRiskMap ran)
  bool planned = false;  ///< profile is filled (planSpeedProfile ran)

  bool misregistered() const { return !registration.ok(); }
  /// "ok" or "misregistered" (frames.csv, rt/srq/status, summaries).
  const char* status() const { return misregistered() ? "misregistered" : "ok"; }
};

/// The per-frame chain with its state (the fused OctoMap).
class FramePipeline {
 public:
  /// [s] horizon over which FrameOutput::min_limit_ahead_mps is taken (the planner's horizon is
  /// used when it is shorter).
  static constexpr double kLookahead_s = 8.0;

  /// @param route lane ids of the route, each a successor of the one before
  /// @param method the risk method; the pipeline runs with config.forMethod(method) (its
  ///        speed-limit thresholds), which config() returns
  /// @throws ConfigError if !config.IsValid(); RouteError if the route cannot be built
  FramePipeline(const SrqConfig& config, LaneMap lanes, const std::vector<LaneId>& route,
                risk::RiskMethod method = risk::RiskMethod::kSrq);
  ~FramePipeline();
  FramePipeline(FramePipeline&& other) noexcept;
  FramePipeline& operator=(FramePipeline&& other) noexcept;
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  /// map() then assess(); `options` as for assess() (default: the whole chain).
  FrameOutput process(const FrameInput& in, const AssessOptions& options = {});

  /// The mapping stage: fuses the cloud into the OctoMap and rasterises visibility around the
  /// current sensor origin; with risk.memory on, then updates the occlusion memory (the
  /// pipeline's second state across frames) and puts its rasters into MappedFrame::memory.
  /// Sequential, in stamp order (not thread-safe with itself or writeFusedMap()).
  MappedFrame map(const FrameInput& in);

  /// The occlusion memory step alone for a mapped frame (map() calls it; simulators with ready
  /// rasters call it before assess()). No-op when risk.memory is off. Sequential as map().
  void trackOcclusion(MappedFrame& mapped);

  /// Forgets the occlusion memory: the next frame starts from "everything unseen is possible".
  void resetOcclusionMemory();
  /// The occlusion memory's state after the last frame.
  const risk::OcclusionMemory& occlusionMemory() const;

  /// The registration check (config().registration) and, if it passes, risk (paper IV-A..IV-D)
  /// and speed limits (IV-E) for a mapped frame; a misregistered frame gets the stop limit
  /// instead (FrameOutput::registration). With the ego's route position, speed_limit_mps,
  /// min_limit_ahead_mps and all counts but risk_cells; then, as `options` selects (default: both),
  /// paintRiskMap() and planSpeedProfile(). Const and thread-safe: it reads only the lane map,
  /// route and config.
  FrameOutput assess(MappedFrame mapped, const AssessOptions& options = {}) const;

  /// The finishing stage RiskMap painting: fills out.risk_map (the visibility raster's geometry),
  /// counts.risk_cells, times.paint_ms and sets out.painted. Needs only what assess() always
  /// fills; running it again recomputes the same values. Const and thread-safe as assess().
  void paintRiskMap(FrameOutput& out) const;

  /// The finishing stage speed planning: the Ceres profile from the ego state under out.limits;
  /// fills out.profile, times.plan_ms and sets out.planned. Needs only what assess() always
  /// fills; running it again recomputes the same values. Const and thread-safe as assess().
  void planSpeedProfile(FrameOutput& out) const;

  /// The same chain from a ready visibility raster (simulators, `srq risk` scenarios with a PGM);
  /// `vehicle_visibility`, when given, is the vehicle raster (`visibility` is then the pedestrian
  /// one, as map() gives them); nullptr = one raster for both. Memoryless (const): a caller that
  /// wants the occlusion memory builds a MappedFrame, calls trackOcclusion(), then assess().
  FrameOutput assessVisibility(const VisibilityGrid& visibility, const risk::EgoState& ego,
                               double stamp_s, const AssessOptions& options = {},
                               const VisibilityGrid* vehicle_visibility = nullptr) const;

  /// Writes the fused OctoMap as a binary .bt (octovis opens it). @throws IoError naming the file.
  void writeFusedMap(const std::string& path) const;

  const SrqConfig& config() const;
  const LaneMap& laneMap() const;
  const Route& route() const;
  /// Replaces the route from the next assessed frame (a route received at run time); the fused
  /// map and every other state stay. Not thread-safe with assess() or paintRiskMap().
  /// @throws RouteError as the constructor does; the old route stays then.
  void setRoute(const std::vector<LaneId>& route);
  risk::RiskMethod method() const;
  std::size_t framesMapped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::services
