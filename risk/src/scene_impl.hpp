#pragma once
// Private to risk/src: the shared precomputation behind RiskScene (route corridor index, lanes
// sampled against the raster) and the lane-graph walks the stages have in common.

#include <cstdint>
#include <limits>
#include <optional>
#include <unordered_map>
#include <vector>

#include "srq/risk/phantom_zones.hpp"
#include "srq/risk/risk_scene.hpp"

namespace srq::risk::detail {

/// Nearest-segment lookup on the route path within a fixed radius, through a uniform bucket grid.
class RouteIndex {
 public:
  RouteIndex() = default;
  RouteIndex(const Route& route, double radius_m);
  /// Frenet position of p on the route when p lies within radius of the path (segments only, no
  /// extension beyond the ends); nullopt otherwise.
  std::optional<FrenetPoint> project(const Position2d& p) const;
  double radius_m() const { return radius_m_; }

 private:
  struct Segment {
    Position2d a;
    Vector2d dir;  // unit
    double len_m;
    double s0_m;
  };
  std::vector<Segment> segments_;
  Position2d origin_m_{0.0, 0.0};
  double cell_m_ = 1.0;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<std::uint32_t> bucket_start_;
  std::vector<std::uint32_t> bucket_items_;
  double radius_m_ = 0.0;
};

/// One lane's centerline sampled every ~node_step_m (exact spacing length / n). Samples are
/// evaluated lazily (RiskScene::Impl::ensure) so that long lanes far from the ego cost nothing.
struct LaneSamples {
  const Lane* lane = nullptr;
  double step_m = 0.5;
  std::vector<Position2d> p;
  std::vector<CellState> state;
  std::vector<float> route_s;          // NaN when not near the route
  std::vector<float> route_d;          // NaN when not near the route
  std::vector<std::uint8_t> corridor;  // 1 inside the route corridor
  std::vector<std::uint8_t> ready;     // 1 once the sample is evaluated
  std::size_t near_begin = 0;          // samples [near_begin, near_end) lie within the search
  std::size_t near_end = 0;            // radius of the ego (hull)
  std::size_t size() const { return p.size(); }
  double s(std::size_t i) const { return static_cast<double>(i) * step_m; }
  double length_m() const { return lane->centerline.length_m(); }
};

/// First point where a phantom's path enters the route corridor ahead of the ego.
struct ConflictHit {
  double distance_m = 0.0;  // along the lane graph from the start
  double route_s_m = 0.0;
  Position2d position_m{0.0, 0.0};
};

}  // namespace srq::risk::detail

namespace srq::risk {

struct RiskScene::Impl {
  const LaneMap* map = nullptr;
  const Route* route = nullptr;
  const VisibilityGrid* grid = nullptr;
  const VisibilityGrid* pedestrian_grid = nullptr;  // == grid unless the scene got its own
  EgoState ego;
  const RiskOptions* options = nullptr;
  double ego_s_m = 0.0;
  double ego_front_s_m = 0.0;  // route s of the ego's front: ego_s_m + length / 2
  double ego_reach_m = 0.0;
  double filter_distance_m = 0.0;
  double t_pred_s = 0.0;
  double vehicle_reach_m = 0.0;  // v_max T
  detail::RouteIndex route_index;
  std::vector<LaneId> near_lanes;  // lanes within search radius of the ego, sorted by id
  std::unordered_map<LaneId, detail::LaneSamples> cache;

  /// The lane's sample table (allocated on first use; evaluate ranges with ensure()).
  detail::LaneSamples& samples(LaneId id);
  /// Evaluates samples [i0, i1] (clamped) of `ls`.
  void ensure(detail::LaneSamples& ls, std::size_t i0, std::size_t i1) const;
  CellState stateAt(const Position2d& p) const { return grid->stateAt(p); }
  /// True if an occupied cell lies within r of p.
  bool nearOccupied(const Position2d& p, double r_m) const;
  /// Inside the route corridor (|d| <= half route width + margin) and within the route's ends.
  bool inCorridor(const FrenetPoint& f) const;
  /// Route Frenet position of p: the index when near, otherwise the full projection.
  FrenetPoint projectOnRoute(const Position2d& p) const;
  /// Lane s in (s_a, s_b) where the state changes from `a_state` (at s_a) to something else,
  /// refined by bisection to a tenth of a cell.
  double boundaryS(const Lane& lane, double s_a, double s_b, CellState a_state) const;

  /// Earliest corridor entry ahead of the ego within max_dist along every successor branch,
  /// starting at lane s on lane `id`.
  std::optional<detail::ConflictHit> firstConflict(LaneId id, double s_m, double max_dist_m);
  /// Pieces covering (s, s + max_dist] downstream over every successor branch; PVS s starts at
  /// pvs_s_m.
  void reachPieces(LaneId id, double s_m, double pvs_s_m, double max_dist_m,
                   std::vector<LanePiece>& out) const;

 private:
  void firstConflictRec(LaneId id, std::size_t i0, double base_m, double s_min_m, double max_dist_m,
                        bool prev_in, int depth, std::optional<detail::ConflictHit>& best);
};

}  // namespace srq::risk
