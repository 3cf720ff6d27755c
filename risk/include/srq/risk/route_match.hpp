#pragma once
// The route a recorded drive followed, found from its ego poses: map matching on the lane graph.
//
// Every pose is matched to the lanes whose centerline passes near it with a similar heading; the
// lane of each pose is then chosen jointly (a shortest path over the poses, Viterbi style) so that
// consecutive poses lie on the same lane or on lanes joined by successor links. The lanes driven,
// with the lanes bridged between poses, form the route; it is extended behind the first pose and
// ahead of the last one along unique predecessor / successor links, because the risk stage looks
// ahead of the ego (paper Sec. III: the route is the path the ego will drive).
//
// A drive the lane graph cannot explain is an error, never a guessed route: a pose on no lane, two
// poses no successor chain joins (a lane change, a gap in the map's links) and a pose that two
// lanes off the resulting route fit equally well each throw RouteError naming the frame and stamp.

#include <cstddef>
#include <string>
#include <vector>

#include "srq/base/types.hpp"
#include "srq/risk/lane_map.hpp"

namespace srq {

/// One ego pose of a drive, in the lane map's frame.
struct RoutePose {
  double stamp_s = 0.0;             ///< [s] names the pose in error messages
  Position2d position_m{0.0, 0.0};  ///< [m] vehicle reference point (its centre is best)
  double yaw_rad = 0.0;             ///< [rad] heading, 0 = +x, CCW positive
};

/// Map-matching parameters. The defaults fit lanes of 2.5-4 m and poses at 10 Hz or sparser.
struct RouteMatchOptions {
  /// [m] lanes whose centerline passes within this distance of a pose are its candidates.
  double search_radius_m = 6.0;
  /// [m] a pose may lie this far outside its lane's half width (pose and map error).
  double lateral_margin_m = 0.5;
  /// [rad] largest heading difference between pose and lane (45 deg: a lane followed, not crossed).
  double max_heading_error_rad = 0.7853981633974483;
  /// [m] a pose may project this far before a lane's start or beyond its end (poses at a join).
  double end_tolerance_m = 1.0;
  /// [m/rad] weight of the heading error against the lateral offset in a pose's cost
  /// (cost [m] = |lateral offset| + weight * |heading error| + distance outside the lane's ends).
  double heading_weight_m_per_rad = 2.0;
  /// [m] two lanes whose best drives differ by less than this cost are equally good: ambiguous.
  double ambiguity_margin_m = 0.05;
  /// Most lanes a successor chain may pass between the lanes of two consecutive poses (sparse
  /// poses skip short lanes).
  std::size_t max_bridge_lanes = 3;
  /// [m] route length wanted ahead of the last pose, along unique successors (stops at a branch).
  double extend_ahead_m = 100.0;
  /// [m] route length wanted behind the first pose, along unique predecessors: keeps the first
  /// pose's route s positive under pose noise.
  double extend_behind_m = 20.0;
};

/// The matched route.
struct RouteMatch {
  /// The route: lane ids, each a successor of the one before (Route::build accepts it).
  std::vector<LaneId> lane_ids;
  /// Lane of each pose (same order as the poses).
  std::vector<LaneId> pose_lane_ids;
  /// Index into lane_ids of the first pose's lane and of the last pose's lane.
  std::size_t first_driven = 0;
  std::size_t last_driven = 0;
  /// Why the extension ahead stopped short of extend_ahead_m ("" when it did not): a branch (the
  /// drive does not say which successor) or the end of the map.
  std::string ahead_note;
};

/// Matches a drive to the lane graph.
/// @param poses in driving order (at least one).
/// @throws RouteError naming the frame (position in `poses`) and stamp when no pose is given, a
///         pose lies on no lane, consecutive poses are joined by no successor chain of at most
///         max_bridge_lanes lanes, or a lane not on the result fits a pose as well as the route.
/// @throws InvalidArgument when an option is out of range (not finite, negative, zero radius).
RouteMatch matchRoute(const LaneMap& map, const std::vector<RoutePose>& poses,
                      const RouteMatchOptions& options = {});

}  // namespace srq
