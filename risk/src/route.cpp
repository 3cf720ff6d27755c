#include "srq/risk/route.hpp"

#include <algorithm>

#include "srq/base/errors.hpp"

namespace srq {
namespace {
// A successor's first point closer than this to the previous lane's last point is the same
// point and is not repeated in the concatenated path [m].
constexpr double kJoinTolerance_m = 1e-3;
}  // namespace

Route Route::build(const LaneMap& map, const std::vector<LaneId>& lane_ids) {
  if (lane_ids.empty()) {
    throw RouteError("route: no lane ids given");
  }
  Route route;
  std::vector<Position2d> points;
  std::vector<std::size_t> start_vertex;
  for (std::size_t k = 0; k < lane_ids.size(); ++k) {
    const Lane* lane = map.find(lane_ids[k]);
    if (lane == nullptr) {
      throw RouteError("route: lane " + std::to_string(lane_ids[k]) + " (position " +
                       std::to_string(k) + ") is not in the lane map");
    }
    if (k > 0) {
      const Lane& prev = map.at(lane_ids[k - 1]);
      if (std::find(prev.successors.begin(), prev.successors.end(), lane->id) ==
          prev.successors.end()) {
        // Name the valid choices: the usual mistake is a lane id from a neighbouring branch.
        std::string valid;
        for (const LaneId s : prev.successors) {
          valid += (valid.empty() ? "" : ", ") + std::to_string(s);
        }
        throw RouteError(
            "route: lane " + std::to_string(lane->id) + " (position " + std::to_string(k) +
            ") is not a successor of lane " + std::to_string(prev.id) +
            (valid.empty()
                 ? std::string(" (lane ") + std::to_string(prev.id) + " has no successors)"
                 : "; its successors: " + valid));
      }
    }
    // Vertex index at which this lane begins (its first point, or the shared join point).
    const Position2d& first = lane->centerline.points().front();
    const bool shared = !points.empty() && (first - points.back()).norm() <= kJoinTolerance_m;
    start_vertex.push_back(shared ? points.size() - 1 : points.size());
    for (const Position2d& p : lane->centerline.points()) {
      if (points.empty() || (p - points.back()).norm() > kJoinTolerance_m) {
        points.push_back(p);
      }
    }
    route.widths_m_.push_back(lane->width_m);
    route.speed_limits_mps_.push_back(lane->speed_limit_mps);
  }
  route.lane_ids_ = lane_ids;
  route.path_ = Polyline(std::move(points));
  // Lane k starts where the path passes lane k's first centerline point.
  route.lane_start_s_.clear();
  for (std::size_t v : start_vertex) {
    route.lane_start_s_.push_back(route.path_.vertexArcLengths()[v]);
  }
  route.lane_start_s_.push_back(route.path_.length_m());
  return route;
}

std::size_t Route::laneIndexAt(double s_m) const {
  const auto it = std::upper_bound(lane_start_s_.begin(), lane_start_s_.end() - 1, s_m);
  const auto idx = static_cast<std::size_t>(std::distance(lane_start_s_.begin(), it));
  return std::clamp<std::size_t>(idx == 0 ? 0 : idx - 1, 0, lane_ids_.size() - 1);
}

double Route::widthAt(double s_m) const { return widths_m_[laneIndexAt(s_m)]; }

double Route::speedLimitAt(double s_m) const { return speed_limits_mps_[laneIndexAt(s_m)]; }

}  // namespace srq
