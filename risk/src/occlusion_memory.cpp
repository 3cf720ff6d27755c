#include "srq/risk/occlusion_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "reset_rules_impl.hpp"
#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

// Largest ratio of the 8-neighbour chamfer distance (steps 1 and sqrt 2) to the Euclidean
// distance, reached at 22.5 deg: cos(pi/8) + (sqrt 2 - 1) sin(pi/8) = 1.08239. Dividing a chamfer
// distance by it gives a lower bound of the Euclidean one (rounded up: still a lower bound).
constexpr double kChamferRatio = 1.0824;
constexpr int kMaxSpillDepth = 64;

bool finite(double v) { return std::isfinite(v); }

/// A piece of a lane centerline inside one raster cell: lane s in [s0, s1], cell = linear index
/// into the raster, or -1 outside it.
struct Span {
  double s0 = 0.0;
  double s1 = 0.0;
  long cell = -1;
};

// Exact traversal of the centerline through the raster cells (Amanatides & Woo), so that every
// piece of the lane is assigned to the cell the risk stage reads it from.
void laneSpans(const Lane& lane, const GridGeometry& g, std::vector<Span>& out) {
  out.clear();
  const auto& pts = lane.centerline.points();
  const auto& vs = lane.centerline.vertexArcLengths();
  const double inv = 1.0 / g.resolution_m;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto emit = [&](int ix, int iy, double s0, double s1) {
    if (!(s1 > s0)) {
      return;
    }
    const long cell = (ix >= 0 && iy >= 0 && ix < g.width && iy < g.height)
                          ? static_cast<long>(iy) * g.width + ix
                          : -1L;
    if (!out.empty() && out.back().cell == cell && std::abs(out.back().s1 - s0) < 1e-12) {
      out.back().s1 = s1;
      return;
    }
    out.push_back({s0, s1, cell});
  };
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const double len = vs[k + 1] - vs[k];
    const double ax = (pts[k].x() - g.origin_m.x()) * inv;
    const double ay = (pts[k].y() - g.origin_m.y()) * inv;
    const double dx = (pts[k + 1].x() - g.origin_m.x()) * inv - ax;
    const double dy = (pts[k + 1].y() - g.origin_m.y()) * inv - ay;
    if (std::max(ax, ax + dx) < 0.0 || std::min(ax, ax + dx) >= g.width ||
        std::max(ay, ay + dy) < 0.0 || std::min(ay, ay + dy) >= g.height) {
      // Wholly off the raster: one outside span, as the cell walk would merge its steps into.
      emit(-1, -1, vs[k], vs[k] + len);
      continue;
    }
    int ix = static_cast<int>(std::floor(ax));
    int iy = static_cast<int>(std::floor(ay));
    const int step_x = dx > 0.0 ? 1 : -1;
    const int step_y = dy > 0.0 ? 1 : -1;
    double t_max_x = dx != 0.0 ? ((dx > 0.0 ? ix + 1 : ix) - ax) / dx : kInf;
    double t_max_y = dy != 0.0 ? ((dy > 0.0 ? iy + 1 : iy) - ay) / dy : kInf;
    const double t_dx = dx != 0.0 ? 1.0 / std::abs(dx) : kInf;
    const double t_dy = dy != 0.0 ? 1.0 / std::abs(dy) : kInf;
    double t = 0.0;
    const long max_steps = 4 + static_cast<long>(std::abs(dx) + std::abs(dy)) * 2;
    for (long n = 0; n < max_steps; ++n) {
      const double t_next = std::min({t_max_x, t_max_y, 1.0});
      emit(ix, iy, vs[k] + t * len, vs[k] + t_next * len);
      if (t_next >= 1.0) {
        break;
      }
      if (t_max_x < t_max_y) {
        ix += step_x;
        t = t_max_x;
        t_max_x += t_dx;
      } else {
        iy += step_y;
        t = t_max_y;
        t_max_y += t_dy;
      }
    }
  }
}

void normalize(std::vector<LaneInterval>& v) {
  std::sort(v.begin(), v.end(),
            [](const LaneInterval& a, const LaneInterval& b) { return a.lo_m < b.lo_m; });
  std::size_t w = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (w > 0 && v[i].lo_m <= v[w - 1].hi_m) {
      v[w - 1].hi_m = std::max(v[w - 1].hi_m, v[i].hi_m);
    } else {
      v[w++] = v[i];
    }
  }
  v.resize(w);
}

// possible minus the (sorted, merged) visible stretches. Ends stay closed: a phantom right at
// the edge of a visible stretch is kept (conservative).
std::vector<LaneInterval> subtract(const std::vector<LaneInterval>& possible,
                                   const std::vector<LaneInterval>& visible) {
  std::vector<LaneInterval> out;
  std::size_t j = 0;
  for (LaneInterval p : possible) {
    while (j < visible.size() && visible[j].hi_m <= p.lo_m) {
      ++j;
    }
    std::size_t k = j;
    double lo = p.lo_m;
    while (k < visible.size() && visible[k].lo_m < p.hi_m) {
      if (visible[k].lo_m > lo) {
        out.push_back({lo, visible[k].lo_m});
      }
      lo = std::max(lo, visible[k].hi_m);
      ++k;
    }
    if (p.hi_m > lo) {
      out.push_back({lo, p.hi_m});
    } else if (lo == p.lo_m && p.hi_m == p.lo_m) {
      out.push_back(p);  // a point not inside any visible stretch
    }
  }
  return out;
}

struct LaneWork {
  const Lane* lane = nullptr;
  std::vector<Span> spans;
  std::vector<LaneInterval> next;  // grown, then cut
};

class VehicleStep {
 public:
  VehicleStep(std::vector<LaneWork>& work, const std::unordered_map<LaneId, std::size_t>& index,
              double grow_m)
      : work_(work), index_(index), grow_m_(grow_m) {}

  /// A phantom at the end of `from` with `amount_m` of its reach left continues into every
  /// successor (paper IV-B-2: reach pieces over every successor branch).
  void spillInto(LaneId id, double amount_m, int depth) {
    if (amount_m <= 0.0 || depth > kMaxSpillDepth) {
      return;
    }
    const auto it = index_.find(id);
    if (it == index_.end()) {
      return;  // untracked lanes are all possible anyway
    }
    LaneWork& w = work_[it->second];
    const double len = w.lane->centerline.length_m();
    w.next.push_back({0.0, std::min(amount_m, len)});
    if (amount_m > len) {
      for (LaneId s : w.lane->successors) {
        spillInto(s, amount_m - len, depth + 1);
      }
    }
  }

  /// Grows `prev` (intervals on lane `lane`) by grow_m forward; into `own` if given.
  void grow(const Lane& lane, const std::vector<LaneInterval>& prev,
            std::vector<LaneInterval>* own) {
    const double len = lane.centerline.length_m();
    double overflow = 0.0;
    for (const LaneInterval& p : prev) {
      const double hi = p.hi_m + grow_m_;
      if (own != nullptr) {
        own->push_back({p.lo_m, std::min(hi, len)});
      }
      overflow = std::max(overflow, hi - len);
    }
    if (overflow > 0.0) {
      for (LaneId s : lane.successors) {
        spillInto(s, overflow, 1);
      }
    }
  }

 private:
  std::vector<LaneWork>& work_;
  const std::unordered_map<LaneId, std::size_t>& index_;
  double grow_m_;
};

/// Two-pass 8-neighbour chamfer distance [cells] from the cells holding 0 (others: a large
/// value), swept over the cells [x_lo[y], x_hi[y]) of each row; the cells outside hold 0 and stay
/// so, which makes this the full-raster transform with them as seeds. Each pass takes the row
/// before (up, diagonals: no dependency along the row, so the compiler vectorises it) and then
/// sweeps along the row: the usual raster-scan mask.
void chamfer(std::vector<float>& d, const std::vector<int>& x_lo, const std::vector<int>& x_hi,
             int w, int h) {
  constexpr float kDiag = 1.41421356F;
  const auto uw = static_cast<std::size_t>(w);
  auto vertical = [&](float* row, const float* nb, int a, int b) {
    for (int x = a; x < b; ++x) {
      float v = std::min(row[x], nb[x] + 1.0F);
      if (x > 0) {
        v = std::min(v, nb[x - 1] + kDiag);
      }
      if (x + 1 < w) {
        v = std::min(v, nb[x + 1] + kDiag);
      }
      row[x] = v;
    }
  };
  for (int y = 0; y < h; ++y) {
    const int a = x_lo[static_cast<std::size_t>(y)];
    const int b = x_hi[static_cast<std::size_t>(y)];
    float* row = d.data() + static_cast<std::size_t>(y) * uw;
    if (y > 0) {
      vertical(row, row - w, a, b);
    }
    for (int x = std::max(a, 1); x < b; ++x) {
      row[x] = std::min(row[x], row[x - 1] + 1.0F);
    }
  }
  for (int y = h - 1; y >= 0; --y) {
    const int a = x_lo[static_cast<std::size_t>(y)];
    const int b = x_hi[static_cast<std::size_t>(y)];
    float* row = d.data() + static_cast<std::size_t>(y) * uw;
    if (y + 1 < h) {
      vertical(row, row + w, a, b);
    }
    for (int x = std::min(b, w - 1) - 1; x >= a; --x) {
      row[x] = std::min(row[x], row[x + 1] + 1.0F);
    }
  }
}

/// The pedestrian region of this frame: the route from the ego to the filter distance ahead plus
/// pedestrian_margin_m (the PPZ reads no line behind the ego), widened by v_ped T_pred plus the
/// margin. `geometry` is its bounding box on the raster's lattice, clipped to the raster; per row
/// of it, cells [x_lo, x_hi) hold the band (the union of discs of that radius around the route
/// points, as the hull of each row); the rest of the box is outside, like the outside of the box.
struct PedestrianRegion {
  GridGeometry geometry;
  std::vector<int> x_lo;
  std::vector<int> x_hi;
};

PedestrianRegion pedestrianRegion(const Route& route, const GridGeometry& g, const EgoState& ego,
                                  const RiskOptions& risk, const OcclusionMemoryOptions& o) {
  const double len = route.length_m();
  const double ego_s = std::clamp(route.projectEgo(ego.position_m).s_m, 0.0, len);
  const double s0 = ego_s;
  const double s1 = std::min(
      len, ego_s + risk.filterDistance_m(std::max(0.0, ego.speed_mps)) + o.pedestrian_margin_m);
  // Route points kStep apart (and the vertices between); discs of the band's radius plus half
  // the step around them cover the band around the path between them.
  constexpr double kStep = 1.0;  // [m]
  std::vector<Position2d> pts;
  for (double s = s0; s < s1 + kStep; s += kStep) {
    pts.push_back(route.path().pointAt(std::min(s, s1)));
  }
  const auto& vs = route.path().vertexArcLengths();
  for (std::size_t k = 0; k < vs.size(); ++k) {
    if (vs[k] >= s0 && vs[k] <= s1) {
      pts.push_back(route.path().points()[k]);
    }
  }
  // + one cell: the disc test below is on cell centres, a cell any of whose points is in the
  // band is in it.
  const double widen = risk.pedestrian_v_max_mps * risk.t_pred_s + o.pedestrian_margin_m +
                       0.5 * kStep + g.resolution_m;
  Position2d lo = pts.front();
  Position2d hi = lo;
  for (const Position2d& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= widen;
  hi.array() += widen;
  const double inv = 1.0 / g.resolution_m;
  const int x0 =
      std::clamp(static_cast<int>(std::floor((lo.x() - g.origin_m.x()) * inv)), 0, g.width);
  const int y0 =
      std::clamp(static_cast<int>(std::floor((lo.y() - g.origin_m.y()) * inv)), 0, g.height);
  const int x1 =
      std::clamp(static_cast<int>(std::ceil((hi.x() - g.origin_m.x()) * inv)), x0, g.width);
  const int y1 =
      std::clamp(static_cast<int>(std::ceil((hi.y() - g.origin_m.y()) * inv)), y0, g.height);
  PedestrianRegion r;
  r.geometry.resolution_m = g.resolution_m;
  r.geometry.origin_m = g.origin_m + g.resolution_m * Position2d(x0, y0);
  r.geometry.width = x1 - x0;
  r.geometry.height = y1 - y0;
  const int rw = r.geometry.width;
  const int rh = r.geometry.height;
  r.x_lo.assign(static_cast<std::size_t>(rh), rw);
  r.x_hi.assign(static_cast<std::size_t>(rh), 0);
  for (const Position2d& p : pts) {
    // p in local cell units (cell centres at integer + 0.5).
    const double px = (p.x() - r.geometry.origin_m.x()) * inv;
    const double py = (p.y() - r.geometry.origin_m.y()) * inv;
    const double rad = widen * inv;
    const int ya = std::max(0, static_cast<int>(std::floor(py - rad)));
    const int yb = std::min(rh - 1, static_cast<int>(std::ceil(py + rad)));
    for (int y = ya; y <= yb; ++y) {
      const double dy = (y + 0.5) - py;
      const double half2 = rad * rad - dy * dy;
      if (half2 < 0.0) {
        continue;
      }
      const double half = std::sqrt(half2);
      const int xa = std::max(0, static_cast<int>(std::floor(px - half - 0.5)));
      const int xb = std::min(rw, static_cast<int>(std::ceil(px + half + 0.5)));
      auto& l = r.x_lo[static_cast<std::size_t>(y)];
      auto& h = r.x_hi[static_cast<std::size_t>(y)];
      l = std::min(l, xa);
      h = std::max(h, xb);
    }
  }
  return r;
}

/// Integer cell offset from lattice origin a to b, if both lie on one lattice of resolution res.
bool latticeOffset(const Position2d& a, const Position2d& b, double res, long* dx, long* dy) {
  const double fx = (b.x() - a.x()) / res;
  const double fy = (b.y() - a.y()) / res;
  const double rx = std::round(fx);
  const double ry = std::round(fy);
  if (std::abs(fx - rx) > 1e-6 || std::abs(fy - ry) > 1e-6) {
    return false;
  }
  *dx = static_cast<long>(rx);
  *dy = static_cast<long>(ry);
  return true;
}

MemoryReset whyReset(const OcclusionMemory& prev, std::uint64_t map_key, const Route& route,
                     const VisibilityGrid& grid, const EgoState& ego, double stamp_s,
                     bool scan_degenerate, const OcclusionMemoryOptions& o) {
  if (const MemoryReset r = detail::sequenceReset(prev, map_key, route, ego, stamp_s, o);
      r != MemoryReset::kNone) {
    return r;
  }
  if (scan_degenerate) {
    return MemoryReset::kDegenerateScan;
  }
  long dx = 0;
  long dy = 0;
  if (grid.geometry.resolution_m != prev.grid.resolution_m ||
      grid.geometry.width != prev.grid.width || grid.geometry.height != prev.grid.height ||
      !latticeOffset(prev.grid.origin_m, grid.geometry.origin_m, grid.geometry.resolution_m, &dx,
                     &dy)) {
    return MemoryReset::kGridChanged;
  }
  return MemoryReset::kNone;
}

void checkGrid(const VisibilityGrid& g, const char* name) {
  if (g.cells.size() != g.geometry.cellCount() || !(g.geometry.resolution_m > 0.0)) {
    throw InvalidArgument(std::string("occlusion memory: ") + name + " raster has " +
                          std::to_string(g.cells.size()) + " cells, geometry says " +
                          std::to_string(g.geometry.cellCount()));
  }
}

}  // namespace

std::optional<FieldError> OcclusionMemoryOptions::Validate() const {
  if (!finite(max_gap_s) || max_gap_s <= 0.0) {
    return FieldError{"max_gap_s", "must be finite and > 0"};
  }
  if (!finite(max_ego_speed_mps) || max_ego_speed_mps <= 0.0) {
    return FieldError{"max_ego_speed_mps", "must be finite and > 0"};
  }
  if (!finite(pose_jump_tolerance_m) || pose_jump_tolerance_m < 0.0) {
    return FieldError{"pose_jump_tolerance_m", "must be finite and >= 0"};
  }
  if (!finite(pedestrian_margin_m) || pedestrian_margin_m < 0.0) {
    return FieldError{"pedestrian_margin_m", "must be finite and >= 0"};
  }
  return std::nullopt;
}

std::string_view toString(MemoryReset reset) {
  switch (reset) {
    case MemoryReset::kNone:
      return "none";
    case MemoryReset::kFirstFrame:
      return "first-frame";
    case MemoryReset::kStampNotIncreasing:
      return "stamp-not-increasing";
    case MemoryReset::kStampGap:
      return "stamp-gap";
    case MemoryReset::kPoseJump:
      return "pose-jump";
    case MemoryReset::kMapChanged:
      return "map-changed";
    case MemoryReset::kRouteChanged:
      return "route-changed";
    case MemoryReset::kDegenerateScan:
      return "degenerate-scan";
    case MemoryReset::kGridChanged:
      return "grid-changed";
    case MemoryReset::kMisregistered:
      return "misregistered";
  }
  return "none";
}

std::uint64_t laneMapKey(const LaneMap& map) { return map.fingerprint(); }

bool isPossible(const TrackedLane& lane, double s_m) {
  return std::any_of(lane.possible.begin(), lane.possible.end(),
                     [&](const LaneInterval& i) { return s_m >= i.lo_m && s_m <= i.hi_m; });
}

const TrackedLane* findTrackedLane(const OcclusionMemory& memory, LaneId id) {
  const auto it = std::lower_bound(memory.lanes.begin(), memory.lanes.end(), id,
                                   [](const TrackedLane& l, LaneId v) { return l.id < v; });
  return it != memory.lanes.end() && it->id == id ? &*it : nullptr;
}

namespace {

// The steps of updateOcclusionMemory, in the order it runs them.

/// Throws InvalidArgument on invalid options or rasters that do not fit their geometry or differ.
void checkInputs(const VisibilityGrid& vehicle, const VisibilityGrid& pedestrian,
                 const RiskOptions& risk, const OcclusionMemoryOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("occlusion memory options: " + why);
  }
  if (!risk.IsValid(&why)) {
    throw InvalidArgument("risk options: " + why);
  }
  checkGrid(vehicle, "vehicle");
  checkGrid(pedestrian, "pedestrian");
  const GridGeometry& g = vehicle.geometry;
  if (pedestrian.geometry.width != g.width || pedestrian.geometry.height != g.height ||
      pedestrian.geometry.resolution_m != g.resolution_m ||
      pedestrian.geometry.origin_m != g.origin_m) {
    throw InvalidArgument("occlusion memory: vehicle and pedestrian rasters differ in geometry");
  }
}

/// The lanes tracked this frame (sorted by id, each with its cell spans) and their index by id.
struct TrackedWork {
  std::vector<LaneWork> work;
  std::unordered_map<LaneId, std::size_t> index;
};

/// Every lane within the ego's distance to the raster's farthest corner (plus one cell).
TrackedWork trackedWork(const LaneMap& map, const GridGeometry& g, const EgoState& ego) {
  double radius = 0.0;
  for (int cx : {0, 1}) {
    for (int cy : {0, 1}) {
      const Position2d corner =
          g.origin_m + g.resolution_m * Position2d(cx * g.width, cy * g.height);
      radius = std::max(radius, (corner - ego.position_m).norm());
    }
  }
  std::vector<LaneId> ids = map.lanesNear(ego.position_m, radius + g.resolution_m);
  std::sort(ids.begin(), ids.end());
  TrackedWork t;
  t.work.resize(ids.size());
  t.index.reserve(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    t.work[i].lane = &map.at(ids[i]);
    t.index.emplace(ids[i], i);
    laneSpans(*t.work[i].lane, g, t.work[i].spans);
  }
  return t;
}

/// Grows the phantom vehicles of `prev` by v_max dt downstream into each tracked lane's `next`,
/// with entries at lane starts without predecessors and spill from untracked predecessors.
void growVehicles(const LaneMap& map, const OcclusionMemory& prev, const RiskOptions& risk,
                  double dt, TrackedWork& t) {
  std::vector<LaneWork>& work = t.work;
  const std::unordered_map<LaneId, std::size_t>& index = t.index;
  VehicleStep step(work, index, risk.vehicle_v_max_mps * dt);
  auto prevOf = [&](const Lane& lane,
                    std::vector<LaneInterval>& tmp) -> const std::vector<LaneInterval>& {
    if (const TrackedLane* tl = findTrackedLane(prev, lane.id)) {
      return tl->possible;
    }
    tmp.assign(1, {0.0, lane.centerline.length_m()});  // never tracked: all possible
    return tmp;
  };
  std::vector<LaneInterval> tmp;
  std::vector<LaneId> outside_preds;
  for (LaneWork& w : work) {
    step.grow(*w.lane, prevOf(*w.lane, tmp), &w.next);
    if (w.lane->predecessors.empty()) {
      // A lane start without predecessors is an entry (map edge, driveway): a phantom may come
      // in there at any time.
      w.next.push_back({0.0, std::min(risk.vehicle_v_max_mps * dt, w.lane->centerline.length_m())});
      if (risk.vehicle_v_max_mps * dt > w.lane->centerline.length_m()) {
        for (LaneId s : w.lane->successors) {
          step.spillInto(s, risk.vehicle_v_max_mps * dt - w.lane->centerline.length_m(), 1);
        }
      }
    }
    for (LaneId p : w.lane->predecessors) {
      if (index.find(p) == index.end()) {
        outside_preds.push_back(p);
      }
    }
  }
  std::sort(outside_preds.begin(), outside_preds.end());
  outside_preds.erase(std::unique(outside_preds.begin(), outside_preds.end()), outside_preds.end());
  for (LaneId p : outside_preds) {
    const Lane& lane = map.at(p);
    step.grow(lane, prevOf(lane, tmp), nullptr);  // only its spill into tracked successors
  }
}

/// The new tracked lanes: each lane's grown intervals minus its VISIBLE stretches.
void cutByVisible(std::vector<LaneWork>& work, const VisibilityGrid& vehicle,
                  std::vector<TrackedLane>& lanes) {
  std::vector<LaneInterval> visible;
  lanes.reserve(work.size());
  for (LaneWork& w : work) {
    normalize(w.next);
    visible.clear();
    for (const Span& sp : w.spans) {
      if (sp.cell >= 0 && vehicle.cells[static_cast<std::size_t>(sp.cell)] == CellState::kVisible) {
        if (!visible.empty() && sp.s0 <= visible.back().hi_m + 1e-9) {
          visible.back().hi_m = std::max(visible.back().hi_m, sp.s1);
        } else {
          visible.push_back({sp.s0, sp.s1});
        }
      }
    }
    lanes.push_back({w.lane->id, subtract(w.next, visible)});
  }
}

/// The pedestrian band on the raster: its region and rows, its size (rw x rh, rn cells, row
/// stride uw) and its offset (x0, y0) [cells] in the frame's raster.
struct BandCells {
  PedestrianRegion band;
  int rw = 0;
  int rh = 0;
  std::size_t rn = 0;
  std::size_t uw = 0;
  int x0 = 0;
  int y0 = 0;
  int rowLo(int y) const { return band.x_lo[static_cast<std::size_t>(y)]; }
  int rowHi(int y) const { return band.x_hi[static_cast<std::size_t>(y)]; }
};

/// This frame's pedestrian band (pedestrianRegion) with its size and offset on raster `g`.
BandCells bandCells(const Route& route, const GridGeometry& g, const EgoState& ego,
                    const RiskOptions& risk, const OcclusionMemoryOptions& options) {
  BandCells b;
  b.band = pedestrianRegion(route, g, ego, risk, options);
  const GridGeometry& region = b.band.geometry;
  b.rw = region.width;
  b.rh = region.height;
  b.rn = region.cellCount();
  b.uw = static_cast<std::size_t>(b.rw);
  b.x0 = static_cast<int>(std::lround((region.origin_m.x() - g.origin_m.x()) / g.resolution_m));
  b.y0 = static_cast<int>(std::lround((region.origin_m.y() - g.origin_m.y()) / g.resolution_m));
  return b;
}

/// D' (grown bound) and S (cells a hidden pedestrian can be in now: D' = 0 and not VISIBLE) on
/// the band; outside the band (and the box) everything is possible: in_s = 1, D' = 0.
void grownBound(const BandCells& b, const OcclusionMemory& previous, bool carry,
                const VisibilityGrid& pedestrian, float r_grow, std::vector<float>& dprime,
                std::vector<std::uint8_t>& in_s) {
  const GridGeometry& g = pedestrian.geometry;
  const GridGeometry& region = b.band.geometry;
  long ox = 0;
  long oy = 0;
  const bool have_prev =
      carry && previous.pedestrian_region.cellCount() > 0 &&
      latticeOffset(previous.pedestrian_region.origin_m, region.origin_m, g.resolution_m, &ox, &oy);
  const GridGeometry& pg = previous.pedestrian_region;
  dprime.assign(b.rn, 0.0F);
  in_s.assign(b.rn, 1);
  for (int y = 0; y < b.rh; ++y) {
    const std::size_t r0 = static_cast<std::size_t>(y) * b.uw;
    const long py = y + oy;
    const bool prev_row = have_prev && py >= 0 && py < pg.height;
    const CellState* raw = pedestrian.cells.data() +
                           static_cast<std::size_t>(y + b.y0) * static_cast<std::size_t>(g.width) +
                           static_cast<std::size_t>(b.x0);
    const int lo = b.rowLo(y);
    const int hi = b.rowHi(y);
    std::uint8_t* s = in_s.data() + r0;
    // D' = 0 where the previous band has no cell; there S is every cell not VISIBLE now.
    for (int x = lo; x < hi; ++x) {
      s[x] = raw[x] != CellState::kVisible ? 1 : 0;
    }
    if (!prev_row) {
      continue;
    }
    // The cells of this row that the previous band holds: x + ox in [0, pg.width).
    const auto pa = static_cast<int>(std::clamp<long>(-ox, lo, hi));
    const auto pb = static_cast<int>(std::clamp<long>(pg.width - ox, pa, hi));
    const float* prev = previous.pedestrian_clear_m.data() +
                        static_cast<std::size_t>(py) * static_cast<std::size_t>(pg.width);
    float* dp = dprime.data() + r0;
    for (int x = pa; x < pb; ++x) {
      const float d = std::max(0.0F, prev[x + ox] - r_grow);
      dp[x] = d;
      s[x] = d == 0.0F ? s[x] : std::uint8_t{0};
    }
  }
}

/// The chamfer seeds: 0 on S1, far elsewhere in the band (0 outside it).
void seedDistances(const BandCells& b, const std::vector<std::uint8_t>& in_s,
                   std::vector<float>& dist) {
  // S1: S dilated by one cell (3 x 3; the box's edge counts as next to the all-possible outside).
  // The Euclidean distance between cell centres and S1 is the gap between a cell and S's cells, a
  // lower bound of the distance from any point of the cell to the phantom set. Separable: along
  // rows, then along columns.
  const int rw = b.rw;
  const int rh = b.rh;
  const std::size_t uw = b.uw;
  // in_s holds 0 or 1, so the dilation is a bitwise or (branch-free, the compiler vectorises it).
  std::vector<std::uint8_t> row_or(b.rn, 1);
  for (int y = 0; y < rh; ++y) {
    const std::size_t r0 = static_cast<std::size_t>(y) * uw;
    const std::uint8_t* s = in_s.data() + r0;
    std::uint8_t* o = row_or.data() + r0;
    const int lo = b.rowLo(y);
    const int hi = b.rowHi(y);
    for (int x = std::max(lo, 1); x < std::min(hi, rw - 1); ++x) {
      o[x] = s[x - 1] | s[x] | s[x + 1];
    }
    // The box's first and last columns (the all-possible outside is next to them) stay 1.
    if (lo == 0 && hi > 0) {
      o[0] = 1;
    }
    if (hi == rw && lo <= rw - 1) {
      o[rw - 1] = 1;
    }
  }
  constexpr float kFar = 1e30F;
  dist.assign(b.rn, 0.0F);  // the first and last rows are next to the outside: 0
  for (int y = 1; y + 1 < rh; ++y) {
    const std::size_t r0 = static_cast<std::size_t>(y) * uw;
    const std::uint8_t* o = row_or.data() + r0;
    const std::uint8_t* up = o - uw;
    const std::uint8_t* down = o + uw;
    float* d = dist.data() + r0;
    for (int x = b.rowLo(y); x < b.rowHi(y); ++x) {
      d[x] = (o[x] | up[x] | down[x]) != 0 ? 0.0F : kFar;
    }
  }
}

/// Phantom pedestrians: the distance lower bound on the route band, into m (pedestrian_region,
/// pedestrian_clear_m). @returns the band, for clearing the raster.
BandCells updatePedestrians(const OcclusionMemory& previous, bool carry, double dt,
                            const Route& route, const VisibilityGrid& pedestrian,
                            const EgoState& ego, const RiskOptions& risk,
                            const OcclusionMemoryOptions& options, OcclusionMemory& m) {
  const GridGeometry& g = pedestrian.geometry;
  BandCells b = bandCells(route, g, ego, risk, options);
  m.pedestrian_region = b.band.geometry;
  // Growth by v_ped dt: dist(x, P (+) r) >= dist(x, P) - r.
  const auto r_grow = static_cast<float>(risk.pedestrian_v_max_mps * dt);
  std::vector<float> dprime;
  std::vector<std::uint8_t> in_s;
  grownBound(b, previous, carry, pedestrian, r_grow, dprime, in_s);
  std::vector<float> dist;
  seedDistances(b, in_s, dist);
  chamfer(dist, b.band.x_lo, b.band.x_hi, b.rw, b.rh);
  m.pedestrian_clear_m.assign(b.rn, 0.0F);
  const auto to_m = static_cast<float>(g.resolution_m / kChamferRatio);
  for (int y = 0; y < b.rh; ++y) {
    const std::size_t r0 = static_cast<std::size_t>(y) * b.uw;
    for (int x = b.rowLo(y); x < b.rowHi(y); ++x) {
      const std::size_t i = r0 + static_cast<std::size_t>(x);
      m.pedestrian_clear_m[i] = in_s[i] != 0 ? 0.0F : std::max(dprime[i], dist[i] * to_m);
    }
  }
  return b;
}

/// Vehicle raster: an OCCLUDED cell crossed by tracked lanes none of whose pieces in it can hold
/// a phantom is set VISIBLE. @returns the number of cells set.
std::size_t clearVehicleCells(const std::vector<LaneWork>& work,
                              const std::vector<TrackedLane>& lanes, VisibilityGrid& vehicle) {
  std::size_t cleared = 0;
  // flags bit 0: a lane piece lies in the cell; bit 1: a possible one.
  std::vector<std::uint8_t> flags(vehicle.geometry.cellCount(), 0);
  for (std::size_t k = 0; k < work.size(); ++k) {
    const std::vector<LaneInterval>& pos = lanes[k].possible;
    std::size_t j = 0;
    for (const Span& sp : work[k].spans) {
      if (sp.cell < 0) {
        continue;
      }
      while (j < pos.size() && pos[j].hi_m < sp.s0) {
        ++j;
      }
      const bool possible = j < pos.size() && pos[j].lo_m <= sp.s1;
      flags[static_cast<std::size_t>(sp.cell)] |= possible ? 3U : 1U;
    }
  }
  for (const LaneWork& w : work) {
    for (const Span& sp : w.spans) {
      if (sp.cell < 0) {
        continue;
      }
      const auto i = static_cast<std::size_t>(sp.cell);
      if (flags[i] == 1U && vehicle.cells[i] == CellState::kOccluded) {
        vehicle.cells[i] = CellState::kVisible;
        ++cleared;
      }
      flags[i] |= 4U;  // counted once
    }
  }
  return cleared;
}

/// Pedestrian raster: an OCCLUDED band cell with a clearance > 0 is set VISIBLE. @returns the
/// number of cells set.
std::size_t clearPedestrianCells(const BandCells& b, const std::vector<float>& clear_m,
                                 VisibilityGrid& pedestrian) {
  const GridGeometry& g = pedestrian.geometry;
  std::size_t cleared = 0;
  for (int y = 0; y < b.rh; ++y) {
    const float* c = clear_m.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(b.rw);
    CellState* cells = pedestrian.cells.data() +
                       static_cast<std::size_t>(y + b.y0) * static_cast<std::size_t>(g.width) +
                       static_cast<std::size_t>(b.x0);
    for (int x = b.rowLo(y); x < b.rowHi(y); ++x) {
      const bool set = c[x] > 0.0F && cells[x] == CellState::kOccluded;
      cells[x] = set ? CellState::kVisible : cells[x];
      cleared += set ? 1U : 0U;
    }
  }
  return cleared;
}

}  // namespace

OcclusionMemoryUpdate updateOcclusionMemory(const OcclusionMemory& previous, const LaneMap& map,
                                            const Route& route, const VisibilityGrid& vehicle,
                                            const VisibilityGrid& pedestrian, const EgoState& ego,
                                            double stamp_s, bool scan_degenerate,
                                            const RiskOptions& risk,
                                            const OcclusionMemoryOptions& options) {
  checkInputs(vehicle, pedestrian, risk, options);
  const GridGeometry& g = vehicle.geometry;

  OcclusionMemoryUpdate out;
  const std::uint64_t key = laneMapKey(map);
  out.reset = whyReset(previous, key, route, vehicle, ego, stamp_s, scan_degenerate, options);
  const bool carry = out.reset == MemoryReset::kNone;
  const double dt = carry ? stamp_s - previous.stamp_s : 0.0;
  OcclusionMemory& m = out.memory;
  static_cast<FrameSequenceState&>(m) =
      detail::nextSequenceState(previous, carry, key, route, ego, stamp_s);
  m.grid = g;

  // ----- Phantom vehicles: intervals of lane s, grown v_max dt downstream, cut by VISIBLE -----
  TrackedWork tracked = trackedWork(map, g, ego);
  const OcclusionMemory empty;
  growVehicles(map, carry ? previous : empty, risk, dt, tracked);
  cutByVisible(tracked.work, vehicle, m.lanes);

  // ----- Phantom pedestrians: distance lower bound on the route band -----
  const BandCells band =
      updatePedestrians(previous, carry, dt, route, pedestrian, ego, risk, options, m);

  // ----- The rasters the risk stage reads -----
  out.vehicle = vehicle;
  out.pedestrian = pedestrian;
  if (!carry) {
    return out;  // the memoryless rasters, bit for bit
  }
  out.vehicle_cells_cleared = clearVehicleCells(tracked.work, m.lanes, out.vehicle);
  out.pedestrian_cells_cleared = clearPedestrianCells(band, m.pedestrian_clear_m, out.pedestrian);
  return out;
}

}  // namespace srq::risk
