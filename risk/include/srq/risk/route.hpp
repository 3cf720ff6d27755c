#pragma once
// The ego route: an ordered chain of lanes concatenated into one path with its own arc length.

#include <optional>
#include <vector>

#include "srq/risk/lane_map.hpp"

namespace srq {

/// A route through a LaneMap. Its path is the concatenation of the lanes' centerlines; s = 0 at
/// the start of the first lane.
class Route {
 public:
  Route() = default;

  /// Builds the route from lane ids, each a successor of the one before.
  /// @throws RouteError naming the lane if an id is unknown, the list is empty, or lane k+1 is not
  ///         a successor of lane k.
  static Route build(const LaneMap& map, const std::vector<LaneId>& lane_ids);

  const std::vector<LaneId>& laneIds() const { return lane_ids_; }
  const Polyline& path() const { return path_; }
  double length_m() const { return path_.length_m(); }
  /// Route s [m] at which lane k of laneIds() begins; size laneIds().size() + 1 (last = length).
  const std::vector<double>& laneStarts_m() const { return lane_start_s_; }

  /// Index into laneIds() of the lane containing route s (clamped to the route).
  std::size_t laneIndexAt(double s_m) const;
  /// Lane width at route s [m].
  double widthAt(double s_m) const;
  /// Road speed limit at route s [m/s].
  double speedLimitAt(double s_m) const;

  /// Frenet projection of the ego position onto the route path.
  FrenetPoint projectEgo(const Position2d& ego) const { return path_.project(ego); }

 private:
  std::vector<LaneId> lane_ids_;
  std::vector<double> lane_start_s_;
  std::vector<double> widths_m_;
  std::vector<double> speed_limits_mps_;
  Polyline path_;
};

}  // namespace srq
