#include "srq/risk/phantom_zones.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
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
    r += run.weight * (run.u_end_m - run.u_start_m) *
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

/// Paper IV-B-3 leaves the phantom's size open; a pedestrian needs room to stand. True when some
/// k x k block of cells containing (cx, cy) is all OCCLUDED or outside the raster (never
/// observed); (cx, cy) itself is one of them.
bool pedestrianFits(const VisibilityGrid& g, int cx, int cy, int k) {
  const auto hidden = [&](int x, int y) {
    const CellIndex c(x, y);
    return !g.geometry.contains(c) || g.at(c) == CellState::kOccluded;
  };
  for (int oy = cy - k + 1; oy <= cy; ++oy) {
    for (int ox = cx - k + 1; ox <= cx; ++ox) {
      bool all = true;
      for (int y = oy; y < oy + k && all; ++y) {
        for (int x = ox; x < ox + k && all; ++x) {
          all = hidden(x, y);
        }
      }
      if (all) {
        return true;
      }
    }
  }
  return false;
}

/// One sample of a pedestrian line: its raster cell (may lie outside the raster: hidden then),
/// whether that cell is OCCLUDED, and whether an OCCUPIED cell lies between it and the route on
/// the line (so whether the walk around it must be asked).
struct LineSample {
  int cx = 0;
  int cy = 0;
  bool hidden = true;
  bool walled_test = false;
};

/// Walking distance to the route over the pedestrian raster (paper eq. PPZ: the backward
/// reachable set of the route within v_ped T_pred), on a window around the route stretch the
/// approach lines cover. OCCUPIED cells cannot be walked; OCCLUDED and VISIBLE ones can (an
/// unobserved cell cannot be shown blocked). A step may not cut a corner: a diagonal step needs
/// both cells beside it free and a knight step the two cells it crosses, so a facade the raster
/// draws as a staircase of occupied cells is a wall, not a sieve.
///
/// Steps go to the 16 cells of the 5 x 5 neighbourhood that are not multiples of a nearer one
/// (lengths 1, sqrt 2, sqrt 5), so the walk between cell centres overstates a straight line by at
/// most 2.75 % (kWalkRatio, at 13.3 deg to the raster; 8 neighbours would overstate by up to
/// 8.2 %, which cut diagonal walks of 4.7 m from a 5 m reach on 0.2 m cells). A cell counts as
/// walled in only when its walk exceeds kWalkRatio times the reach plus kToleranceCells: half a
/// cell because the walk runs between cell centres, not from the pedestrian to the route, and half
/// a cell for the corners it turns around occupied cells. Lines whose own straight path to the
/// route crosses no OCCUPIED cell do not ask (see the caller): on open ground nothing is cut, at
/// any angle.
///
/// Dijkstra with a bucket queue (Dial): every step costs at least one cell, so a bucket one cell
/// wide never holds two labels that could improve each other, and every label in the bucket being
/// drained is final. The window carries a two-cell unwalkable border so that neighbour lookups
/// need no bounds tests.
class PedestrianReach {
 public:
  /// The walk from the route stretch [s_begin_m, s_end_m] within reach_m, searched until every
  /// cell of `queries` in the window is settled.
  PedestrianReach(const RiskScene::Impl& m, double s_begin_m, double s_end_m, double reach_m,
                  const std::vector<std::pair<int, int>>& queries)
      : grid_(*m.pedestrian_grid),
        limit_cells_(static_cast<float>(kWalkRatio * reach_m / grid_.geometry.resolution_m +
                                        kToleranceCells)) {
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
    // The window: around the queries, within the route stretch's box (a walk of at most the limit
    // stays within the limit of both its ends, in Chebyshev distance too).
    int qx0 = gg.width;
    int qy0 = gg.height;
    int qx1 = -1;
    int qy1 = -1;
    for (const auto& [cx, cy] : queries) {
      qx0 = std::min(qx0, cx);
      qy0 = std::min(qy0, cy);
      qx1 = std::max(qx1, cx);
      qy1 = std::max(qy1, cy);
    }
    const int pad = static_cast<int>(std::ceil(limit_cells_)) + 2;
    wx0_ = std::max({0, x0 - pad, qx0 - pad});
    wy0_ = std::max({0, y0 - pad, qy0 - pad});
    ww_ = std::min({gg.width, x1 + pad + 1, qx1 + pad + 1}) - wx0_;
    wh_ = std::min({gg.height, y1 + pad + 1, qy1 + pad + 1}) - wy0_;
    if (ww_ <= 0 || wh_ <= 0) {
      ww_ = wh_ = 0;
      return;
    }
    buildWalkable();
    search(seeds, queries);
  }

  /// True when a pedestrian in raster cell (cx, cy) can reach the route within reach_m. Cells
  /// outside the window or the raster were never observed: reachable.
  bool reachable(int cx, int cy) const {
    if (!inWindow(cx, cy)) {
      return true;
    }
    return dist_[padded(cx - wx0_, cy - wy0_)] <= limit_cells_;
  }

 private:
  static constexpr float kFar = std::numeric_limits<float>::infinity();

  bool inWindow(int cx, int cy) const {
    return cx >= wx0_ && cy >= wy0_ && cx < wx0_ + ww_ && cy < wy0_ + wh_;
  }
  static constexpr int kBorder = 2;  ///< [cells] the longest step's reach
  /// Index in the padded window of window-local cell (lx, ly), lx in [-kBorder, ww_ + kBorder).
  std::uint32_t padded(int lx, int ly) const {
    return static_cast<std::uint32_t>((ly + kBorder) * pw_ + lx + kBorder);
  }

  /// walk_[k]: padded cell k is inside the window and not OCCUPIED.
  void buildWalkable() {
    pw_ = ww_ + 2 * kBorder;
    const int ph = wh_ + 2 * kBorder;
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

  void search(const std::vector<std::pair<int, int>>& seeds,
              const std::vector<std::pair<int, int>>& queries) {
    const float limit = limit_cells_;
    // Labels are <= limit, so bucket floor(d) is at most floor(limit).
    // Reused across calls (clear() keeps the capacity): the pushes would otherwise grow every
    // bucket from nothing each frame.
    thread_local std::vector<std::vector<std::uint32_t>> bucket_store;
    std::vector<std::vector<std::uint32_t>>& buckets = bucket_store;
    buckets.resize(static_cast<std::size_t>(limit) + 1);
    for (auto& bucket : buckets) {
      bucket.clear();
    }
    const std::array<Step, 16> steps = stepTable();
    // open[k]: the 5 x 5 block around padded cell k is all walkable, so no step from k is
    // blocked (most cells: it saves the three walkable tests per step).
    const std::vector<std::uint8_t>& open = openBlocks();
    // done: 0 open, 1 settled; 2 a query not yet settled (remaining counts them).
    std::vector<std::uint8_t>& done = scratch_.done;
    done.assign(walk_.size(), 0);
    std::size_t remaining = 0;
    std::vector<std::pair<float, float>> query_xy;  // [cells] padded window coordinates
    for (const auto& [cx, cy] : queries) {
      if (inWindow(cx, cy)) {
        std::uint8_t& q = done[padded(cx - wx0_, cy - wy0_)];
        if (q == 0) {
          ++remaining;
          query_xy.emplace_back(static_cast<float>(cx - wx0_ + kBorder),
                                static_cast<float>(cy - wy0_ + kBorder));
        }
        q = 2;
      }
    }
    // A walk between cell centres is at least the straight line, so a cell whose label plus its
    // straight distance to the nearest query exceeds the limit cannot lie on a walk to a query
    // within it: such cells are neither seeded nor labelled (the queries' labels stay exact).
    // Seeds are tested for up to kSeedFilterQueries queries (with queries at a few parked cars
    // the search then starts from a fraction of the route), labels for up to kBoundedQueries,
    // with the distance computed per cell on first use: it keeps the search to the lens between
    // the route and the queries instead of every cell within reach of the route near them.
    const auto pw = static_cast<std::int64_t>(pw_);
    const auto nearest_query2 = [&](std::int64_t n) {  // [cells^2]
      const std::int64_t col = n % pw;
      const std::int64_t row = n / pw;
      const auto x = static_cast<float>(col);
      const auto y = static_cast<float>(row);
      float best2 = std::numeric_limits<float>::infinity();
      for (const auto& [qx, qy] : query_xy) {
        best2 = std::min(best2, (qx - x) * (qx - x) + (qy - y) * (qy - y));
      }
      return best2;
    };
    const bool seed_filter = query_xy.size() <= kSeedFilterQueries;
    const bool bounded = query_xy.size() <= kBoundedQueries;
    std::vector<float>& to_query = scratch_.to_query;
    to_query.assign(bounded ? walk_.size() : 0, -1.0F);
    const auto bound = [&](std::int64_t n) {
      if (!bounded) {
        return 0.0F;
      }
      float& h = to_query[static_cast<std::size_t>(n)];
      if (h < 0.0F) {
        h = std::sqrt(nearest_query2(n));
      }
      return h;
    };
    for (const auto& [cx, cy] : seeds) {
      if (!inWindow(cx, cy)) {
        continue;
      }
      const std::uint32_t k = padded(cx - wx0_, cy - wy0_);
      if (dist_[k] != 0.0F && (!seed_filter || nearest_query2(k) <= limit * limit)) {
        dist_[k] = 0.0F;
        buckets[0].push_back(k);
      }
    }
    for (std::size_t b = 0; b < buckets.size() && remaining > 0; ++b) {
      // Relaxations land in buckets > b (every step costs >= 1), so this bucket does not grow.
      for (const std::uint32_t k : buckets[b]) {
        if (done[k] == 1) {
          continue;  // settled through an earlier, shorter label
        }
        if (done[k] == 2 && --remaining == 0) {
          return;  // every label asked for is final
        }
        done[k] = 1;
        const float d = dist_[k];
        const auto relax = [&](std::int64_t n, float nd) {
          if (nd < dist_[n] && nd + bound(n) <= limit) {
            dist_[n] = nd;
            buckets[static_cast<std::size_t>(nd)].push_back(static_cast<std::uint32_t>(n));
          }
        };
        const auto ki = static_cast<std::int64_t>(k);
        if (open[k] != 0) {
          for (const Step& st : steps) {
            relax(ki + st.to, d + st.length);
          }
          continue;
        }
        for (const Step& st : steps) {
          if (walk_[ki + st.to] != 0 && walk_[ki + st.via[0]] != 0 && walk_[ki + st.via[1]] != 0) {
            relax(ki + st.to, d + st.length);
          }
        }
      }
      buckets[b].clear();
    }
  }

  static constexpr std::size_t kSeedFilterQueries = 256;
  static constexpr std::size_t kBoundedQueries = 32;

  // Largest ratio of the 16-neighbour walk to the straight distance: 1.02749, rounded up.
  static constexpr double kWalkRatio = 1.0275;
  static constexpr double kToleranceCells = 1.0;

  /// One step: padded-index offsets of its target and of the cells it crosses (the target again
  /// for straight steps), and its length [cells].
  struct Step {
    std::int64_t to = 0;
    std::array<std::int64_t, 2> via = {0, 0};
    float length = 1.0F;
  };
  std::array<Step, 16> stepTable() const {
    const auto pw = static_cast<std::int64_t>(pw_);
    const auto at = [pw](int dx, int dy) { return static_cast<std::int64_t>(dy) * pw + dx; };
    std::array<Step, 16> steps;
    std::size_t n = 0;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        steps[n++] = {at(sx, sy), {at(sx, 0), at(0, sy)}, std::numbers::sqrt2_v<float>};
        // Knight steps cross the straight and the diagonal cell toward them.
        steps[n++] = {at(2 * sx, sy), {at(sx, 0), at(sx, sy)}, 2.23606798F};
        steps[n++] = {at(sx, 2 * sy), {at(0, sy), at(sx, sy)}, 2.23606798F};
      }
      steps[n++] = {at(sx, 0), {at(sx, 0), at(sx, 0)}, 1.0F};
      steps[n++] = {at(0, sx), {at(0, sx), at(0, sx)}, 1.0F};
    }
    return steps;
  }

  /// 1 where the 5 x 5 block centred on a padded cell is all walkable (box sums of walk_ along
  /// rows, then columns; the border cells, never settled, get 0).
  const std::vector<std::uint8_t>& openBlocks() const {
    const int ph = static_cast<int>(walk_.size()) / pw_;
    const auto upw = static_cast<std::size_t>(pw_);
    std::vector<std::uint8_t>& rows = scratch_.rows;
    rows.assign(walk_.size(), 0);
    for (int y = 0; y < ph; ++y) {
      const std::uint8_t* w = walk_.data() + static_cast<std::size_t>(y) * upw;
      std::uint8_t* r = rows.data() + static_cast<std::size_t>(y) * upw;
      for (int x = kBorder; x + kBorder < pw_; ++x) {
        r[x] = static_cast<std::uint8_t>(w[x - 2] + w[x - 1] + w[x] + w[x + 1] + w[x + 2]);
      }
    }
    std::vector<std::uint8_t>& open = scratch_.open;
    open.assign(walk_.size(), 0);
    for (int y = kBorder; y + kBorder < ph; ++y) {
      const std::uint8_t* r = rows.data() + static_cast<std::size_t>(y) * upw;
      std::uint8_t* o = open.data() + static_cast<std::size_t>(y) * upw;
      for (int x = 0; x < pw_; ++x) {
        const int sum = r[x - 2 * pw_] + r[x - pw_] + r[x] + r[x + pw_] + r[x + 2 * pw_];
        o[x] = sum == 25 ? 1 : 0;
      }
    }
    return open;
  }

  const VisibilityGrid& grid_;
  float limit_cells_;  ///< [cells] walks up to this long reach the route in time
  int wx0_ = 0, wy0_ = 0, ww_ = 0, wh_ = 0, pw_ = 0;
  /// Per-thread buffers, reused from frame to frame (fresh window-sized buffers each frame cost
  /// allocation and cold cache lines). One PedestrianReach per thread at a time uses them.
  struct Scratch {
    std::vector<std::uint8_t> walk;
    std::vector<float> dist;
    std::vector<std::uint8_t> done;
    std::vector<std::uint8_t> rows;
    std::vector<std::uint8_t> open;
    std::vector<float> to_query;
  };
  static Scratch& scratch() {
    thread_local Scratch s;
    return s;
  }
  Scratch& scratch_ = scratch();
  std::vector<std::uint8_t>& walk_ = scratch_.walk;
  std::vector<float>& dist_ = scratch_.dist;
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
  const GridGeometry& gg = m.pedestrian_grid->geometry;
  // Two samples per cell along the line: run ends within a quarter cell.
  const double du = 0.5 * gg.resolution_m;
  const int n_u = std::max(1, static_cast<int>(std::ceil(z.reach_m / du)));
  const auto per_line = static_cast<std::size_t>(n_u) + 1;
  const double s_end = std::min(route.length_m(), m.ego_s_m + m.filter_distance_m);

  // Paper IV-D-3 samples one approach line per route point. With
  // pedestrian_transect_spacing_m below the step, each line stands for its route step instead:
  // it averages transects spread evenly across the step, each weighted by its share, so the
  // route risk integral no longer depends on where one transect per step happens to cross the
  // raster (a van's corner, a gap between beams). The set-based indicator keeps one transect: it
  // asks whether a sample is reachable, not how much is hidden.
  const int transects =
      set_based
          ? 1
          : std::max(1,
                     static_cast<int>(std::ceil(step / opt.pedestrian_transect_spacing_m - 1e-9)));
  z.transects_per_line = transects;

  // Pass 1: the lines on the route-step grid (the same s as the route profile samples), their
  // transects, and the raster cell under each transect sample. Paper eq. PPZ: occluded cells of
  // the BRS of the route, sampled outward from the path at d = distance from the route
  // (u = reach - d). Outside the raster counts as occluded: never observed.
  std::vector<PedestrianLine> lines;
  std::vector<int> line_transects;       // transects sampled per line (its samples are contiguous)
  std::vector<double> transect_weights;  // [-] each transect's share of its line's step
  std::vector<LineSample> samples;
  std::vector<std::pair<int, int>> queries;  // occluded samples behind an OCCUPIED cell
  const double inv_res = 1.0 / gg.resolution_m;
  // Cells a square of the pedestrian footprint always spans (1: every OCCLUDED cell fits).
  const int fit_cells =
      std::max(1, static_cast<int>(std::ceil(opt.pedestrian_footprint_m * inv_res - 1e-9)));
  // The lines start at the ego's front, not at its reference point: a pedestrian who reaches the
  // route beside the body meets the ego's side, a conflict no speed limit can act on (slowing
  // down only keeps the body there longer). This is also where the lidar's blind ring lies (no
  // beam reaches the ground within a few metres of a roof sensor), so its unseen strip beside the
  // doors is no phantom space; the strip ahead of the bumper still is. Several transects per
  // line: the parts of a step outside [front, s_end] are left out, so the first and last lines
  // weigh only their share inside (one transect counts its whole step there, which moves the
  // route risk integral with the step wherever a hidden pocket straddles the filter distance).
  const auto k_first = static_cast<long>(std::ceil(m.ego_front_s_m / step - 1e-9));
  {
    // Sized once: growing the sample buffer sample by sample copied it a dozen times a frame.
    const long n_steps =
        std::max(0L, static_cast<long>(std::floor(s_end / step + 1e-9)) - k_first + 1);
    const auto n_lines = 2 * static_cast<std::size_t>(n_steps);
    lines.reserve(n_lines);
    line_transects.reserve(n_lines);
    transect_weights.reserve(n_lines * static_cast<std::size_t>(transects));
    samples.reserve(n_lines * static_cast<std::size_t>(transects) * per_line);
  }
  for (long k = k_first; static_cast<double>(k) * step <= s_end + 1e-9; ++k) {
    const double s = static_cast<double>(k) * step;
    const Position2d c = route.path().pointAt(s);
    const Vector2d t = route.path().tangentAt(s);
    const Vector2d left(-t.y(), t.x());
    for (int side : {1, -1}) {
      PedestrianLine& line = lines.emplace_back();
      line.route_s_m = s;
      line.side = side;
      line.route_point_m = c;
      line.toward_route = -static_cast<double>(side) * left;
      line.reach_m = z.reach_m;
      int& in_range = line_transects.emplace_back(0);
      for (int j = 0; j < transects; ++j) {
        // Its share of the step, clipped to [front, s_end], and the middle of that share. One
        // transect is the line itself, weighted 1 (the paper's sampling).
        const double a =
            std::max(m.ego_front_s_m, s + (static_cast<double>(j) / transects - 0.5) * step);
        const double b = std::min(s_end, s + (static_cast<double>(j + 1) / transects - 0.5) * step);
        if (transects > 1 && b - a <= 1e-9) {
          continue;
        }
        const double s_j = transects == 1 ? s : 0.5 * (a + b);
        transect_weights.push_back(transects == 1 ? 1.0 : (b - a) / step);
        ++in_range;
        const Position2d c_j = s_j == s ? c : route.path().pointAt(s_j);
        const Vector2d t_j = s_j == s ? t : route.path().tangentAt(s_j);
        const Vector2d left_j(-t_j.y(), t_j.x());
        // No OCCUPIED cell yet between the route and this sample: the transect itself is the
        // walk.
        bool line_clear = true;
        // The last cell tested for the footprint (consecutive samples share cells).
        int fit_x = -1;
        int fit_y = -1;
        bool fit_last = false;
        const double fx0 = (c_j.x() - gg.origin_m.x()) * inv_res;
        const double fy0 = (c_j.y() - gg.origin_m.y()) * inv_res;
        const double dfx = static_cast<double>(side) * left_j.x() * inv_res;
        const double dfy = static_cast<double>(side) * left_j.y() * inv_res;
        for (int i = 0; i <= n_u; ++i) {
          const double d = std::min(z.reach_m, i * du);
          const double fx = std::floor(fx0 + d * dfx);
          const double fy = std::floor(fy0 + d * dfy);
          LineSample& smp = samples.emplace_back();
          smp.cx = static_cast<int>(fx);
          smp.cy = static_cast<int>(fy);
          if (fx >= 0.0 && fy >= 0.0 && fx < gg.width && fy < gg.height) {
            const CellState cell =
                m.pedestrian_grid
                    ->cells[static_cast<std::size_t>(fy) * static_cast<std::size_t>(gg.width) +
                            static_cast<std::size_t>(fx)];
            smp.hidden = cell == CellState::kOccluded;
            line_clear = line_clear && cell != CellState::kOccupied;
            if (smp.hidden && fit_cells > 1) {
              if (smp.cx != fit_x || smp.cy != fit_y) {
                fit_x = smp.cx;
                fit_y = smp.cy;
                fit_last = pedestrianFits(*m.pedestrian_grid, smp.cx, smp.cy, fit_cells);
              }
              smp.hidden = fit_last;  // too narrow a sliver to stand in
            }
            smp.walled_test = smp.hidden && !line_clear;
            if (smp.walled_test) {
              queries.emplace_back(smp.cx, smp.cy);
            }
          }
        }
      }
    }
  }

  // The walk around walls, searched only as far as the queried cells need.
  std::optional<PedestrianReach> reach;
  if (opt.pedestrian_geodesic_reach && !queries.empty()) {
    // The transects end on the route in [ego s, s_end]; a walk may reach the route a little
    // outside.
    reach.emplace(m, m.ego_s_m - z.reach_m, s_end + z.reach_m, z.reach_m, queries);
  }

  // Pass 2: the hidden runs of each transect, into its line.
  std::size_t first = 0;
  std::size_t transect = 0;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    PedestrianLine& line = lines[l];
    for (int j = 0; j < line_transects[l]; ++j, first += per_line, ++transect) {
      const double weight = transect_weights[transect];
      bool in_run = false;
      double run_d_near = 0.0;
      for (int i = 0; i <= n_u; ++i) {
        const double d = std::min(z.reach_m, i * du);
        const LineSample& smp = samples[first + static_cast<std::size_t>(i)];
        // Walled in: no walk to the route within v_ped T_pred.
        const bool occ =
            smp.hidden && !(smp.walled_test && reach && !reach->reachable(smp.cx, smp.cy));
        if (occ && !in_run) {
          in_run = true;
          run_d_near = std::max(0.0, d - 0.5 * du);
        } else if (!occ && in_run) {
          in_run = false;
          const double d_far = d - 0.5 * du;
          line.runs.push_back({z.reach_m - d_far, z.reach_m - run_d_near, weight});
        }
      }
      if (in_run) {
        line.runs.push_back({0.0, z.reach_m - run_d_near, weight});
      }
    }
    if (!line.runs.empty()) {
      std::sort(line.runs.begin(), line.runs.end(),
                [](const PedestrianRun& a, const PedestrianRun& b) {
                  return a.u_start_m < b.u_start_m ||
                         (a.u_start_m == b.u_start_m && a.u_end_m < b.u_end_m);
                });
      z.lines.push_back(std::move(line));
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
