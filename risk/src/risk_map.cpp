#include "srq/risk/risk_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "srq/risk/srq.hpp"

namespace srq::risk {
namespace {

// One lane piece with what evaluating the field on it needs.
struct PieceGeom {
  const Lane* lane = nullptr;
  LanePiece piece;
  double sigma_m = 1.0;
  double cutoff_m = 3.0;  // lateral extent of the field
  Polyline part;          // the piece's stretch of the centerline (lane s = lane_s0_m + part s)
  Position2d lo{0.0, 0.0};
  Position2d hi{0.0, 0.0};
};

std::vector<PieceGeom> pieceGeoms(const DynamicPvs& pvs, const LaneMap& map,
                                  const RiskOptions& options) {
  std::vector<PieceGeom> out;
  auto add = [&](const LanePiece& pc) {
    const Lane* lane = map.find(pc.lane_id);
    if (lane == nullptr || !(pc.lane_s1_m > pc.lane_s0_m)) {
      return;
    }
    PieceGeom g;
    g.lane = lane;
    g.piece = pc;
    g.sigma_m = lateralSigma(lane->width_m, options.lateral_confidence);
    // Set-based sets cover the lane area; SRQ/particles spread laterally by w(d).
    g.cutoff_m = pvs.model == PvsModel::kSetBased ? 0.5 * lane->width_m
                                                  : options.lateral_cutoff_sigma * g.sigma_m;
    g.part = lane->centerline.slice(pc.lane_s0_m, pc.lane_s1_m);
    g.lo = g.part.points().front();
    g.hi = g.part.points().front();
    for (const Position2d& p : g.part.points()) {
      g.lo = g.lo.cwiseMin(p);
      g.hi = g.hi.cwiseMax(p);
    }
    g.lo.array() -= g.cutoff_m;
    g.hi.array() += g.cutoff_m;
    out.push_back(g);
  };
  for (const LanePiece& pc : pvs.occluded_pieces) {
    add(pc);
  }
  for (const LanePiece& pc : pvs.reach_pieces) {
    add(pc);
  }
  return out;
}

double lateralFactor(const DynamicPvs& pvs, const PieceGeom& g, double d_m) {
  if (std::abs(d_m) > g.cutoff_m) {
    return 0.0;
  }
  if (pvs.model == PvsModel::kSetBased) {
    return 1.0;
  }
  // Paper eq. r(s, d) = o(s) w(d), w = N(0, sigma^2).
  const double z = d_m / g.sigma_m;
  return std::exp(-0.5 * z * z) / (g.sigma_m * std::sqrt(2.0 * std::numbers::pi));
}

double riskOnPieces(const DynamicPvs& pvs, const std::vector<PieceGeom>& geoms, const Position2d& p,
                    double tol_m) {
  double best = 0.0;
  for (const PieceGeom& g : geoms) {
    if ((p.array() < g.lo.array()).any() || (p.array() > g.hi.array()).any()) {
      continue;
    }
    // Projection onto the piece's own stretch (extended at its ends like Polyline::project).
    FrenetPoint f = g.part.project(p);
    f.s_m += g.piece.lane_s0_m;
    if (f.s_m < g.piece.lane_s0_m - tol_m || f.s_m > g.piece.lane_s1_m + tol_m) {
      continue;
    }
    const double lat = lateralFactor(pvs, g, f.d_m);
    if (lat <= 0.0) {
      continue;
    }
    const double s = std::clamp(f.s_m, g.piece.lane_s0_m, g.piece.lane_s1_m);
    best = std::max(best, pvs.longitudinalRisk(g.piece.pvsS(s)) * lat);
  }
  return best;
}

// Scratch layer that is max-combined within one set and then added to the output. The buffer is
// a per-thread scratch kept all-zero between uses (touched cells are reset), so painting does not
// allocate and fault in a second raster every call.
class MaxLayer {
 public:
  explicit MaxLayer(std::size_t n) : v_(scratch()) {
    if (v_.size() < n) {
      v_.resize(n, 0.0F);
    }
  }
  ~MaxLayer() {
    for (std::size_t i : touched_) {
      v_[i] = 0.0F;
    }
  }
  MaxLayer(const MaxLayer&) = delete;
  MaxLayer& operator=(const MaxLayer&) = delete;
  MaxLayer(MaxLayer&&) = delete;
  MaxLayer& operator=(MaxLayer&&) = delete;
  void put(std::size_t i, float x) {
    if (x > v_[i]) {
      if (v_[i] == 0.0F) {
        touched_.push_back(i);
      }
      v_[i] = x;
    }
  }
  void flushInto(std::vector<float>& out) {
    for (std::size_t i : touched_) {
      out[i] += v_[i];
      v_[i] = 0.0F;
    }
    touched_.clear();
  }

 private:
  static std::vector<float>& scratch() {
    thread_local std::vector<float> buffer;
    return buffer;
  }
  std::vector<float>& v_;
  std::vector<std::size_t> touched_;
};

}  // namespace

double pvsRiskAt(const DynamicPvs& pvs, const LaneMap& map, const RiskOptions& options,
                 const Position2d& p_m) {
  return riskOnPieces(pvs, pieceGeoms(pvs, map, options), p_m, 0.05);
}

double vehicleRiskAt(const RiskResult& result, const LaneMap& map, const RiskOptions& options,
                     const Position2d& p_m) {
  double r = 0.0;
  for (const DynamicPvs& pvs : result.dynamic_pvs) {
    r += pvsRiskAt(pvs, map, options, p_m);
  }
  return r;
}

std::size_t RouteRiskProfile::sampleCount(double length_m, double step_m) {
  return static_cast<std::size_t>(std::floor(length_m / step_m + 1e-9)) + 1;
}

RouteRiskProfile RouteRiskProfile::zeros(double length_m, double step_m) {
  const std::size_t n = sampleCount(length_m, step_m);
  RouteRiskProfile prof;
  prof.s_m.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    prof.s_m[k] = static_cast<double>(k) * step_m;
  }
  prof.risk.assign(n, 0.0);
  prof.vehicle_risk.assign(n, 0.0);
  prof.pedestrian_risk.assign(n, 0.0);
  return prof;
}

RouteRiskProfile computeRouteProfile(const RiskResult& result, const LaneMap& map,
                                     const Route& route, const RiskOptions& options) {
  const double step = options.route_step_m;
  RouteRiskProfile prof = RouteRiskProfile::zeros(route.length_m(), step);
  const std::size_t n = prof.size();
  std::vector<Position2d> pts(n);
  for (std::size_t k = 0; k < n; ++k) {
    pts[k] = route.path().pointAt(prof.s_m[k]);
  }
  for (const DynamicPvs& pvs : result.dynamic_pvs) {
    const auto geoms = pieceGeoms(pvs, map, options);
    for (std::size_t k = 0; k < n; ++k) {
      prof.vehicle_risk[k] += riskOnPieces(pvs, geoms, pts[k], 0.05);
    }
  }
  // Pedestrian lines sit on the same route-step grid; their risk on the route is the line's
  // risk at its target point (u = reach).
  for (const PedestrianLine& line : result.ppz.lines) {
    const auto k = static_cast<std::size_t>(std::lround(line.route_s_m / step));
    if (k < n) {
      prof.pedestrian_risk[k] += result.ppz.lineRisk(line, line.reach_m);
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    prof.risk[k] = prof.vehicle_risk[k] + prof.pedestrian_risk[k];
  }
  return prof;
}

namespace {

// The steps of paint(): one lane piece, one pedestrian line.

/// The raster being painted and the sample spacing h [m] along and across a set.
struct PaintFrame {
  const GridGeometry& geometry;
  double h;
  double res;
  double inv_res;
  double ox;
  double oy;
};

/// Paints the field r(s, d) = o(s) w(d) of one lane piece into `layer` at the cell centres its
/// samples visit; `lut` is scratch for the lateral factor's table.
void paintPiece(const DynamicPvs& pvs, const PieceGeom& g, const PaintFrame& frame,
                std::vector<double>& lut, MaxLayer& layer) {
  const GridGeometry& geometry = frame.geometry;
  const double h = frame.h;
  const double res = frame.res;
  const double inv_res = frame.inv_res;
  const double ox = frame.ox;
  const double oy = frame.oy;
  // One cell beyond the cutoff so that cells whose centre is inside get visited.
  const int n_d = static_cast<int>(std::ceil(g.cutoff_m / h)) + 1;
  // Lateral factor tabulated on |d| (linear interpolation; the table step is 1/50 of sigma,
  // relative error < 1e-4).
  const double lut_step = g.sigma_m / 50.0;
  const int n_lut = static_cast<int>(std::ceil((g.cutoff_m + 2.0 * h) / lut_step)) + 2;
  lut.resize(static_cast<std::size_t>(n_lut));
  for (int q = 0; q < n_lut; ++q) {
    lut[static_cast<std::size_t>(q)] = lateralFactor(pvs, g, q * lut_step);
  }
  const bool step_lateral = pvs.model == PvsModel::kSetBased;
  auto lateral = [&](double d) {
    const double a = std::abs(d);
    if (a > g.cutoff_m) {
      return 0.0;
    }
    if (step_lateral) {
      return 1.0;
    }
    const double q = a / lut_step;
    const auto q0 = static_cast<std::size_t>(q);
    const double f = q - static_cast<double>(q0);
    return (1.0 - f) * lut[q0] + f * lut[q0 + 1];
  };
  const double len = g.piece.lane_s1_m - g.piece.lane_s0_m;
  const int n_s = std::max(1, static_cast<int>(std::ceil(len / h)));
  for (int i = 0; i <= n_s; ++i) {
    const double s = g.piece.lane_s0_m + len * i / n_s;
    // Skip stretches without support (cheap test at the sample, one cell of slack).
    if (pvs.longitudinalRisk(g.piece.pvsS(s)) <= 0.0 &&
        pvs.longitudinalRisk(g.piece.pvsS(s + 2.0 * h)) <= 0.0 &&
        pvs.longitudinalRisk(g.piece.pvsS(s - 2.0 * h)) <= 0.0) {
      continue;
    }
    const Position2d c = g.lane->centerline.pointAt(s);
    const Vector2d t = g.lane->centerline.tangentAt(s);
    const Vector2d nrm(-t.y(), t.x());
    // Sample position in cell units relative to the grid origin.
    const double cx = (c.x() - ox) * inv_res;
    const double cy = (c.y() - oy) * inv_res;
    const double step_x = h * inv_res * nrm.x();
    const double step_y = h * inv_res * nrm.y();
    for (int j = -n_d; j <= n_d; ++j) {
      const double fx = cx + j * step_x;
      const double fy = cy + j * step_y;
      if (fx < 0.0 || fy < 0.0 || fx >= geometry.width || fy >= geometry.height) {
        continue;
      }
      const int ix = static_cast<int>(fx);
      const int iy = static_cast<int>(fy);
      // The field at the cell centre, in this sample's local Frenet frame: the map holds
      // r(s, d) at cell centres, the same field the route profile samples.
      const double off_x = (ix + 0.5 - cx) * res;
      const double off_y = (iy + 0.5 - cy) * res;
      const double lat = lateral(off_x * nrm.x() + off_y * nrm.y());
      if (lat <= 0.0) {
        continue;
      }
      const double s_c =
          std::clamp(s + off_x * t.x() + off_y * t.y(), g.piece.lane_s0_m, g.piece.lane_s1_m);
      const double v = pvs.longitudinalRisk(g.piece.pvsS(s_c)) * lat;
      if (v > 0.0) {
        layer.put(static_cast<std::size_t>(iy) * static_cast<std::size_t>(geometry.width) +
                      static_cast<std::size_t>(ix),
                  static_cast<float>(v));
      }
    }
  }
}

/// Paints one pedestrian line's risk into `layer` at the cells its samples visit (samples h
/// apart along the line and across it, half the line spacing to either side).
void paintLine(const PedestrianZone& z, const PedestrianLine& line, const GridGeometry& geometry,
               double h, MaxLayer& layer) {
  const Vector2d across(-line.toward_route.y(), line.toward_route.x());
  const double u0 = line.runs.front().u_start_m;
  const int n_u = std::max(1, static_cast<int>(std::ceil((line.reach_m - u0) / h)));
  const int n_t = std::max(1, static_cast<int>(std::floor(0.5 * z.line_spacing_m / h)));
  for (int i = 0; i <= n_u; ++i) {
    const double u = u0 + (line.reach_m - u0) * i / n_u;
    const Position2d c = line.pointAt(u);
    for (int j = -n_t; j < n_t; ++j) {
      const auto cell = geometry.cellOf(c + ((j + 0.5) * h) * across);
      if (!cell) {
        continue;
      }
      // Line coordinate of the cell centre (clamped to the line's end at the route).
      const double u_c =
          std::min(line.reach_m, u + (geometry.cellCenter(*cell) - c).dot(line.toward_route));
      const double r = z.lineRisk(line, u_c);
      if (r > 0.0) {
        layer.put(geometry.linearIndex(*cell), static_cast<float>(r));
      }
    }
  }
}

// The painting of paintRiskMap(), restricted to the phantom vehicles and/or the pedestrians.
FloatGrid paint(const RiskResult& result, const LaneMap& map, const GridGeometry& geometry,
                const RiskOptions& options, bool vehicles, bool pedestrians) {
  FloatGrid out = FloatGrid::zeros(geometry);
  // Sample spacing below cell / sqrt(2): every cell whose centre is in a set gets visited.
  const double h = 0.7 * geometry.resolution_m;
  const double res = geometry.resolution_m;
  const double inv_res = 1.0 / res;
  const PaintFrame frame{geometry, h, res, inv_res, geometry.origin_m.x(), geometry.origin_m.y()};
  MaxLayer layer(geometry.cellCount());
  std::vector<double> lut;
  const std::vector<DynamicPvs> none;
  for (const DynamicPvs& pvs : vehicles ? result.dynamic_pvs : none) {
    for (const PieceGeom& g : pieceGeoms(pvs, map, options)) {
      paintPiece(pvs, g, frame, lut, layer);
    }
    layer.flushInto(out.values);
  }
  // Pedestrians: each side is one layer (lines one route step apart do not overlap).
  const PedestrianZone& z = result.ppz;
  for (int side : {1, -1}) {
    for (const PedestrianLine& line : z.lines) {
      if (!pedestrians || line.side != side || line.runs.empty()) {
        continue;
      }
      paintLine(z, line, geometry, h, layer);
    }
    layer.flushInto(out.values);
  }
  if (result.method == RiskMethod::kSetBased) {
    for (float& v : out.values) {
      v = std::min(v, 1.0F);  // an indicator: reachable or not
    }
  }
  return out;
}

}  // namespace

FloatGrid paintRiskMap(const RiskResult& result, const LaneMap& map, const Route& route,
                       const GridGeometry& geometry, const RiskOptions& options) {
  (void)route;
  return paint(result, map, geometry, options, true, true);
}

RiskLayers paintRiskLayers(const RiskResult& result, const LaneMap& map,
                           const GridGeometry& geometry, const RiskOptions& options) {
  return {paint(result, map, geometry, options, true, false),
          paint(result, map, geometry, options, false, true)};
}

}  // namespace srq::risk
