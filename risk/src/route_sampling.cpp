#include "srq/risk/route_sampling.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"

namespace srq::risk {
namespace {

// Reads one layer at map points (nearest cell or bilinear between cell centres).
class LayerReader {
 public:
  LayerReader(const GridGeometry& g, const std::vector<float>& v, GridInterpolation interp)
      : g_(g), v_(v), interp_(interp) {}

  /// nullopt outside the grid.
  std::optional<double> at(const Position2d& p) const {
    const auto cell = g_.cellOf(p);
    if (!cell) {
      return std::nullopt;
    }
    if (interp_ == GridInterpolation::kNearest) {
      return v_[g_.linearIndex(*cell)];
    }
    // Bilinear between the centres around p; at the border the edge cell repeats.
    const double fx = (p.x() - g_.origin_m.x()) / g_.resolution_m - 0.5;
    const double fy = (p.y() - g_.origin_m.y()) / g_.resolution_m - 0.5;
    const double x0 = std::floor(fx);
    const double y0 = std::floor(fy);
    const double tx = fx - x0;
    const double ty = fy - y0;
    auto val = [&](double x, double y) {
      const int ix = std::clamp(static_cast<int>(x), 0, g_.width - 1);
      const int iy = std::clamp(static_cast<int>(y), 0, g_.height - 1);
      return static_cast<double>(v_[g_.linearIndex({ix, iy})]);
    };
    return (1.0 - ty) * ((1.0 - tx) * val(x0, y0) + tx * val(x0 + 1.0, y0)) +
           ty * ((1.0 - tx) * val(x0, y0 + 1.0) + tx * val(x0 + 1.0, y0 + 1.0));
  }

 private:
  const GridGeometry& g_;
  const std::vector<float>& v_;
  GridInterpolation interp_;
};

void checkLayer(const RiskGridLayers& grid, const std::vector<float>& v, const char* name) {
  if (v.empty()) {
    return;
  }
  const GridGeometry& g = grid.geometry;
  if (v.size() != g.cellCount()) {
    throw ValidationError(formatted("risk grid layer %s: %zu values, the geometry has %zu cells",
                                    name, v.size(), g.cellCount()));
  }
  // One branch-free pass first (the planner reads a 500 x 500 map every frame): as IEEE-754
  // bits, the floats in [+0, FLT_MAX] are exactly the words <= 0x7F7FFFFF (sign clear, exponent
  // not all ones), so the largest word says whether any value is NaN, infinite or negative; a
  // max reduction vectorises. -0.0 (0x80000000) takes the exact loop below, which accepts it.
  std::uint32_t max_bits = 0;
  for (const float x : v) {
    max_bits = std::max(max_bits, std::bit_cast<std::uint32_t>(x));
  }
  if (max_bits <= std::bit_cast<std::uint32_t>(std::numeric_limits<float>::max())) {
    return;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float x = v[i];
    if (!(std::isfinite(x) && x >= 0.0F)) {
      const auto w = static_cast<std::size_t>(g.width);
      throw ValidationError(
          formatted("risk grid layer %s: cell (%zu, %zu) is %g (risk must be finite and >= 0)",
                    name, i % w, i / w, static_cast<double>(x)));
    }
  }
}

// The route samples s_k = k step (as computeRouteProfile lays them out) and at each the
// corridor's points c_k + d n_k, d = 0, then every half cell out to +-w, and +-w itself: what
// sampleRouteRisk() reads and routeSamplingWindow() bounds.
class Corridor {
 public:
  Corridor(const Polyline& path, const RouteSamplingOptions& options, double resolution_m)
      : path_(path),
        step_m_(options.step_m),
        samples_(RouteRiskProfile::sampleCount(path.length_m(), options.step_m)) {
    offsets_.push_back(0.0);
    const double w = options.corridor_half_width_m;
    if (w > 0.0) {
      const double h = 0.5 * resolution_m;
      const auto n = static_cast<int>(std::ceil(w / h));
      for (int j = 1; j <= n; ++j) {
        const double d = std::min(w, j * h);
        offsets_.push_back(d);
        offsets_.push_back(-d);
      }
    }
  }

  std::size_t samples() const { return samples_; }
  double s(std::size_t k) const { return static_cast<double>(k) * step_m_; }
  const std::vector<double>& offsets() const { return offsets_; }
  /// Sample k's corridor points, in offsets() order.
  void points(std::size_t k, std::vector<Position2d>& out) const {
    const Position2d c = path_.pointAt(s(k));
    const Vector2d t = path_.tangentAt(s(k));
    const Vector2d nrm(-t.y(), t.x());
    out.clear();
    for (const double d : offsets_) {
      out.emplace_back(c + d * nrm);
    }
  }

 private:
  const Polyline& path_;
  double step_m_;
  std::size_t samples_;
  std::vector<double> offsets_;
};

}  // namespace

const char* toString(GridInterpolation i) {
  return i == GridInterpolation::kNearest ? "nearest" : "bilinear";
}

std::optional<FieldError> RouteSamplingOptions::Validate() const {
  if (!(std::isfinite(step_m) && step_m > 0.0)) {
    return FieldError{"step_m", "must be a finite value > 0"};
  }
  if (!(std::isfinite(corridor_half_width_m) && corridor_half_width_m >= 0.0)) {
    return FieldError{"corridor_half_width_m", "must be a finite value >= 0"};
  }
  return std::nullopt;
}

void validateRiskGrid(const RiskGridLayers& grid) {
  const GridGeometry& g = grid.geometry;
  if (g.width <= 0 || g.height <= 0) {
    throw ValidationError(
        formatted("risk grid: size %d x %d cells (must be > 0)", g.width, g.height));
  }
  if (!(std::isfinite(g.resolution_m) && g.resolution_m > 0.0)) {
    throw ValidationError(formatted("risk grid: resolution %g m (must be > 0)", g.resolution_m));
  }
  if (!g.origin_m.allFinite()) {
    throw ValidationError("risk grid: origin is not finite");
  }
  if (grid.risk.empty() && !grid.hasClassLayers()) {
    throw ValidationError(
        "risk grid: no risk layer (needs `risk` or both `vehicle_risk` and `pedestrian_risk`)");
  }
  checkLayer(grid, grid.vehicle_risk, "vehicle_risk");
  checkLayer(grid, grid.pedestrian_risk, "pedestrian_risk");
  checkLayer(grid, grid.risk, "risk");
}

RouteRiskProfile sampleRouteRisk(const RiskGridLayers& grid, const Polyline& path,
                                 const RouteSamplingOptions& options, std::vector<bool>* covered) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("sampleRouteRisk: " + why);
  }
  if (path.empty()) {
    throw InvalidArgument("sampleRouteRisk: empty route path");
  }
  const bool classes = grid.hasClassLayers();
  const std::vector<float>& veh = classes ? grid.vehicle_risk : grid.risk;
  const std::vector<float>& ped = classes ? grid.pedestrian_risk : grid.risk;
  const std::size_t cells = grid.geometry.cellCount();
  if (veh.size() != cells || ped.size() != cells) {
    throw InvalidArgument("sampleRouteRisk: the risk layers do not match the grid geometry");
  }
  const LayerReader rv(grid.geometry, veh, options.interpolation);
  const LayerReader rp(grid.geometry, ped, options.interpolation);
  const Corridor corridor(path, options, grid.geometry.resolution_m);

  RouteRiskProfile prof = RouteRiskProfile::zeros(path.length_m(), options.step_m);
  const std::size_t n = prof.size();
  if (covered != nullptr) {
    covered->assign(n, true);
  }
  std::vector<Position2d> points;
  for (std::size_t k = 0; k < n; ++k) {
    const double s = prof.s_m[k];
    corridor.points(k, points);
    double v = 0.0;
    double p = 0.0;
    for (std::size_t j = 0; j < points.size(); ++j) {
      const Position2d& q = points[j];
      const auto a = rv.at(q);
      const auto b = rp.at(q);
      if ((!a || !b) && covered != nullptr) {
        (*covered)[k] = false;  // the whole sample is the caller's: a part would read low
        v = 0.0;
        p = 0.0;
        break;
      }
      if (!a || !b) {
        throw ValidationError(formatted(
            "risk grid: route s %.2f m (offset %.2f m) at (%.2f, %.2f) is outside the grid "
            "[%.2f, %.2f] x [%.2f, %.2f]",
            s, corridor.offsets()[j], q.x(), q.y(), grid.geometry.origin_m.x(),
            grid.geometry.origin_m.x() + grid.geometry.width * grid.geometry.resolution_m,
            grid.geometry.origin_m.y(),
            grid.geometry.origin_m.y() + grid.geometry.height * grid.geometry.resolution_m));
      }
      v = std::max(v, *a);
      p = std::max(p, *b);
    }
    prof.vehicle_risk[k] = v;
    prof.pedestrian_risk[k] = p;
    prof.risk[k] = v + p;
  }
  return prof;
}

CellWindow routeSamplingWindow(const GridGeometry& grid, const Polyline& path,
                               const RouteSamplingOptions& options, double margin_m) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("routeSamplingWindow: " + why);
  }
  if (path.empty()) {
    throw InvalidArgument("routeSamplingWindow: empty route path");
  }
  if (!(std::isfinite(margin_m) && margin_m >= 0.0)) {
    throw InvalidArgument("routeSamplingWindow: margin_m must be a finite value >= 0");
  }
  const Corridor corridor(path, options, grid.resolution_m);
  // One cell more than the margin: bilinear reads the centres around a point, which lie at
  // most one cell from the cell containing it.
  const int pad = 1 + static_cast<int>(std::ceil(margin_m / grid.resolution_m));
  CellIndex lo(std::numeric_limits<int>::max(), std::numeric_limits<int>::max());
  CellIndex hi(std::numeric_limits<int>::min(), std::numeric_limits<int>::min());
  std::vector<Position2d> points;
  for (std::size_t k = 0; k < corridor.samples(); ++k) {
    corridor.points(k, points);
    for (const Position2d& q : points) {
      const CellIndex c = grid.cellOfUnchecked(q);
      if (grid.contains(c)) {
        lo = lo.min(c);
        hi = hi.max(c);
      }
    }
  }
  CellWindow w;
  if (lo.x() > hi.x()) {
    return w;  // the corridor never enters the grid
  }
  w.lo = (lo - pad).max(CellIndex(0, 0));
  w.hi = (hi + pad).min(CellIndex(grid.width - 1, grid.height - 1));
  return w;
}

}  // namespace srq::risk
