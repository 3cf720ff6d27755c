#include "srq/base/grid.hpp"

#include <algorithm>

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

}  // namespace srq
