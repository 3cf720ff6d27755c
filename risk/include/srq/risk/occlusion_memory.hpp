#pragma once
// Occlusion memory: where a phantom road user can still be, reasoned across frames. The paper
// assesses each frame on its own (IV-A..IV-D) and names sequential reasoning as future work
// (VI). Space the lidar saw empty a moment ago cannot hold a phantom that has stayed hidden
// unless one could have reached it since; this component keeps, in the map frame, the set of
// places a hidden agent can be now:
//
//   P_k = (P_{k-1} grown by the motion bound over dt) minus VISIBLE_k, with P_0 = not VISIBLE_0,
//
// where everything never seen (outside the earlier rasters, lanes not tracked before) is in
// P_{k-1}. Phantom vehicles move at most v_max forward along their lane (through successors);
// phantom pedestrians at most v_ped in any direction. The result is given to the risk stage as
// rasters: an OCCLUDED cell where no phantom of the class can be is turned VISIBLE, so nodes,
// dynamic PVS and PPZ (nodes.hpp, phantom_zones.hpp) cover exactly the reachable part of each
// occluded stretch. docs/occlusion_memory.md derives what this does to s_s, s_e and v_max.
//
// Pure: updateOcclusionMemory() maps (previous state, frame) to (new state, rasters); the state
// is a plain value. No PCL, OctoMap or OpenCV.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "srq/base/grid.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/risk_options.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk {

/// Why updateOcclusionMemory() restarted from "everything unseen is possible" (the memoryless
/// result) instead of carrying the previous frame over.
enum class MemoryReset : std::uint8_t {
  kNone,                ///< carried over
  kFirstFrame,          ///< no previous state
  kStampNotIncreasing,  ///< stamp <= previous stamp, or not finite (reordered or replayed input)
  kStampGap,            ///< stamp - previous stamp > max_gap_s
  kPoseJump,            ///< ego moved farther than the pose-jump rule allows
  kMapChanged,          ///< the lane map differs from the one the state was built on
  kRouteChanged,        ///< the route's lane ids differ
  kDegenerateScan,      ///< the scan was degenerate (blocked or failing lidar)
  kGridChanged,         ///< raster resolution or size changed, or rasters of unequal geometry
  /// The frame failed the registration check (risk/registration.hpp): its pose, route or raster
  /// do not line up, so nothing it saw can be placed. Set by the caller (FramePipeline), which
  /// then drops the state: the next frame is a first frame.
  kMisregistered,
};
/// "none", "first-frame", "stamp-not-increasing", "stamp-gap", "pose-jump", "map-changed",
/// "route-changed", "degenerate-scan", "grid-changed", "misregistered".
std::string_view toString(MemoryReset reset);

/// A closed interval of lane arc length [m].
struct LaneInterval {
  double lo_m = 0.0;
  double hi_m = 0.0;
};

/// The reachable phantom set on one lane: sorted disjoint intervals of lane s where a hidden
/// phantom vehicle can be now.
struct TrackedLane {
  LaneId id = 0;
  std::vector<LaneInterval> possible;
};

/// What a state carried across frames (the occlusion memory, the particle filter) records of
/// the frame it describes, so that the next update can tell whether it follows that frame (the
/// reset rules of docs/occlusion_memory.md). Default: no state (the next update is a first
/// frame).
struct FrameSequenceState {
  bool valid = false;
  double stamp_s = 0.0;                 ///< [s] stamp of the frame it describes
  Position2d ego_position_m{0.0, 0.0};  ///< [m] ego position at that frame
  std::uint64_t map_key = 0;            ///< laneMapKey() of the lane map
  std::vector<LaneId> route;            ///< the route's lane ids
  std::size_t frames = 0;               ///< frames carried over since the last reset
};

/// The memory's state: a plain value, copied between frames. Default: no state (the next update
/// is a first frame).
struct OcclusionMemory : FrameSequenceState {
  GridGeometry grid;  ///< geometry of that frame's rasters
  /// Phantom vehicles: lanes that meet the raster window, by id. A lane not listed is all
  /// possible.
  std::vector<TrackedLane> lanes;
  /// Phantom pedestrians: the tracked region (a sub-raster of `grid`, same lattice) and per cell
  /// a lower bound [m] on the distance from any point of the cell to where a hidden pedestrian can
  /// be. 0 = a phantom can be in the cell; cells outside the region are all possible.
  GridGeometry pedestrian_region;
  std::vector<float> pedestrian_clear_m;
};

/// One frame's update: the new state and the rasters the risk stage reads.
struct OcclusionMemoryUpdate {
  OcclusionMemory memory;
  /// The vehicle raster with OCCLUDED lane cells where no phantom vehicle can be set VISIBLE;
  /// on a reset the input raster unchanged.
  VisibilityGrid vehicle;
  /// The pedestrian raster, likewise for phantom pedestrians.
  VisibilityGrid pedestrian;
  MemoryReset reset = MemoryReset::kNone;
  std::size_t vehicle_cells_cleared = 0;     ///< OCCLUDED cells turned VISIBLE (vehicle raster)
  std::size_t pedestrian_cells_cleared = 0;  ///< the same in the pedestrian raster
};

/// A fingerprint of a lane map (ids, links and centerline geometry), so a state built on one map
/// is never carried over to another: LaneMap::fingerprint(), computed once when the map is built,
/// so checking it every frame costs nothing on a city-sized map.
std::uint64_t laneMapKey(const LaneMap& map);

/// One step of the memory (see the file comment). `vehicle` and `pedestrian` are the frame's two
/// rasters (the same raster twice is fine); both must have the same geometry. Speed bounds and
/// T_pred come from `risk` (vehicle_v_max_mps, pedestrian_v_max_mps), the same bounds SRQ uses.
/// The reset rules (MemoryReset) are checked in the order of that enum; on any reset the state
/// restarts from this frame alone and the rasters returned equal the inputs bit for bit.
/// @throws InvalidArgument if options or risk options are invalid, or a raster's cell count does
///         not match its geometry.
OcclusionMemoryUpdate updateOcclusionMemory(const OcclusionMemory& previous, const LaneMap& map,
                                            const Route& route, const VisibilityGrid& vehicle,
                                            const VisibilityGrid& pedestrian, const EgoState& ego,
                                            double stamp_s, bool scan_degenerate,
                                            const RiskOptions& risk,
                                            const OcclusionMemoryOptions& options);

/// Whether a phantom vehicle can be at lane s `s_m` of a tracked lane (inside one of its
/// intervals, ends included).
bool isPossible(const TrackedLane& lane, double s_m);

/// The tracked lane of `memory` with this id, or nullptr (an untracked lane is all possible).
const TrackedLane* findTrackedLane(const OcclusionMemory& memory, LaneId id);

}  // namespace srq::risk
