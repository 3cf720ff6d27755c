#include "srq/risk/phantom_zones.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "nodes_impl.hpp"
#include "scene_impl.hpp"
#include "srq/risk/srq.hpp"
#include "srq_fast.hpp"
#include "zones_impl.hpp"

namespace srq::risk {

double DynamicPvs::longitudinalRisk(double pvs_s_m) const {
  switch (model) {
    case PvsModel::kSrq:
      // Paper eq. o: (s_e - s_s) g(s).
      return (s_end_m - s_start_m) *
             detail::srqGUnchecked(pvs_s_m, s_start_m, s_end_m, v_max_mps, t_pred_s);
    case PvsModel::kParticles: {
      if (particle_g.empty() || pvs_s_m < s_start_m) {
        return 0.0;
      }
      const auto bin = static_cast<std::size_t>((pvs_s_m - s_start_m) / particle_bin_m);
      return bin < particle_g.size() ? length_m() * particle_g[bin] : 0.0;
    }
    case PvsModel::kSetBased:
      return (pvs_s_m >= s_start_m && pvs_s_m <= s_end_m + v_max_mps * t_pred_s) ? 1.0 : 0.0;
  }
  return 0.0;
}

double PedestrianZone::lineRisk(const PedestrianLine& line, double u_m) const {
  double r = 0.0;
  for (const PedestrianRun& run : line.runs) {
    if (set_based) {
      if (u_m >= run.u_start_m && u_m <= run.u_end_m + reach_m) {
        return 1.0;
      }
      continue;
    }
    // Paper IV-D-3: o(s) of eq. o along the approach line, the run as [s_s, s_e].
    r += (run.u_end_m - run.u_start_m) *
         detail::srqGUnchecked(u_m, run.u_start_m, run.u_end_m, v_max_mps, t_pred_s);
  }
  return r;
}

namespace detail {
namespace {

constexpr int kMaxUpDepth = 32;

struct UpBranch {
  double length_m = 0.0;          // hidden length: own stretch + sum over merging branches
  std::vector<LanePiece> pieces;  // downstream first
};

// Walks upstream from lane s `s_hi` on lane `id` while the centerline is occluded and within
// `budget_m`; at the lane start continues into every predecessor and sums their stretches.
// `start_index` is the first sample to test (at or below s_hi).
UpBranch walkUp(RiskScene::Impl& m, LaneId id, double s_hi, long start_index, double pvs_hi,
                double budget_m, int depth) {
  UpBranch out;
  LaneSamples& ls = m.samples(id);
  if (start_index >= 0) {
    const double lo = std::max(0.0, std::floor((s_hi - budget_m) / ls.step_m) - 1.0);
    m.ensure(ls, static_cast<std::size_t>(lo), static_cast<std::size_t>(start_index));
  }
  double s_lo = s_hi;
  bool reached_start = false;
  long j = start_index;
  for (; j >= 0; --j) {
    const double sj = ls.s(static_cast<std::size_t>(j));
    if (s_hi - sj > budget_m) {
      s_lo = s_hi - budget_m;  // farther upstream a phantom cannot reach the route in time
      break;
    }
    if (ls.state[static_cast<std::size_t>(j)] != CellState::kOccluded) {
      // Boundary between the occluded sample j+1 (or s_hi) and the non-occluded sample j.
      const double s_occ = std::min(s_hi, ls.s(static_cast<std::size_t>(j + 1)));
      s_lo = m.boundaryS(*ls.lane, s_occ, sj, CellState::kOccluded);
      s_lo = std::max(s_lo, s_hi - budget_m);
      break;
    }
    s_lo = sj;
  }
  if (j < 0) {
    s_lo = 0.0;
    reached_start = true;
  }
  if (s_hi > s_lo) {
    out.pieces.push_back({id, s_lo, s_hi, pvs_hi - (s_hi - s_lo)});
    out.length_m = s_hi - s_lo;
  }
  const double left = budget_m - (s_hi - s_lo);
  if (reached_start && left > 1e-9 && depth < kMaxUpDepth) {
    // Where lanes merge, a phantom may hide on any of the merging branches: the hidden length is
    // the sum over the predecessors' occluded stretches (each walked with the remaining budget),
    // not the longest one, so o = (s_e - s_s) g grows with every occluded branch (paper eq. o:
    // the longer the hidden lane, the likelier a vehicle in it). The branches' pieces keep their
    // true distance upstream of the merge in the PVS frame.
    const double own_m = out.length_m;
    for (LaneId pred : ls.lane->predecessors) {
      LaneSamples& ps = m.samples(pred);
      const double len = ps.length_m();
      UpBranch b =
          walkUp(m, pred, len, static_cast<long>(ps.size()) - 1, pvs_hi - own_m, left, depth + 1);
      out.length_m += b.length_m;
      out.pieces.insert(out.pieces.end(), b.pieces.begin(), b.pieces.end());
    }
  }
  return out;
}

}  // namespace

std::optional<DynamicPvs> buildDynamicPvs(RiskScene::Impl& m, const IntersectingNode& node,
                                          std::size_t node_index) {
  if (!node.conflict_distance_m || node.transition != NodeTransition::kOccludedToVisible) {
    return std::nullopt;  // upstream of a visible->occluded node is visible: empty PVS
  }
  const double reach = m.vehicle_reach_m;
  const double budget = reach - *node.conflict_distance_m;
  if (budget <= 0.0) {
    return std::nullopt;
  }
  LaneSamples& ls = m.samples(node.lane_id);
  // The sample just upstream of the node is occluded by construction.
  const long start = static_cast<long>(std::floor(node.lane_s_m / ls.step_m));
  UpBranch up = walkUp(m, node.lane_id, node.lane_s_m, start, node.lane_s_m, budget, 0);
  if (up.length_m <= 1e-6) {
    return std::nullopt;
  }
  DynamicPvs pvs;
  pvs.lane_id = node.lane_id;
  pvs.s_end_m = node.lane_s_m;
  pvs.s_start_m = node.lane_s_m - up.length_m;
  pvs.v_max_mps = m.options->vehicle_v_max_mps;
  pvs.t_pred_s = m.t_pred_s;
  pvs.conflict_route_s_m = *node.conflict_route_s_m;
  pvs.conflict_pvs_s_m = node.lane_s_m + *node.conflict_distance_m;
  pvs.node_index = node_index;
  std::reverse(up.pieces.begin(), up.pieces.end());
  pvs.occluded_pieces = std::move(up.pieces);
  m.reachPieces(node.lane_id, node.lane_s_m, node.lane_s_m, reach, pvs.reach_pieces);
  const auto hit = m.firstConflict(node.lane_id, node.lane_s_m, reach);
  pvs.conflict_position_m = hit ? hit->position_m : node.position_m;
  return pvs;
}

bool keepAfterFilter(const RiskScene::Impl& m, double conflict_route_s_m,
                     const std::optional<StaticPvs>& stat) {
  // Paper IV-D: drop sets whose conflict point is beyond the static node or the threshold
  // distance proportional to the ego speed.
  if (stat && conflict_route_s_m > stat->stop_route_s_m) {
    return false;
  }
  return conflict_route_s_m - m.ego_s_m <= m.filter_distance_m;
}

std::optional<StaticPvs> staticPvsFrom(const std::vector<IntersectingNode>& nodes) {
  std::optional<StaticPvs> out;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const IntersectingNode& n = nodes[k];
    if (n.is_static && n.is_relevant && (!out || n.route_s_m < out->stop_route_s_m)) {
      out = StaticPvs{n.position_m, n.lane_id, n.lane_s_m, n.route_s_m, k};
    }
  }
  return out;
}

namespace {

/// Walking distance to the route over the pedestrian raster (paper eq. PPZ: the backward
/// reachable set of the route within v_ped T_pred), on a window around the route stretch the
/// approach lines cover. OCCUPIED cells cannot be walked; OCCLUDED and VISIBLE ones can (an
/// unobserved cell cannot be shown blocked). A diagonal step needs both cells beside it free, so
/// a facade the raster draws as a staircase of occupied cells is a wall, not a sieve.
///
/// Dijkstra with a bucket queue (Dial): every step costs at least one cell, so a bucket one cell
/// wide never holds two labels that could improve each other, and every label in the bucket being
/// drained is final. The distances are the heap version's; only the queue is cheaper. The window
/// carries a one-cell unwalkable border so neighbour lookups need no bounds tests.
class PedestrianReach {
 public:
  PedestrianReach(const RiskScene::Impl& m, double s_begin_m, double s_end_m, double reach_m)
      : grid_(*m.pedestrian_grid), reach_cells_(reach_m / grid_.geometry.resolution_m) {
    const GridGeometry& gg = grid_.geometry;
    const Route& route = *m.route;
    const double ds = 0.5 * gg.resolution_m;
    std::vector<std::pair<int, int>> seeds;
    int x0 = gg.width;
    int y0 = gg.height;
    int x1 = -1;
    int y1 = -1;
    const double s0 = std::max(0.0, s_begin_m);
    const double s1 = std::min(route.length_m(), s_end_m);
    const long n_seeds = s1 >= s0 ? std::lround(std::ceil((s1 - s0) / ds)) : -1;
    for (long i = 0; i <= n_seeds; ++i) {
      const Position2d p = route.path().pointAt(std::min(s0 + static_cast<double>(i) * ds, s1));
      const CellIndex c = gg.cellOfUnchecked(p);
      const int cx = c.x();
      const int cy = c.y();
      seeds.emplace_back(cx, cy);
      x0 = std::min(x0, cx);
      y0 = std::min(y0, cy);
      x1 = std::max(x1, cx);
      y1 = std::max(y1, cy);
    }
    const int pad = static_cast<int>(std::ceil(reach_cells_)) + 2;
    wx0_ = std::max(0, x0 - pad);
    wy0_ = std::max(0, y0 - pad);
    ww_ = std::min(gg.width, x1 + pad + 1) - wx0_;
    wh_ = std::min(gg.height, y1 + pad + 1) - wy0_;
    if (ww_ <= 0 || wh_ <= 0) {
      ww_ = wh_ = 0;
      return;
    }
    buildWalkable();
    search(seeds);
  }

  /// True when a pedestrian in raster cell (cx, cy) can reach the route within reach_m. Cells
  /// outside the window or the raster were never observed: reachable.
  bool reachable(int cx, int cy) const {
    if (!inWindow(cx, cy)) {
      return true;
    }
    return dist_[padded(cx - wx0_, cy - wy0_)] <= static_cast<float>(reach_cells_) + 0.5F;
  }

 private:
  static constexpr float kFar = std::numeric_limits<float>::infinity();

  bool inWindow(int cx, int cy) const {
    return cx >= wx0_ && cy >= wy0_ && cx < wx0_ + ww_ && cy < wy0_ + wh_;
  }
  /// Index in the padded window of window-local cell (lx, ly), lx in [-1, ww_].
  std::uint32_t padded(int lx, int ly) const {
    return static_cast<std::uint32_t>((ly + 1) * pw_ + lx + 1);
  }

  /// walk_[k]: padded cell k is inside the window and not OCCUPIED.
  void buildWalkable() {
    pw_ = ww_ + 2;
    const int ph = wh_ + 2;
    const std::size_t n = static_cast<std::size_t>(pw_) * static_cast<std::size_t>(ph);
    walk_.assign(n, 0);
    dist_.assign(n, kFar);
    const auto gw = static_cast<std::size_t>(grid_.geometry.width);
    for (int ly = 0; ly < wh_; ++ly) {
      const CellState* row = grid_.cells.data() + static_cast<std::size_t>(ly + wy0_) * gw +
                             static_cast<std::size_t>(wx0_);
      std::uint8_t* out = walk_.data() + padded(0, ly);
      for (int lx = 0; lx < ww_; ++lx) {
        out[lx] = row[lx] != CellState::kOccupied ? 1 : 0;
      }
    }
  }

  void search(const std::vector<std::pair<int, int>>& seeds) {
    const auto limit = static_cast<float>(reach_cells_) + 1.0F;
    // Labels are <= limit, so bucket floor(d) is at most floor(limit).
    std::vector<std::vector<std::uint32_t>> buckets(static_cast<std::size_t>(limit) + 1);
    for (const auto& [cx, cy] : seeds) {
      if (inWindow(cx, cy)) {
        const std::uint32_t k = padded(cx - wx0_, cy - wy0_);
        if (dist_[k] != 0.0F) {
          dist_[k] = 0.0F;
          buckets[0].push_back(k);
        }
      }
    }
    const auto pw = static_cast<std::int64_t>(pw_);
    const std::int64_t straight[4] = {-1, 1, -pw, pw};
    // Diagonal steps with the two orthogonal cells they pass between.
    const std::int64_t diagonal[4][3] = {
        {-pw - 1, -1, -pw}, {-pw + 1, 1, -pw}, {pw - 1, -1, pw}, {pw + 1, 1, pw}};
    constexpr float kDiag = 1.41421356F;
    std::vector<std::uint8_t> done(walk_.size(), 0);
    for (std::size_t b = 0; b < buckets.size(); ++b) {
      // Relaxations land in buckets > b (every step costs >= 1), so this bucket does not grow.
      for (const std::uint32_t k : buckets[b]) {
        if (done[k] != 0) {
          continue;  // settled through an earlier, shorter label
        }
        done[k] = 1;
        const float d = dist_[k];
        const auto relax = [&](std::int64_t n, float nd) {
          if (nd < dist_[n] && nd <= limit) {
            dist_[n] = nd;
            buckets[static_cast<std::size_t>(nd)].push_back(static_cast<std::uint32_t>(n));
          }
        };
        const auto ki = static_cast<std::int64_t>(k);
        for (const std::int64_t o : straight) {
          if (walk_[ki + o] != 0) {
            relax(ki + o, d + 1.0F);
          }
        }
        for (const auto& o : diagonal) {
          if (walk_[ki + o[0]] != 0 && walk_[ki + o[1]] != 0 && walk_[ki + o[2]] != 0) {
            relax(ki + o[0], d + kDiag);
          }
        }
      }
      buckets[b] = {};
    }
  }

  const VisibilityGrid& grid_;
  double reach_cells_;
  int wx0_ = 0, wy0_ = 0, ww_ = 0, wh_ = 0, pw_ = 0;
  std::vector<std::uint8_t> walk_;
  std::vector<float> dist_;
};

}  // namespace

PedestrianZone pedestrianZone(RiskScene::Impl& m, bool set_based) {
  const RiskOptions& opt = *m.options;
  PedestrianZone z;
  z.v_max_mps = opt.pedestrian_v_max_mps;
  z.t_pred_s = m.t_pred_s;
  z.reach_m = opt.pedestrian_v_max_mps * m.t_pred_s;
  z.line_spacing_m = opt.route_step_m;
  z.set_based = set_based;
  if (!opt.pedestrians_enabled) {
    return z;
  }
  const Route& route = *m.route;
  const double step = opt.route_step_m;
  // Two samples per cell along the line: run ends within a quarter cell.
  const double du = 0.5 * m.pedestrian_grid->geometry.resolution_m;
  const int n_u = std::max(1, static_cast<int>(std::ceil(z.reach_m / du)));
  const double s_end = std::min(route.length_m(), m.ego_s_m + m.filter_distance_m);
  std::optional<PedestrianReach> reach;
  if (opt.pedestrian_geodesic_reach) {
    // The lines end on the route in [ego s, s_end]; a walk may reach the route a little outside.
    reach.emplace(m, m.ego_s_m - z.reach_m, s_end + z.reach_m, z.reach_m);
  }
  // Lines on the route-step grid (the same s as the route profile samples).
  for (long k = static_cast<long>(std::ceil(m.ego_s_m / step - 1e-9));
       static_cast<double>(k) * step <= s_end + 1e-9; ++k) {
    const double s = static_cast<double>(k) * step;
    const Position2d c = route.path().pointAt(s);
    const Vector2d t = route.path().tangentAt(s);
    const Vector2d left(-t.y(), t.x());
    for (int side : {1, -1}) {
      PedestrianLine line;
      line.route_s_m = s;
      line.side = side;
      line.route_point_m = c;
      line.toward_route = -static_cast<double>(side) * left;
      line.reach_m = z.reach_m;
      // Paper eq. PPZ: occluded cells of the BRS of the route. Sample outward from the path;
      // d = distance from the route, u = reach - d.
      bool in_run = false;
      double run_d_near = 0.0;
      // Walk in cell units (outside the raster counts as occluded: never observed).
      const GridGeometry& gg = m.pedestrian_grid->geometry;
      const double inv_res = 1.0 / gg.resolution_m;
      const double fx0 = (c.x() - gg.origin_m.x()) * inv_res;
      const double fy0 = (c.y() - gg.origin_m.y()) * inv_res;
      const double dfx = static_cast<double>(side) * left.x() * inv_res;
      const double dfy = static_cast<double>(side) * left.y() * inv_res;
      for (int i = 0; i <= n_u; ++i) {
        const double d = std::min(z.reach_m, i * du);
        const double fx = std::floor(fx0 + d * dfx);
        const double fy = std::floor(fy0 + d * dfy);
        bool occ = true;
        if (fx >= 0.0 && fy >= 0.0 && fx < gg.width && fy < gg.height) {
          occ = m.pedestrian_grid
                    ->cells[static_cast<std::size_t>(fy) * static_cast<std::size_t>(gg.width) +
                            static_cast<std::size_t>(fx)] == CellState::kOccluded;
        }
        if (occ && reach && !reach->reachable(static_cast<int>(fx), static_cast<int>(fy))) {
          occ = false;  // walled in: no walk to the route within v_ped T_pred
        }
        if (occ && !in_run) {
          in_run = true;
          run_d_near = std::max(0.0, d - 0.5 * du);
        } else if (!occ && in_run) {
          in_run = false;
          const double d_far = d - 0.5 * du;
          line.runs.push_back({z.reach_m - d_far, z.reach_m - run_d_near});
        }
      }
      if (in_run) {
        line.runs.push_back({0.0, z.reach_m - run_d_near});
      }
      if (!line.runs.empty()) {
        std::reverse(line.runs.begin(), line.runs.end());  // order by u
        z.lines.push_back(std::move(line));
      }
    }
  }
  return z;
}

}  // namespace detail

PhantomZones inferPhantomZones(const RiskScene& scene, const std::vector<IntersectingNode>& nodes) {
  RiskScene::Impl& m = scene.impl();
  PhantomZones z;
  z.static_pvs = detail::staticPvsFrom(nodes);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const IntersectingNode& n = nodes[k];
    if (n.is_static || !n.is_relevant) {
      continue;
    }
    auto pvs = detail::buildDynamicPvs(m, n, k);
    if (!pvs) {
      continue;
    }
    if (detail::keepAfterFilter(m, pvs->conflict_route_s_m, z.static_pvs)) {
      z.dynamic_pvs.push_back(std::move(*pvs));
    } else {
      ++z.filtered_pvs_count;
    }
  }
  z.ppz = detail::pedestrianZone(m, false);
  return z;
}

PedestrianZone phantomPedestrianZone(const RiskScene& scene) {
  return detail::pedestrianZone(scene.impl(), false);
}

}  // namespace srq::risk
