#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "scene_impl.hpp"
#include "srq/base/errors.hpp"

namespace srq::risk {
namespace detail {

namespace {
// Route segments are split into pieces no longer than this so that a bucket holds few of them [m].
constexpr double kMaxSegment_m = 1.0;
}  // namespace

RouteIndex::RouteIndex(const Route& route, double radius_m) : radius_m_(radius_m) {
  const auto& pts = route.path().points();
  const auto& vs = route.path().vertexArcLengths();
  Position2d lo = pts.front();
  Position2d hi = pts.front();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vector2d ab = pts[i + 1] - pts[i];
    const double len = ab.norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / kMaxSegment_m)));
    const Vector2d dir = ab / len;
    for (int k = 0; k < n; ++k) {
      const double t0 = len * k / n;
      const double t1 = len * (k + 1) / n;
      segments_.push_back({pts[i] + t0 * dir, dir, t1 - t0, vs[i] + t0});
    }
    lo = lo.cwiseMin(pts[i + 1]);
    hi = hi.cwiseMax(pts[i + 1]);
  }
  lo.array() -= radius_m + cell_m_;
  hi.array() += radius_m + cell_m_;
  // Keep the bucket grid bounded for very long routes.
  while (((hi.x() - lo.x()) / cell_m_) * ((hi.y() - lo.y()) / cell_m_) > 4.0e6) {
    cell_m_ *= 2.0;
  }
  origin_m_ = lo;
  nx_ = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell_m_));
  ny_ = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell_m_));
  const std::size_t n_buckets = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<std::uint32_t> counts(n_buckets + 1, 0);
  auto forEachBucket = [&](const Segment& sg, auto&& fn) {
    const Position2d b = sg.a + sg.len_m * sg.dir;
    const Position2d mn = sg.a.cwiseMin(b).array() - radius_m_;
    const Position2d mx = sg.a.cwiseMax(b).array() + radius_m_;
    const int x0 = std::max(0, static_cast<int>(std::floor((mn.x() - origin_m_.x()) / cell_m_)));
    const int y0 = std::max(0, static_cast<int>(std::floor((mn.y() - origin_m_.y()) / cell_m_)));
    const int x1 =
        std::min(nx_ - 1, static_cast<int>(std::floor((mx.x() - origin_m_.x()) / cell_m_)));
    const int y1 =
        std::min(ny_ - 1, static_cast<int>(std::floor((mx.y() - origin_m_.y()) / cell_m_)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        fn(static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(x));
      }
    }
  };
  for (const Segment& sg : segments_) {
    forEachBucket(sg, [&](std::size_t b) { ++counts[b + 1]; });
  }
  for (std::size_t b = 0; b < n_buckets; ++b) {
    counts[b + 1] += counts[b];
  }
  bucket_start_ = counts;
  bucket_items_.resize(counts.back());
  std::vector<std::uint32_t> fill(counts.begin(), counts.end() - 1);
  for (std::uint32_t k = 0; k < segments_.size(); ++k) {
    forEachBucket(segments_[k], [&](std::size_t b) { bucket_items_[fill[b]++] = k; });
  }
}

std::optional<FrenetPoint> RouteIndex::project(const Position2d& p) const {
  const int x = static_cast<int>(std::floor((p.x() - origin_m_.x()) / cell_m_));
  const int y = static_cast<int>(std::floor((p.y() - origin_m_.y()) / cell_m_));
  if (x < 0 || y < 0 || x >= nx_ || y >= ny_) {
    return std::nullopt;
  }
  const std::size_t b =
      static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
  double best2 = radius_m_ * radius_m_;
  std::optional<FrenetPoint> best;
  for (std::uint32_t k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k) {
    const Segment& sg = segments_[bucket_items_[k]];
    const Vector2d ap = p - sg.a;
    const double t = std::clamp(ap.dot(sg.dir), 0.0, sg.len_m);
    const Vector2d off = ap - t * sg.dir;
    const double d2 = off.squaredNorm();
    if (d2 <= best2) {
      best2 = d2;
      const double cross = sg.dir.x() * ap.y() - sg.dir.y() * ap.x();
      best = FrenetPoint{sg.s0_m + t, cross >= 0.0 ? std::sqrt(d2) : -std::sqrt(d2)};
    }
  }
  return best;
}

}  // namespace detail

// ----- RiskScene -----------------------------------------------------------------------------

RiskScene::RiskScene(const LaneMap& map, const Route& route, const VisibilityGrid& grid,
                     const EgoState& ego, const RiskOptions& options,
                     const VisibilityGrid* pedestrian_grid)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("risk options: " + why);
  }
  if (grid.cells.size() != grid.geometry.cellCount() || !(grid.geometry.resolution_m > 0.0)) {
    throw InvalidArgument("risk: visibility grid has " + std::to_string(grid.cells.size()) +
                          " cells, geometry says " + std::to_string(grid.geometry.cellCount()));
  }
  if (pedestrian_grid != nullptr &&
      (pedestrian_grid->cells.size() != pedestrian_grid->geometry.cellCount() ||
       !(pedestrian_grid->geometry.resolution_m > 0.0))) {
    throw InvalidArgument("risk: pedestrian visibility grid has " +
                          std::to_string(pedestrian_grid->cells.size()) + " cells, geometry says " +
                          std::to_string(pedestrian_grid->geometry.cellCount()));
  }
  if (route.laneIds().empty()) {
    throw InvalidArgument("risk: empty route");
  }
  if (!std::isfinite(ego.length_m) || ego.length_m < 0.0) {
    throw InvalidArgument("risk: ego length_m is " + std::to_string(ego.length_m) +
                          ", must be finite and >= 0");
  }
  Impl& m = *impl_;
  m.map = &map;
  m.route = &route;
  m.grid = &grid;
  m.pedestrian_grid = pedestrian_grid != nullptr ? pedestrian_grid : &grid;
  m.ego = ego;
  m.options = &options;
  m.t_pred_s = options.t_pred_s;
  m.vehicle_reach_m = options.vehicle_v_max_mps * options.t_pred_s;
  m.ego_s_m = std::clamp(route.projectEgo(ego.position_m).s_m, 0.0, route.length_m());
  m.ego_front_s_m = std::min(route.length_m(), m.ego_s_m + 0.5 * ego.length_m);
  const double v = std::max(0.0, ego.speed_mps);
  // Paper IV-A-2: FRS(x_ego, T_pred) along the route, from the current speed at maximum
  // acceleration.
  m.ego_reach_m =
      v * options.t_pred_s + 0.5 * options.ego_max_accel_mps2 * options.t_pred_s * options.t_pred_s;
  m.filter_distance_m = options.filterDistance_m(v);
  double max_half_width = 0.0;
  for (LaneId id : route.laneIds()) {
    max_half_width = std::max(max_half_width, 0.5 * map.at(id).width_m);
  }
  m.route_index = detail::RouteIndex(route, max_half_width + options.corridor_margin_m + 0.25);
  // Lanes within the search radius, through the map's spatial index (a city map's far lanes
  // are never touched); in id order, so results do not depend on distances' ties.
  m.near_lanes = map.lanesNear(ego.position_m, options.search_radius_m);
  std::sort(m.near_lanes.begin(), m.near_lanes.end());
}

RiskScene::~RiskScene() = default;
RiskScene::RiskScene(RiskScene&&) noexcept = default;
RiskScene& RiskScene::operator=(RiskScene&&) noexcept = default;

const LaneMap& RiskScene::map() const { return *impl_->map; }
const Route& RiskScene::route() const { return *impl_->route; }
const VisibilityGrid& RiskScene::grid() const { return *impl_->grid; }
const VisibilityGrid& RiskScene::pedestrianGrid() const { return *impl_->pedestrian_grid; }
const EgoState& RiskScene::ego() const { return impl_->ego; }
const RiskOptions& RiskScene::options() const { return *impl_->options; }
double RiskScene::egoRouteS_m() const { return impl_->ego_s_m; }
double RiskScene::egoReach_m() const { return impl_->ego_reach_m; }
double RiskScene::filterDistance_m() const { return impl_->filter_distance_m; }

// ----- Impl ----------------------------------------------------------------------------------

detail::LaneSamples& RiskScene::Impl::samples(LaneId id) {
  const auto it = cache.find(id);
  if (it != cache.end()) {
    return it->second;
  }
  detail::LaneSamples ls;
  ls.lane = &map->at(id);
  const Polyline& c = ls.lane->centerline;
  const double len = c.length_m();
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(len / options->node_step_m)));
  ls.step_m = len / static_cast<double>(n);
  ls.p.resize(n + 1);
  ls.state.resize(n + 1);
  ls.route_s.resize(n + 1);
  ls.route_d.resize(n + 1);
  ls.corridor.resize(n + 1);
  ls.ready.assign(n + 1, 0);
  // Hull of the arc-length intervals within the search radius of the ego (circle vs segment).
  const auto& pts = c.points();
  const auto& vs = c.vertexArcLengths();
  const double r = options->search_radius_m;
  double s_lo = std::numeric_limits<double>::infinity();
  double s_hi = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const Vector2d d = pts[k + 1] - pts[k];
    const Vector2d f = pts[k] - ego.position_m;
    const double a = d.squaredNorm();
    const double bq = 2.0 * f.dot(d);
    const double cq = f.squaredNorm() - r * r;
    const double disc = bq * bq - 4.0 * a * cq;
    if (disc < 0.0) {
      continue;
    }
    const double sq = std::sqrt(disc);
    const double t0 = std::max(0.0, (-bq - sq) / (2.0 * a));
    const double t1 = std::min(1.0, (-bq + sq) / (2.0 * a));
    if (t0 > t1) {
      continue;
    }
    const double seg = vs[k + 1] - vs[k];
    s_lo = std::min(s_lo, vs[k] + t0 * seg);
    s_hi = std::max(s_hi, vs[k] + t1 * seg);
  }
  if (s_hi >= s_lo) {
    ls.near_begin = static_cast<std::size_t>(std::floor(s_lo / ls.step_m));
    ls.near_end = std::min(n + 1, static_cast<std::size_t>(std::ceil(s_hi / ls.step_m)) + 1);
  }
  return cache.emplace(id, std::move(ls)).first->second;
}

void RiskScene::Impl::ensure(detail::LaneSamples& ls, std::size_t i0, std::size_t i1) const {
  if (ls.size() == 0) {
    return;
  }
  i1 = std::min(i1, ls.size() - 1);
  const Polyline& c = ls.lane->centerline;
  const auto& pts = c.points();
  const auto& vs = c.vertexArcLengths();
  std::size_t seg = 0;
  bool seg_valid = false;
  for (std::size_t i = i0; i <= i1; ++i) {
    if (ls.ready[i] != 0) {
      continue;
    }
    const double s = std::min(ls.length_m(), ls.s(i));
    if (!seg_valid) {
      seg = static_cast<std::size_t>(
          std::distance(vs.begin(), std::upper_bound(vs.begin(), vs.end(), s)));
      seg = std::min(seg == 0 ? 0 : seg - 1, pts.size() - 2);
      seg_valid = true;
    }
    while (seg + 2 < pts.size() && vs[seg + 1] < s) {
      ++seg;
    }
    const double sl = vs[seg + 1] - vs[seg];
    const double t = sl > 0.0 ? std::clamp((s - vs[seg]) / sl, 0.0, 1.0) : 0.0;
    const Position2d p = pts[seg] + t * (pts[seg + 1] - pts[seg]);
    ls.p[i] = p;
    ls.state[i] = grid->stateAt(p);
    const auto f = route_index.project(p);
    if (f) {
      ls.route_s[i] = static_cast<float>(f->s_m);
      ls.route_d[i] = static_cast<float>(f->d_m);
      ls.corridor[i] = inCorridor(*f) ? 1 : 0;
    } else {
      ls.route_s[i] = std::numeric_limits<float>::quiet_NaN();
      ls.route_d[i] = std::numeric_limits<float>::quiet_NaN();
      ls.corridor[i] = 0;
    }
    ls.ready[i] = 1;
  }
}

bool RiskScene::Impl::nearOccupied(const Position2d& p, double r_m) const {
  if (r_m <= 0.0) {
    return grid->stateAt(p) == CellState::kOccupied;
  }
  const GridGeometry& g = grid->geometry;
  const CellIndex lo = g.cellOfUnchecked(p - Position2d(r_m, r_m));
  const CellIndex hi = g.cellOfUnchecked(p + Position2d(r_m, r_m));
  const double r2 = r_m * r_m;
  for (int y = std::max(0, lo.y()); y <= std::min(g.height - 1, hi.y()); ++y) {
    for (int x = std::max(0, lo.x()); x <= std::min(g.width - 1, hi.x()); ++x) {
      const CellIndex c(x, y);
      if (grid->at(c) != CellState::kOccupied) {
        continue;
      }
      // Distance from p to the cell square.
      const Position2d c0 = g.origin_m + g.resolution_m * Position2d(x, y);
      const double dx = std::max({c0.x() - p.x(), 0.0, p.x() - (c0.x() + g.resolution_m)});
      const double dy = std::max({c0.y() - p.y(), 0.0, p.y() - (c0.y() + g.resolution_m)});
      if (dx * dx + dy * dy < r2) {
        return true;
      }
    }
  }
  return false;
}

bool RiskScene::Impl::inCorridor(const FrenetPoint& f) const {
  if (f.s_m < 0.0 || f.s_m > route->length_m()) {
    return false;
  }
  return std::abs(f.d_m) <= 0.5 * route->widthAt(f.s_m) + options->corridor_margin_m;
}

FrenetPoint RiskScene::Impl::projectOnRoute(const Position2d& p) const {
  const auto f = route_index.project(p);
  return f ? *f : route->path().project(p);
}

double RiskScene::Impl::boundaryS(const Lane& lane, double s_a, double s_b,
                                  CellState a_state) const {
  const double tol = 0.1 * grid->geometry.resolution_m;
  for (int it = 0; it < 30 && std::abs(s_b - s_a) > tol; ++it) {
    const double mid = 0.5 * (s_a + s_b);
    if (grid->stateAt(lane.centerline.pointAt(mid)) == a_state) {
      s_a = mid;
    } else {
      s_b = mid;
    }
  }
  return 0.5 * (s_a + s_b);
}

namespace {
// Bounds of the lane-graph walks: successor/predecessor depth and total pieces.
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxPieces = 512;
}  // namespace

std::optional<detail::ConflictHit> RiskScene::Impl::firstConflict(LaneId id, double s_m,
                                                                  double max_dist_m) {
  detail::LaneSamples& ls = samples(id);
  const Position2d p0 = ls.lane->centerline.pointAt(s_m);
  const auto f0 = route_index.project(p0);
  const bool in0 = f0 && inCorridor(*f0);
  if (in0 && f0->s_m >= ego_s_m) {
    return detail::ConflictHit{0.0, f0->s_m, p0};
  }
  std::optional<detail::ConflictHit> best;
  const auto i0 = static_cast<std::size_t>(std::floor(s_m / ls.step_m)) + 1;
  firstConflictRec(id, i0, -s_m, s_m, max_dist_m, in0, 0, best);
  return best;
}

void RiskScene::Impl::firstConflictRec(LaneId id, std::size_t i0, double base_m, double s_min_m,
                                       double max_dist_m, bool prev_in, int depth,
                                       std::optional<detail::ConflictHit>& best) {
  detail::LaneSamples& ls = samples(id);
  const double i_max = std::floor((max_dist_m - base_m) / ls.step_m) + 1.0;
  if (i_max >= static_cast<double>(i0)) {
    ensure(ls, i0, static_cast<std::size_t>(std::min(i_max, 1e9)));
  }
  for (std::size_t i = i0; i < ls.size(); ++i) {
    const double dist = base_m + ls.s(i);
    if (dist > max_dist_m || (best && dist >= best->distance_m)) {
      return;
    }
    const bool in = ls.corridor[i] != 0;
    // A conflict is an entry into the corridor ahead of the ego; a stretch entered behind the ego
    // (the ego's own lane behind it) is not one.
    if (in && !prev_in && ls.route_s[i] >= ego_s_m) {
      // Refine the entry between the previous point (outside) and this sample (inside).
      double s_out = i > 0 ? std::max(ls.s(i - 1), s_min_m) : ls.s(i);
      double s_in = ls.s(i);
      for (int it = 0; it < 12 && s_in - s_out > 1e-3; ++it) {
        const double mid = 0.5 * (s_out + s_in);
        const auto fm = route_index.project(ls.lane->centerline.pointAt(mid));
        if (fm && inCorridor(*fm)) {
          s_in = mid;
        } else {
          s_out = mid;
        }
      }
      const Position2d p = ls.lane->centerline.pointAt(s_in);
      const FrenetPoint f = projectOnRoute(p);
      const double s_entry = f.s_m >= ego_s_m ? s_in : ls.s(i);
      best = detail::ConflictHit{std::max(0.0, base_m + s_entry),
                                 f.s_m >= ego_s_m ? f.s_m : ls.route_s[i],
                                 f.s_m >= ego_s_m ? p : ls.p[i]};
      return;
    }
    prev_in = in;
  }
  if (depth >= kMaxDepth) {
    return;
  }
  const double next_base = base_m + ls.length_m();
  if (next_base > max_dist_m) {
    return;
  }
  for (LaneId succ : ls.lane->successors) {
    firstConflictRec(succ, 0, next_base, 0.0, max_dist_m, prev_in, depth + 1, best);
  }
}

void RiskScene::Impl::reachPieces(LaneId id, double s_m, double pvs_s_m, double max_dist_m,
                                  std::vector<LanePiece>& out) const {
  struct Item {
    LaneId id;
    double s0;
    double pvs0;
    double remaining;
    int depth;
  };
  std::vector<Item> stack{{id, s_m, pvs_s_m, max_dist_m, 0}};
  while (!stack.empty() && out.size() < kMaxPieces) {
    const Item it = stack.back();
    stack.pop_back();
    const Lane& lane = map->at(it.id);
    const double len = lane.centerline.length_m();
    const double s1 = std::min(len, it.s0 + it.remaining);
    if (s1 > it.s0) {
      out.push_back({it.id, it.s0, s1, it.pvs0});
    }
    const double left = it.remaining - (len - it.s0);
    if (left > 0.0 && it.depth < kMaxDepth) {
      for (LaneId succ : lane.successors) {
        stack.push_back({succ, 0.0, it.pvs0 + (len - it.s0), left, it.depth + 1});
      }
    }
  }
}

}  // namespace srq::risk
