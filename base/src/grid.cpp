#include "srq/base/grid.hpp"

#include <algorithm>
#include <cstddef>

namespace srq {

GridGeometry GridGeometry::centeredOn(const Position2d& center, double size_x_m, double size_y_m,
                                      double resolution_m) {
  GridGeometry g;
  g.resolution_m = resolution_m;
  g.width = static_cast<int>(std::ceil(size_x_m / resolution_m));
  g.height = static_cast<int>(std::ceil(size_y_m / resolution_m));
  g.origin_m = center - 0.5 * resolution_m * Position2d(g.width, g.height);
  return g;
}

VisibilityGrid VisibilityGrid::filled(const GridGeometry& geometry, CellState fill) {
  return VisibilityGrid{geometry, std::vector<CellState>(geometry.cellCount(), fill)};
}

std::size_t VisibilityGrid::count(CellState s) const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), s));
}

FloatGrid FloatGrid::zeros(const GridGeometry& geometry) {
  return FloatGrid{geometry, std::vector<float>(geometry.cellCount(), 0.0F)};
}

GridGeometry CellWindow::geometryIn(const GridGeometry& g) const {
  GridGeometry w;
  w.resolution_m = g.resolution_m;
  w.width = width();
  w.height = height();
  w.origin_m = g.origin_m + g.resolution_m * Position2d(lo.x(), lo.y());
  return w;
}

FloatGrid cropGrid(const FloatGrid& grid, CellWindow window) {
  const GridGeometry& g = grid.geometry;
  window.lo = window.lo.max(CellIndex(0, 0));
  window.hi = window.hi.min(CellIndex(g.width - 1, g.height - 1));
  FloatGrid out{window.geometryIn(g), {}};
  if (window.empty()) {
    return out;
  }
  out.values.reserve(out.geometry.cellCount());
  for (int y = window.lo.y(); y <= window.hi.y(); ++y) {
    const auto row =
        grid.values.begin() + static_cast<std::ptrdiff_t>(g.linearIndex({window.lo.x(), y}));
    out.values.insert(out.values.end(), row, row + window.width());
  }
  return out;
}

}  // namespace srq
