// Visibility rasters: from the scan's evidence per target height (evidenceVisibility) and by 2D
// ray casting over an obstacle footprint (computeVisibility); rules in visibility_raster.hpp and
// docs/visibility.md.
#include "srq/mapping/visibility_raster.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>

#include "fast_math.hpp"
#include "srq/base/errors.hpp"

namespace srq::mapping {
namespace {

// Amanatides & Woo grid traversal in continuous cell coordinates (cell (i, j) = [i, i+1) x
// [j, j+1)). Calls visit(i, j) for each cell from the start cell to the end cell; visit returns
// false to stop. Ties (the segment passes exactly through a cell corner) step x first, then y, so
// the walk is 4-connected and has exactly |di| + |dj| steps.
template <typename Visit>
void walkCells(double u0, double v0, double u1, double v1, Visit&& visit) {
  int i = static_cast<int>(std::floor(u0));
  int j = static_cast<int>(std::floor(v0));
  const int i_end = static_cast<int>(std::floor(u1));
  const int j_end = static_cast<int>(std::floor(v1));
  const double du = u1 - u0;
  const double dv = v1 - v0;
  const int si = du > 0 ? 1 : -1;
  const int sj = dv > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double t_delta_u = du != 0.0 ? std::abs(1.0 / du) : kInf;
  const double t_delta_v = dv != 0.0 ? std::abs(1.0 / dv) : kInf;
  double t_max_u = du != 0.0 ? ((si > 0 ? (i + 1) - u0 : u0 - i) * t_delta_u) : kInf;
  double t_max_v = dv != 0.0 ? ((sj > 0 ? (j + 1) - v0 : v0 - j) * t_delta_v) : kInf;
  int left_i = std::abs(i_end - i);
  int left_j = std::abs(j_end - j);
  if (!visit(i, j)) {
    return;
  }
  while (left_i > 0 || left_j > 0) {
    // Step the axis whose boundary comes first; never step past the end cell on an axis.
    const bool step_u = left_j == 0 || (left_i > 0 && t_max_u <= t_max_v);
    if (step_u) {
      i += si;
      t_max_u += t_delta_u;
      --left_i;
    } else {
      j += sj;
      t_max_v += t_delta_v;
      --left_j;
    }
    if (!visit(i, j)) {
      return;
    }
  }
}

}  // namespace

std::optional<FieldError> VisibilityOptions::Validate() const {
  if (!(resolution_m > 0.0) || !(size_x_m >= resolution_m) || !(size_y_m >= resolution_m)) {
    return FieldError{"resolution_m", "must be > 0 and size_x_m, size_y_m >= resolution_m"};
  }
  if (size_x_m / resolution_m * (size_y_m / resolution_m) > 64.0e6) {
    return FieldError{"size_x_m", "and size_y_m give a raster larger than 64 M cells"};
  }
  if (!(height_min_m < height_max_m)) {
    return FieldError{"height_min_m", "must be < height_max_m"};
  }
  if (!(max_range_m > 0.0)) {
    return FieldError{"max_range_m", "must be > 0"};
  }
  if (!(pedestrian_height_m > 0.0) || !(vehicle_height_m > 0.0)) {
    return FieldError{"pedestrian_height_m", "and vehicle_height_m must be > 0"};
  }
  if (!(behind_obstacle_margin_m >= 0.0) ||
      !(behind_obstacle_margin_m < std::min(pedestrian_height_m, vehicle_height_m))) {
    return FieldError{"behind_obstacle_margin_m",
                      "must be >= 0 and below pedestrian_height_m and vehicle_height_m"};
  }
  if (!(through_obstacle_shadow_m >= 0.0)) {
    return FieldError{"through_obstacle_shadow_m", "must be >= 0"};
  }
  if (degenerate_min_points < 0 ||
      !(degenerate_min_azimuth_coverage >= 0.0 && degenerate_min_azimuth_coverage <= 1.0)) {
    return FieldError{"degenerate_min_points",
                      "must be >= 0 and degenerate_min_azimuth_coverage in [0, 1]"};
  }
  if (!(min_occluder_area_m2 >= 0.0)) {
    return FieldError{"min_occluder_area_m2", "must be >= 0"};
  }
  if (closing_radius_cells < 0 || closing_radius_cells > 20) {
    return FieldError{"closing_radius_cells", "must be in [0, 20]"};
  }
  return std::nullopt;
}

std::vector<CellIndex> traverseCells(const GridGeometry& g, const Position2d& from_m,
                                     const Position2d& to_m) {
  std::vector<CellIndex> out;
  bool entered = false;
  walkCells((from_m.x() - g.origin_m.x()) / g.resolution_m,
            (from_m.y() - g.origin_m.y()) / g.resolution_m,
            (to_m.x() - g.origin_m.x()) / g.resolution_m,
            (to_m.y() - g.origin_m.y()) / g.resolution_m, [&](int i, int j) {
              const CellIndex c(i, j);
              if (!g.contains(c)) {
                return !entered;  // skip until inside; stop once the walk leaves the grid
              }
              entered = true;
              out.push_back(c);
              return true;
            });
  return out;
}

namespace {

// The steps of cleanFootprint: closing, then speckle removal.

/// d[i] = d[i] OR (dilate) / AND (erode) s[i] for n cells, eight at a time in a 64-bit word.
void combineCells(std::uint8_t* d, const std::uint8_t* s, int n, bool dilate) {
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t dw = 0;
    std::uint64_t sw = 0;
    std::memcpy(&dw, d + i, 8);
    std::memcpy(&sw, s + i, 8);
    dw = dilate ? (dw | sw) : (dw & sw);
    std::memcpy(d + i, &dw, 8);
  }
  for (; i < n; ++i) {
    d[i] = static_cast<std::uint8_t>(dilate ? (d[i] | s[i]) : (d[i] & s[i]));
  }
}

/// One (2r+1) window pass along the rows of a pw x ph buffer, src into dst.
void windowPassRows(const std::vector<std::uint8_t>& src, std::vector<std::uint8_t>& dst, int pw,
                    int ph, int r, bool dilate) {
  const int inner = pw - 2 * r;  // cells whose window lies inside the row
  for (int y = 0; y < ph; ++y) {
    const std::uint8_t* row = &src[static_cast<std::size_t>(y) * pw];
    std::uint8_t* drow = &dst[static_cast<std::size_t>(y) * pw];
    if (inner > 0) {
      std::copy_n(row, inner, drow + r);
      for (int d = 1; d <= 2 * r; ++d) {
        combineCells(drow + r, row + d, inner, dilate);
      }
    }
    // The clipped windows at both ends (all of the row if it is shorter than a window).
    for (int x = 0; x < pw; x = (x == r - 1 && inner > 0) ? pw - r : x + 1) {
      std::uint8_t v = 0;
      if (dilate) {
        for (int i = std::max(0, x - r); i <= std::min(pw - 1, x + r); ++i) {
          v = static_cast<std::uint8_t>(v | row[i]);
        }
      }
      drow[x] = v;
    }
  }
}

/// One (2r+1) window pass along the columns of a pw x ph buffer, src into dst.
void windowPassColumns(const std::vector<std::uint8_t>& src, std::vector<std::uint8_t>& dst, int pw,
                       int ph, int r, bool dilate) {
  const int full = 2 * r + 1;
  for (int y = 0; y < ph; ++y) {
    std::uint8_t* drow = &dst[static_cast<std::size_t>(y) * pw];
    const int lo = std::max(0, y - r);
    const int hi = std::min(ph - 1, y + r);
    if (!dilate && hi - lo + 1 < full) {
      std::fill_n(drow, pw, 0);
      continue;
    }
    std::copy_n(&src[static_cast<std::size_t>(lo) * pw], pw, drow);
    for (int yy = lo + 1; yy <= hi; ++yy) {
      combineCells(drow, &src[static_cast<std::size_t>(yy) * pw], pw, dilate);
    }
  }
}

/// Morphological closing of fp with a (2r+1)^2 square (r > 0).
void closeFootprint(const GridGeometry& g, std::vector<std::uint8_t>& fp, int r) {
  const int w = g.width;
  const int h = g.height;
  // Closing = dilation then erosion with a (2r+1)^2 square, each separable into row and column
  // passes, on a copy padded by 2r empty cells: the erosion of a cell near the border then sees
  // the true dilation outside the grid, so closing neither eats obstacles at the border nor
  // grows them there.
  const int pad = 2 * r;
  const int pw = w + 2 * pad;
  const int ph = h + 2 * pad;
  // thread_local scratch: fresh 250k-cell buffers per frame would cost page faults.
  thread_local std::vector<std::uint8_t> a;
  thread_local std::vector<std::uint8_t> b;
  a.assign(static_cast<std::size_t>(pw) * ph, 0);
  b.assign(a.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      a[static_cast<std::size_t>(y + pad) * pw + (x + pad)] =
          fp[static_cast<std::size_t>(y) * w + x] != 0U ? 1 : 0;
    }
  }
  // 1D passes of a (2r+1) window on 0/1 cells: dilation = OR of the window, erosion = AND of
  // it, where a window clipped by the buffer edge is never all set (erosion gives 0 there).
  // Written as ORs/ANDs of whole shifted rows, eight cells (bytes) per 64-bit operation.
  windowPassRows(a, b, pw, ph, r, true);
  windowPassColumns(b, a, pw, ph, r, true);
  windowPassRows(a, b, pw, ph, r, false);
  windowPassColumns(b, a, pw, ph, r, false);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      fp[static_cast<std::size_t>(y) * w + x] =
          a[static_cast<std::size_t>(y + pad) * pw + (x + pad)];
    }
  }
}

/// Clears the 8-connected components of fp with fewer than min_cells cells: they are speckle.
void removeSpeckle(const GridGeometry& g, std::vector<std::uint8_t>& fp, std::size_t min_cells) {
  const int w = g.width;
  const int h = g.height;
  thread_local std::vector<std::uint8_t> seen;
  thread_local std::vector<std::size_t> stack;
  thread_local std::vector<std::size_t> comp;
  seen.assign(fp.size(), 0);
  for (std::size_t start = 0; start < fp.size(); ++start) {
    if (fp[start] == 0U || seen[start] != 0U) {
      continue;
    }
    comp.clear();
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const std::size_t idx = stack.back();
      stack.pop_back();
      comp.push_back(idx);
      const int x = static_cast<int>(idx % static_cast<std::size_t>(w));
      const int y = static_cast<int>(idx / static_cast<std::size_t>(w));
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) {
            continue;
          }
          const std::size_t n = static_cast<std::size_t>(ny) * w + nx;
          if (fp[n] != 0U && seen[n] == 0U) {
            seen[n] = 1;
            stack.push_back(n);
          }
        }
      }
    }
    if (comp.size() < min_cells) {
      for (const std::size_t idx : comp) {
        fp[idx] = 0;
      }
    }
  }
}

}  // namespace

void cleanFootprint(const GridGeometry& geometry, std::vector<std::uint8_t>& footprint,
                    const VisibilityOptions& options) {
  const GridGeometry& g = geometry;
  std::vector<std::uint8_t>& fp = footprint;
  const VisibilityOptions& o = options;
  if (fp.size() != g.cellCount()) {
    throw InvalidArgument("cleanFootprint: footprint has " + std::to_string(fp.size()) +
                          " cells, geometry " + std::to_string(g.cellCount()));
  }
  const int r = o.closing_radius_cells;
  if (r > 0) {
    closeFootprint(g, fp, r);
  }
  const double cell_area = g.resolution_m * g.resolution_m;
  const auto min_cells =
      static_cast<std::size_t>(std::ceil(o.min_occluder_area_m2 / cell_area - 1e-9));
  if (min_cells <= 1) {
    return;
  }
  // 8-connected components; small ones are speckle.
  removeSpeckle(g, fp, min_cells);
}

VisibilityGrid computeVisibility(const GridGeometry& geometry,
                                 const std::vector<std::uint8_t>& obstacle_footprint,
                                 const Position2d& sensor_xy_m, const VisibilityOptions& options) {
  const GridGeometry& g = geometry;
  const std::vector<std::uint8_t>& fp = obstacle_footprint;
  const Position2d& sensor = sensor_xy_m;
  const VisibilityOptions& o = options;
  std::string why;
  if (!o.IsValid(&why)) {
    throw InvalidArgument(why);
  }
  if (fp.size() != g.cellCount()) {
    throw InvalidArgument("computeVisibility: footprint has " + std::to_string(fp.size()) +
                          " cells, geometry " + std::to_string(g.cellCount()));
  }
  const auto sensor_cell = g.cellOf(sensor);
  if (!sensor_cell) {
    throw InvalidArgument("computeVisibility: sensor position outside the grid");
  }
  VisibilityGrid out = VisibilityGrid::filled(g, CellState::kOccluded);
  for (std::size_t i = 0; i < fp.size(); ++i) {
    if (fp[i] != 0U) {
      out.cells[i] = CellState::kOccupied;
    }
  }
  const double res = g.resolution_m;
  const double su = (sensor.x() - g.origin_m.x()) / res;
  const double sv = (sensor.y() - g.origin_m.y()) / res;
  const int w = g.width;

  auto castTo = [&](int ti, int tj) {
    const double tu = ti + 0.5;
    const double tv = tj + 0.5;
    const double limit2 = (o.max_range_m / res) * (o.max_range_m / res);  // [cells^2]
    bool first = true;
    walkCells(su, sv, tu, tv, [&](int i, int j) {
      const std::size_t idx = static_cast<std::size_t>(j) * w + i;
      if (first) {  // the sensor's own cell never blocks (the ray starts inside it)
        first = false;
        if (fp[idx] == 0U) {
          out.cells[idx] = CellState::kVisible;
        }
        return true;
      }
      const double du = i + 0.5 - su;
      const double dv = j + 0.5 - sv;
      if (du * du + dv * dv > limit2 || fp[idx] != 0U) {
        return false;
      }
      out.cells[idx] = CellState::kVisible;
      return true;
    });
  };
  for (int i = 0; i < g.width; ++i) {
    castTo(i, 0);
    if (g.height > 1) {
      castTo(i, g.height - 1);
    }
  }
  for (int j = 1; j + 1 < g.height; ++j) {
    castTo(0, j);
    if (g.width > 1) {
      castTo(g.width - 1, j);
    }
  }
  return out;
}

namespace {

/// floor(v) clamped to [0, hi], with the clamp before the conversion to int: v may come from a
/// return far beyond the range (kept at any distance, 1e30 m included), whose index would
/// overflow an int. On the clamped, non-negative value truncation is floor, and skips the
/// rounding call (these run ~10^5 times per scan).
template <typename Real>
int clampedIndex(Real v, int hi) {
  return static_cast<int>(std::clamp(v, Real{0}, static_cast<Real>(hi)));
}

// Nearest-cell ground height (the evidence needs ~10^5 lookups per scan; the ground grid's 1 m
// cells are far finer than the target heights, so bilinear interpolation buys nothing here).
struct GroundLookup {
  const FloatGrid& grid;
  double fallback_z_m = 0.0;
  double inv_res = grid.geometry.resolution_m > 0.0 ? 1.0 / grid.geometry.resolution_m : 0.0;
  bool empty = grid.geometry.width <= 0 || grid.geometry.height <= 0 || grid.values.empty();
  double at(double x, double y) const {
    if (empty) {
      return fallback_z_m;
    }
    const GridGeometry& g = grid.geometry;
    // The nearest cell of the grid (BM_Raster 9.2 -> 8.7 ms against floor-then-clamp).
    const int i = clampedIndex((x - g.origin_m.x()) * inv_res, g.width - 1);
    const int j = clampedIndex((y - g.origin_m.y()) * inv_res, g.height - 1);
    return grid.values[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.width) +
                       static_cast<std::size_t>(i)];
  }
};

// The steps of evidenceRasters: beams into marks on a polar grid, marks into flags, flags back
// to the cells.

/// Throws InvalidArgument on invalid options or heights, or a sensor outside the grid.
/// @returns the sensor's cell.
CellIndex checkEvidenceInputs(const GridGeometry& g, const Position3d& sensor,
                              const std::vector<double>& heights_m, const VisibilityOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) {
    throw InvalidArgument(why);
  }
  const auto sensor_cell = g.cellOf(sensor.head<2>());
  if (!sensor_cell) {
    throw InvalidArgument("evidenceVisibility: sensor position outside the grid");
  }
  for (const double h : heights_m) {
    if (!(h > 0.0)) {
      throw InvalidArgument("evidenceVisibility: target heights must be > 0");
    }
  }
  if (heights_m.size() > 8) {
    throw InvalidArgument("evidenceVisibility: at most 8 target heights");
  }
  return *sensor_cell;
}

/// The polar grid around the sensor: n_az azimuth bins, n_r radial bins; plane = bins per
/// target height in the difference arrays (one radial bin more, for the end marks).
struct PolarGrid {
  double res = 0.0;
  double inv_res = 0.0;
  double max_r2 = 0.0;  ///< [m^2] squared max range
  int n_az = 0;
  int n_r = 0;
  double az_scale = 0.0;  ///< azimuth bins per radian
  std::size_t plane = 0;
};

/// Azimuth bins one cell wide at max range, radial bins one cell deep.
PolarGrid polarGrid(const GridGeometry& g, const VisibilityOptions& o) {
  PolarGrid p;
  p.res = g.resolution_m;
  p.inv_res = 1.0 / p.res;
  p.n_az = std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi * o.max_range_m / p.res)));
  p.n_r = static_cast<int>(std::ceil(o.max_range_m / p.res)) + 1;
  p.az_scale = p.n_az / (2.0 * std::numbers::pi);
  p.plane = static_cast<std::size_t>(p.n_az) * static_cast<std::size_t>(p.n_r + 1);
  p.max_r2 = o.max_range_m * o.max_range_m;
  return p;
}

/// The azimuth bin of the direction (dx, dy) [m] from the sensor (returns and cell centres alike).
/// Forced inline: the read-back calls it for each of the raster's cells.
[[gnu::always_inline]] inline int azimuthBin(const PolarGrid& polar, double dx, double dy) {
  const int a = static_cast<int>(
      (detail::fastAtan2(static_cast<float>(dy), static_cast<float>(dx)) + std::numbers::pi) *
      polar.az_scale);
  return std::clamp(a, 0, polar.n_az - 1);
}

/// Per return: its azimuth bin and the ground height under it (computed once, read by both
/// passes over the returns).
struct ReturnBins {
  std::vector<std::int32_t> az;
  std::vector<float> ground_z_m;
};

/// Fills rb for the returns, and first_obstacle_m: per azimuth bin, the horizontal distance [m] of
/// the nearest obstacle return (height above its ground in [height_min_m, height_max_m]) in the
/// bin or either neighbour (a beam's own bin may miss the object its neighbours hit); +inf if
/// none. With through_obstacle_shadow_m > 0 also through_slope (radius-major, like the marks): the
/// largest elevation slope (z - z_sensor) / t of an obstacle return of the bin at or before each
/// radial bin (-inf before the first).
void binReturns(const PolarGrid& polar, const PointCloud& returns, const Position3d& sensor,
                const GroundLookup& ground, const VisibilityOptions& o, ReturnBins& rb,
                std::vector<float>& first_obstacle_m, std::vector<float>& through_slope) {
  const int n_az = polar.n_az;
  const std::size_t n = returns.xyz.size();
  rb.az.resize(n);
  rb.ground_z_m.resize(n);
  constexpr float kNone = std::numeric_limits<float>::infinity();
  thread_local std::vector<float> own_bins;
  own_bins.assign(static_cast<std::size_t>(n_az), kNone);
  // Plain pointers in the loop: thread_local vectors are re-read through the TLS block on every
  // access otherwise.
  float* own = own_bins.data();
  const bool through = o.through_obstacle_shadow_m > 0.0;
  const int n_r = polar.n_r;
  if (through) {
    through_slope.assign(static_cast<std::size_t>(n_az) * static_cast<std::size_t>(n_r), -kNone);
  }
  float* slope_of = through_slope.data();
  std::int32_t* az_of = rb.az.data();
  float* ground_of = rb.ground_z_m.data();
  for (std::size_t i = 0; i < n; ++i) {
    const Point3f& p = returns.xyz[i];
    const double dx = p.x() - sensor.x();
    const double dy = p.y() - sensor.y();
    const int a = azimuthBin(polar, dx, dy);
    const double g_p = ground.at(p.x(), p.y());
    az_of[i] = a;
    ground_of[i] = static_cast<float>(g_p);
    const double h = p.z() - g_p;
    if (h >= o.height_min_m && h <= o.height_max_m) {
      const auto t = static_cast<float>(std::sqrt(dx * dx + dy * dy));
      float& f = own[a];
      f = std::min(f, t);
      if (through && t > 1e-3F) {
        const int b = clampedIndex(t * static_cast<float>(polar.inv_res), n_r - 1);
        float& e = slope_of[static_cast<std::size_t>(b) * static_cast<std::size_t>(n_az) +
                            static_cast<std::size_t>(a)];
        e = std::max(e, static_cast<float>((p.z() - sensor.z()) / t));
      }
    }
  }
  first_obstacle_m.resize(own_bins.size());
  for (int a = 0; a < n_az; ++a) {
    const int lo = a == 0 ? n_az - 1 : a - 1;
    const int hi = a == n_az - 1 ? 0 : a + 1;
    first_obstacle_m[static_cast<std::size_t>(a)] = std::min({own[lo], own[a], own[hi]});
  }
  if (!through) {
    return;
  }
  // Per azimuth bin: the steepest obstacle return up to each radial bin, so "did the beam pass
  // below an obstacle return before radius t" is one lookup, and where first, a binary search
  // along the radius. Radius-major, like the marks: the running maximum vectorises across the
  // azimuth bins. The beam's own bin only: the upper beams of one firing hit the roof its lower
  // beams pass under; a neighbouring bin holds other firings, and at every building corner some
  // of those pass beside the wall its own beams hit.
  const auto n_az_s = static_cast<std::size_t>(n_az);
  for (int b = 1; b < n_r; ++b) {
    float* e = &slope_of[static_cast<std::size_t>(b) * n_az_s];
    const float* prev = e - n_az_s;
    for (std::size_t a = 0; a < n_az_s; ++a) {
      e[a] = std::max(e[a], prev[a]);
    }
  }
}

/// The horizontal distance [m] at which a beam of azimuth bin az with elevation slope
/// `slope` (dz / dt) first passed below an obstacle return (the near edge of that return's
/// radial bin), looking no further than radial bin b_max; +inf if it did not.
double throughDistance(const PolarGrid& polar, const float* max_slope, int az, double slope,
                       int b_max) {
  if (b_max < 0) {
    return std::numeric_limits<double>::infinity();
  }
  const auto n_az = static_cast<std::size_t>(polar.n_az);
  const float* col = max_slope + static_cast<std::size_t>(az);
  b_max = std::min(b_max, polar.n_r - 1);
  const auto s = static_cast<float>(slope);
  if (!(col[static_cast<std::size_t>(b_max) * n_az] > s)) {
    return std::numeric_limits<double>::infinity();
  }
  // Non-decreasing along the radius: the first bin above s, by bisection.
  int lo = 0;  // col[hi * n_az] > s holds throughout
  int hi = b_max;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (col[static_cast<std::size_t>(mid) * n_az] > s) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return static_cast<double>(lo) * polar.res;
}

/// One beam in one plane of the difference arrays: marks the radial bins of azimuth az where the
/// beam (height above the ground h_s at the sensor, h_p at the return, r away) is below hb,
/// within [t_lo, t_hi].
/// Forced inline: ~10^5 beams per scan call it up to three times each, and a call per interval
/// cost 15 % of the raster.
[[gnu::always_inline]] inline void markBelow(const PolarGrid& polar, std::int32_t* m, int az,
                                             double r, double h_s, double h_p, double hb,
                                             double t_lo, double t_hi, double max_range_m) {
  // Height above the ground at horizontal distance t: h_s + (h_p - h_s) t / r (linear).
  if (h_s >= hb && h_p >= hb) {
    return;  // the beam never came below hb
  }
  double t0 = 0.0;
  double t1 = r;
  if (h_s >= hb) {
    t0 = r * (h_s - hb) / (h_s - h_p);
  } else if (h_p >= hb) {
    t1 = r * (hb - h_s) / (h_p - h_s);
  }
  t0 = std::max(t0, t_lo);
  t1 = std::min(t1, t_hi);
  if (t0 > max_range_m || t1 < t0) {
    return;  // below hb only beyond the range, or not within [t_lo, t_hi]
  }
  // Radial bin b covers [b, b + 1) cells and is read at cell centres: the first bin marked is
  // the first one wholly below hb (never a cell the beam passed above it).
  const int n_r = polar.n_r;
  const int b0 = std::clamp(static_cast<int>(std::ceil(t0 * polar.inv_res - 1e-9)), 0, n_r - 1);
  const int b1 = clampedIndex(t1 * polar.inv_res, n_r - 1);
  if (b1 < b0) {
    return;
  }
  // Radius-major layout (bin (b, a) at b * n_az + a): the read-back walks cells whose polar bins
  // are neighbours in memory.
  const auto n_az = static_cast<std::size_t>(polar.n_az);
  ++m[static_cast<std::size_t>(b0) * n_az + static_cast<std::size_t>(az)];
  --m[static_cast<std::size_t>(b1 + 1) * n_az + static_cast<std::size_t>(az)];
}

/// The lowest ground [m] along each azimuth bin's ray, from the sensor out to each radius. The
/// ground between a beam's ends is unknown where the beam passed over something (behind a parked
/// car it is inherited from the road in front, and a sidewalk or a gutter may lie in between):
/// the lowest ground the ray crosses is the estimate that claims the least. Sampled once per
/// ground cell along rays one ground cell apart at max range (the ground grid is coarser than the
/// raster), every `bins_per_ray` azimuth bins; a bin takes the lower of the two rays around it.
struct RayGroundMin {
  double inv_step = 0.0;
  int n_steps = 0;
  int bins_per_ray = 1;
  int n_rays = 0;
  std::vector<float> min_z_m;  ///< ray-major: ray c, step i at c * n_steps + i
  [[nodiscard]] float at(int az, double r) const {
    const int i = clampedIndex(r * inv_step, n_steps - 1);
    const int c0 = az / bins_per_ray;
    const int c1 = c0 + 1 == n_rays ? 0 : c0 + 1;
    const auto n = static_cast<std::size_t>(n_steps);
    return std::min(min_z_m[static_cast<std::size_t>(c0) * n + static_cast<std::size_t>(i)],
                    min_z_m[static_cast<std::size_t>(c1) * n + static_cast<std::size_t>(i)]);
  }
};

void rayGroundMin(const PolarGrid& polar, const Position3d& sensor, const GroundLookup& ground,
                  double max_range_m, RayGroundMin& out) {
  const double step = std::max(polar.res, ground.grid.geometry.resolution_m);
  out.inv_step = 1.0 / step;
  out.n_steps = static_cast<int>(std::ceil(max_range_m / step)) + 1;
  out.bins_per_ray = std::max(1, static_cast<int>(step / polar.res));
  out.n_rays = (polar.n_az + out.bins_per_ray - 1) / out.bins_per_ray;
  out.min_z_m.resize(static_cast<std::size_t>(out.n_rays) * static_cast<std::size_t>(out.n_steps));
  float* z = out.min_z_m.data();
  const auto under_sensor = static_cast<float>(ground.at(sensor.x(), sensor.y()));
  for (int c = 0; c < out.n_rays; ++c) {
    // The ray along the centre direction of azimuth bin c * bins_per_ray.
    const double theta = (c * out.bins_per_ray + 0.5) / polar.az_scale - std::numbers::pi;
    const double ux = step * std::cos(theta);
    const double uy = step * std::sin(theta);
    float run = under_sensor;
    for (int i = 0; i < out.n_steps; ++i, ++z) {
      run = std::min(run, static_cast<float>(ground.at(sensor.x() + i * ux, sensor.y() + i * uy)));
      *z = run;
    }
  }
}

/// Per return and target height: the return's cell is VISIBLE in out[k] if the beam ended below
/// the target's top, and the radial bins of its azimuth where the beam was below the target's
/// top (behind the first obstacle return: below the top minus behind_obstacle_margin_m) get a
/// +1 / -1 pair in marks (difference arrays along the radius).
void markBeams(const GridGeometry& g, const PolarGrid& polar, const PointCloud& returns,
               const Position3d& sensor, const std::vector<double>& heights_m,
               const VisibilityOptions& o, const ReturnBins& rb,
               const std::vector<float>& first_obstacle_m, const std::vector<float>& through_slope,
               const RayGroundMin& ray_ground, std::vector<std::int32_t>& marks,
               std::vector<VisibilityGrid>& out) {
  const std::size_t n_h = heights_m.size();
  const double max_r2 = polar.max_r2;
  const double margin = o.behind_obstacle_margin_m;
  const double shadow_m = o.through_obstacle_shadow_m;
  const std::int32_t* az_of = rb.az.data();
  const float* ground_of = rb.ground_z_m.data();
  const float* first_obstacle = first_obstacle_m.data();
  for (std::size_t i = 0; i < returns.xyz.size(); ++i) {
    const Point3f& p = returns.xyz[i];
    const double dx = p.x() - sensor.x();
    const double dy = p.y() - sensor.y();
    const double r2 = dx * dx + dy * dy;
    if (!(r2 > 1e-12)) {
      continue;
    }
    const double r = std::sqrt(r2);
    const double g_p = ground_of[i];
    // The ground between the sensor and the return is unknown where the beam passed over
    // something: take the lowest ground of the two ends and the ray between as the ground under
    // the whole beam (a lower ground makes the beam higher above it, so less is claimed seen; a
    // ramp up to the return, or a sidewalk behind a parked car, would otherwise let a beam over
    // the car count as low behind it).
    // (The ray's minimum starts from the ground under the sensor.)
    const double g_lo = std::min(g_p, static_cast<double>(ray_ground.at(az_of[i], r)));
    const double h_s = sensor.z() - g_lo;
    const double h_p = p.z() - g_lo;
    const double h_end = p.z() - g_p;  // the return above its own ground
    const int az = az_of[i];
    auto cell = g.cellOf(Position2d(p.x(), p.y()));
    if (cell && (g.cellCenter(*cell) - sensor.head<2>()).squaredNorm() > max_r2) {
      cell.reset();  // the range rule holds for cell centres
    }
    // An obstacle return at least two cells before the end: the beam went past (over, under or
    // through) an obstacle, not just onto its surface.
    const double t_obs = first_obstacle[az];
    const bool past_obstacle = margin > 0.0 && t_obs < r - 2.0 * polar.res;
    // Under or through an obstacle: no evidence for shadow_m past it (the end cell aside).
    const double t_through =
        shadow_m > 0.0 ? throughDistance(polar, through_slope.data(), az, (p.z() - sensor.z()) / r,
                                         clampedIndex(r * polar.inv_res, polar.n_r + 1) - 2)
                       : std::numeric_limits<double>::infinity();
    const double t_resume = t_through + shadow_m;
    for (std::size_t k = 0; k < n_h; ++k) {
      const double hh = heights_m[k];
      // The beam ended below the target's top in this cell (on the ground, or on something a
      // target there would stand in front of): the cell is seen.
      if (h_end < hh && cell) {
        out[k].cells[g.linearIndex(*cell)] = CellState::kVisible;
      }
      std::int32_t* m = &marks[k * polar.plane];
      if (past_obstacle) {
        markBelow(polar, m, az, r, h_s, h_p, hh, 0.0, t_obs, o.max_range_m);
        markBelow(polar, m, az, r, h_s, h_p, hh - margin, t_obs, std::min(r, t_through),
                  o.max_range_m);
        if (t_resume < r) {
          markBelow(polar, m, az, r, h_s, h_p, hh - margin, t_resume, r, o.max_range_m);
        }
      } else {
        markBelow(polar, m, az, r, h_s, h_p, hh, 0.0, std::min(r, t_through), o.max_range_m);
        if (t_resume < r) {
          markBelow(polar, m, az, r, h_s, h_p, hh, t_resume, r, o.max_range_m);
        }
      }
    }
  }
}

/// Prefix sums of marks along the radius, into one byte per polar bin with bit k for height k.
void polarFlags(const PolarGrid& polar, std::size_t n_h, const std::vector<std::int32_t>& marks,
                std::vector<std::uint8_t>& flags) {
  const int n_az = polar.n_az;
  const int n_r = polar.n_r;
  const std::size_t plane = polar.plane;
  thread_local std::vector<std::int32_t> sums;
  flags.assign(static_cast<std::size_t>(n_r) * static_cast<std::size_t>(n_az), 0);
  for (std::size_t k = 0; k < n_h; ++k) {
    sums.assign(static_cast<std::size_t>(n_az), 0);
    const std::int32_t* m = &marks[k * plane];
    const auto bit = static_cast<std::uint8_t>(1U << k);
    // Plain pointers and no branch: the loop vectorises (thread_local vectors are re-read
    // through the TLS block on every access otherwise).
    std::int32_t* sum = sums.data();
    for (int b = 0; b < n_r; ++b) {
      const std::int32_t* mrow = m + static_cast<std::size_t>(b) * n_az;
      std::uint8_t* frow = &flags[static_cast<std::size_t>(b) * n_az];
      for (int a = 0; a < n_az; ++a) {
        sum[a] += mrow[a];
        frow[a] = static_cast<std::uint8_t>(frow[a] | (sum[a] > 0 ? bit : 0U));
      }
    }
  }
}

/// Back to the cells: a cell is VISIBLE in out[k] if bit k is set in the polar bin of its
/// centre, or in both of that bin's azimuth neighbours.
void readBack(const GridGeometry& g, const PolarGrid& polar, const Position3d& sensor,
              const std::vector<std::uint8_t>& flags, std::vector<VisibilityGrid>& out) {
  const std::size_t n_h = out.size();
  const double res = polar.res;
  const double inv_res = polar.inv_res;
  const int n_az = polar.n_az;
  const int n_r = polar.n_r;
  const double max_r2 = polar.max_r2;
  const double su = sensor.x() - g.origin_m.x();
  const double sv = sensor.y() - g.origin_m.y();
  for (int y = 0; y < g.height; ++y) {
    const double cy = (y + 0.5) * res - sv;
    for (int x = 0; x < g.width; ++x) {
      const double cx = (x + 0.5) * res - su;
      const double d2 = cx * cx + cy * cy;
      if (d2 > max_r2) {
        continue;
      }
      const int b = std::min(static_cast<int>(std::sqrt(d2) * inv_res), n_r - 1);
      const int a = azimuthBin(polar, cx, cy);
      const int a_lo = a == 0 ? n_az - 1 : a - 1;
      const int a_hi = a == n_az - 1 ? 0 : a + 1;
      const std::size_t idx = g.linearIndex({x, y});
      const std::uint8_t* frow = &flags[static_cast<std::size_t>(b) * n_az];
      const auto seen = static_cast<std::uint8_t>(frow[a] | (frow[a_lo] & frow[a_hi]));
      if (seen == 0U) {
        continue;
      }
      for (std::size_t k = 0; k < n_h; ++k) {
        if ((seen & (1U << k)) != 0U) {
          out[k].cells[idx] = CellState::kVisible;
        }
      }
    }
  }
}

}  // namespace

std::vector<VisibilityGrid> evidenceRasters(const GridGeometry& g, const PointCloud& returns,
                                            const Position3d& sensor,
                                            const FloatGrid& ground_elevation,
                                            double fallback_ground_z_m,
                                            const std::vector<double>& heights_m,
                                            const VisibilityOptions& o) {
  const CellIndex sensor_cell = checkEvidenceInputs(g, sensor, heights_m, o);
  const std::size_t n_h = heights_m.size();
  // Polar grid: azimuth bins one cell wide at max range, radial bins one cell deep.
  const PolarGrid polar = polarGrid(g, o);
  // Difference arrays along the radius (thread_local: a fresh buffer per scan costs page faults).
  thread_local std::vector<std::int32_t> marks;
  marks.assign(polar.plane * n_h, 0);
  std::vector<VisibilityGrid> out;
  out.reserve(n_h);
  for (std::size_t k = 0; k < n_h; ++k) {
    out.push_back(VisibilityGrid::filled(g, CellState::kOccluded));
  }
  const GroundLookup ground{ground_elevation, fallback_ground_z_m};
  thread_local ReturnBins rb;
  thread_local std::vector<float> first_obstacle_m;
  thread_local std::vector<float> through_slope;
  binReturns(polar, returns, sensor, ground, o, rb, first_obstacle_m, through_slope);
  thread_local RayGroundMin ray_ground;
  rayGroundMin(polar, sensor, ground, o.max_range_m, ray_ground);
  markBeams(g, polar, returns, sensor, heights_m, o, rb, first_obstacle_m, through_slope,
            ray_ground, marks, out);
  thread_local std::vector<std::uint8_t> flags;
  polarFlags(polar, n_h, marks, flags);
  readBack(g, polar, sensor, flags, out);
  const std::size_t sensor_idx = g.linearIndex(sensor_cell);
  for (VisibilityGrid& v : out) {
    v.cells[sensor_idx] = CellState::kVisible;  // the ray origin; overlayFootprint may block it
  }
  return out;
}

void overlayFootprint(const std::vector<std::uint8_t>& obstacle_footprint,
                      std::vector<VisibilityGrid>& rasters) {
  const std::vector<std::uint8_t>& fp = obstacle_footprint;
  for (VisibilityGrid& v : rasters) {
    if (fp.size() != v.cells.size()) {
      throw InvalidArgument("overlayFootprint: footprint has " + std::to_string(fp.size()) +
                            " cells, raster " + std::to_string(v.cells.size()));
    }
    for (std::size_t i = 0; i < fp.size(); ++i) {
      if (fp[i] != 0U) {
        v.cells[i] = CellState::kOccupied;
      }
    }
  }
}

std::vector<VisibilityGrid> evidenceVisibility(
    const GridGeometry& geometry, const std::vector<std::uint8_t>& obstacle_footprint,
    const PointCloud& returns_map, const Position3d& sensor_map, const FloatGrid& ground_elevation,
    double fallback_ground_z_m, const std::vector<double>& target_heights_m,
    const VisibilityOptions& options) {
  const GridGeometry& g = geometry;
  const std::vector<std::uint8_t>& fp = obstacle_footprint;
  if (fp.size() != g.cellCount()) {
    throw InvalidArgument("evidenceVisibility: footprint has " + std::to_string(fp.size()) +
                          " cells, geometry " + std::to_string(g.cellCount()));
  }
  std::vector<VisibilityGrid> out = evidenceRasters(g, returns_map, sensor_map, ground_elevation,
                                                    fallback_ground_z_m, target_heights_m, options);
  overlayFootprint(fp, out);
  return out;
}

}  // namespace srq::mapping
