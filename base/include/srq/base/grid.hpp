#pragma once
// Raster geometry and the visibility raster as risk/ sees it. The mapping module
// produces VisibilityGrid values; risk/ only reads them, so it never needs PCL or OctoMap.

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "srq/base/types.hpp"

namespace srq {

/// Geometry of a 2D raster in the map frame: row-major, x fastest, row 0 at the smallest y
/// (as nav_msgs/OccupancyGrid). Cell (i, j) covers [origin + (i, j) * res, origin + (i+1, j+1) *
/// res).
struct GridGeometry {
  Position2d origin_m{0.0, 0.0};  ///< [m] map-frame position of cell (0,0)'s lower-left corner
  double resolution_m = 0.2;      ///< [m/cell]
  int width = 0;                  ///< [cells] along x
  int height = 0;                 ///< [cells] along y

  std::size_t cellCount() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  bool contains(const CellIndex& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.x() < width && c.y() < height;
  }
  /// Cell containing p (floor), whether or not it is inside the grid.
  CellIndex cellOfUnchecked(const Position2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_m.x()) / resolution_m)),
            static_cast<int>(std::floor((p.y() - origin_m.y()) / resolution_m))};
  }
  /// Cell containing p, or nullopt outside the grid.
  std::optional<CellIndex> cellOf(const Position2d& p) const {
    // Tested before the conversion to int: a point far off the grid (a return kilometres away, a
    // NaN) must not overflow it.
    const double fx = std::floor((p.x() - origin_m.x()) / resolution_m);
    const double fy = std::floor((p.y() - origin_m.y()) / resolution_m);
    if (!(fx >= 0.0 && fy >= 0.0 && fx < width && fy < height)) {
      return std::nullopt;
    }
    return CellIndex(static_cast<int>(fx), static_cast<int>(fy));
  }
  Position2d cellCenter(const CellIndex& c) const {
    return origin_m + resolution_m * Position2d(c.x() + 0.5, c.y() + 0.5);
  }
  std::size_t linearIndex(const CellIndex& c) const {
    return static_cast<std::size_t>(c.y()) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(c.x());
  }
  /// A centred grid of size_m x size_m around center at resolution_m.
  static GridGeometry centeredOn(const Position2d& center, double size_x_m, double size_y_m,
                                 double resolution_m);
};

/// Visibility of a cell. Unknown is not free: cells never observed are kOccluded.
enum class CellState : std::uint8_t {
  kOccluded = 0,  ///< shadowed or never observed
  kVisible = 1,   ///< in line of sight from the current sensor origin, within range
  kOccupied = 2,  ///< obstacle footprint
};

/// The three-state visibility raster.
struct VisibilityGrid {
  GridGeometry geometry;
  std::vector<CellState> cells;  ///< geometry.cellCount() entries, row-major

  /// A grid of the given geometry with every cell set to `fill`.
  static VisibilityGrid filled(const GridGeometry& geometry, CellState fill);

  CellState at(const CellIndex& c) const { return cells[geometry.linearIndex(c)]; }
  CellState& at(const CellIndex& c) { return cells[geometry.linearIndex(c)]; }
  /// State at a map-frame position; outside the grid counts as kOccluded (never observed).
  CellState stateAt(const Position2d& p) const {
    const auto c = geometry.cellOf(p);
    return c ? at(*c) : CellState::kOccluded;
  }
  std::size_t count(CellState s) const;
};

/// A float raster with a grid's geometry (risk maps and other scalar layers).
struct FloatGrid {
  GridGeometry geometry;
  std::vector<float> values;  ///< geometry.cellCount() entries, row-major

  static FloatGrid zeros(const GridGeometry& geometry);
  float at(const CellIndex& c) const { return values[geometry.linearIndex(c)]; }
  float& at(const CellIndex& c) { return values[geometry.linearIndex(c)]; }
};

/// An inclusive rectangle of cells [lo, hi] of a raster: the part of it a consumer reads.
struct CellWindow {
  CellIndex lo{0, 0};
  CellIndex hi{-1, -1};  ///< inclusive; hi < lo in x or y: the empty window

  bool empty() const { return hi.x() < lo.x() || hi.y() < lo.y(); }
  int width() const { return empty() ? 0 : hi.x() - lo.x() + 1; }
  int height() const { return empty() ? 0 : hi.y() - lo.y() + 1; }
  /// The window of `g` as a grid of its own: the same resolution, origin at cell lo's corner,
  /// so cell (i, j) of the window is cell lo + (i, j) of `g`.
  GridGeometry geometryIn(const GridGeometry& g) const;
};

/// The cells of `grid` inside `window` (clipped to the grid), row-major on
/// window.geometryIn(grid.geometry) of the clipped window; empty values for an empty window.
FloatGrid cropGrid(const FloatGrid& grid, CellWindow window);

}  // namespace srq
