#pragma once
// Registration check: do the ego state, the route, the lane map and the visibility raster
// describe the same place? SRQ (paper IV) assumes they do: nodes are where lanes meet the
// raster's occlusion boundaries, and the route risk is read along the route from the ego's route
// position. A wrong map projection origin, poses in another frame or a wrong route give an ego
// beside (or kilometres from) its route and a raster that does not cover the lanes; every lane
// then looks free of nodes and the risk is zero. Such a frame must not be assessed at all: its
// result would be the road speed, the least conservative answer there is.

#include <optional>
#include <string>
#include <string_view>

#include "srq/base/errors.hpp"
#include "srq/base/grid.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk {

/// Tolerances of checkRegistration(). Defaults are generous: they must never flag a correctly
/// registered frame (lane changes, turns, a route planned from the last junction), only a setup
/// error. A frame that fails the check is `misregistered`: it is not assessed and its speed limit
/// is a stop (0 m/s along the whole route), never the road speed and not v_occ_min either,
/// because v_occ_min is the paper's limit for a scene whose risk was assessed (IV-E), and nothing
/// is known about a misregistered one.
struct RegistrationOptions : Validatable<RegistrationOptions> {
  /// [m] the ego's distance from the route path may exceed half the lane width by this much. 2 m:
  /// the vehicle centre stays within this while changing into a 3.5 m neighbour lane.
  double lateral_tolerance_m = 2.0;
  /// [rad] largest difference between the ego heading and the route heading at the ego. 90 deg:
  /// more is driving against the route.
  double max_heading_error_rad = 1.5707963267948966;
  /// [m] the route may start at most this far ahead of the ego (ego route s >= -this). The ego
  /// centre sits a little before the first lane's start when it waits at the lane's stop line.
  double max_start_ahead_m = 5.0;
  /// [m] the route may start at most this far behind the ego (ego route s <= this). A route is
  /// the lanes ahead of the ego; 500 m leaves room for one route given for a whole recording.
  double max_start_behind_m = 500.0;
  /// [m] the ego may be at most this far past the route's end (ego route s <= length + this).
  double max_past_end_m = 5.0;
  /// [m] lane centerline samples within this distance of the ego are tested against the raster.
  double overlap_radius_m = 30.0;
  /// [m] step of those samples along each centerline.
  double overlap_step_m = 1.0;
  /// [-] at least this share of those samples must lie in observed cells (visible or occupied).
  /// On the bundled Argoverse 2 sample it is about 0.6; a raster built around another place
  /// covers none of the ego's lanes. 0.05 still passes a scan whose lanes are mostly occluded by
  /// queued vehicles (those cells are occupied, i.e. observed) and fails a raster that is not at
  /// the ego.
  double min_observed_lane_fraction = 0.05;

  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// What checkRegistration() found wrong first (in the order of the checks).
enum class RegistrationIssue {
  kNone,
  kRouteStartsAhead,  ///< ego route s < -max_start_ahead_m
  kRouteFarBehind,    ///< ego route s > max_start_behind_m
  kPastRouteEnd,      ///< ego route s > route length + max_past_end_m
  kOffRoute,          ///< |d| > lane half width + lateral_tolerance_m
  kAgainstRoute,      ///< heading error > max_heading_error_rad
  kNoLaneOverlap,     ///< observed share of nearby lane samples < min_observed_lane_fraction
};

/// "ok", "route_starts_ahead", "route_far_behind", "past_route_end", "off_route",
/// "against_route", "no_lane_overlap".
std::string_view toString(RegistrationIssue issue);

/// The check's verdict with the quantities it measured (for logs and tests).
struct RegistrationCheck {
  RegistrationIssue issue = RegistrationIssue::kNone;
  std::string reason;              ///< one line naming the failed test and its numbers; "" if ok
  double ego_route_s_m = 0.0;      ///< [m] ego projected onto the route (may be < 0 or > length)
  double ego_route_d_m = 0.0;      ///< [m] signed lateral offset (> 0 left)
  double half_width_m = 0.0;       ///< [m] half the route lane width at the ego
  double heading_error_rad = 0.0;  ///< [rad] |ego yaw - route heading| wrapped to [0, pi]
  std::size_t lane_samples = 0;    ///< lane samples within overlap_radius_m of the ego
  double observed_lane_fraction = 0.0;  ///< [-] share of them in observed cells
  bool ok() const { return issue == RegistrationIssue::kNone; }
};

/// Runs the checks in the order of RegistrationIssue and reports the first failure. Pure.
/// @throws InvalidArgument if !options.IsValid() or the route is empty.
RegistrationCheck checkRegistration(const LaneMap& lanes, const Route& route,
                                    const VisibilityGrid& visibility, const EgoState& ego,
                                    const RegistrationOptions& options);

}  // namespace srq::risk
