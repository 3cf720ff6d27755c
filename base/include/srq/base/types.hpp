#pragma once
// Eigen types named once for all of srq. Map frame: metric x/y, z up.

#include <Eigen/Core>
#include <cstdint>

namespace srq {

/// A 2D position in the map frame [m].
using Position2d = Eigen::Vector2d;
/// A 2D displacement or direction in the map frame [m] (or unitless when normalised).
using Vector2d = Eigen::Vector2d;
/// A 3D position [m].
using Position3d = Eigen::Vector3d;
/// A raster cell index (x = column, y = row); row 0 is the smallest y.
using CellIndex = Eigen::Array2i;

/// Lane identifiers as used by Lanelet2, Argoverse 2 and srq's YAML (all integers).
using LaneId = std::int64_t;

/// A point in a Frenet frame: arc length along a path and signed lateral offset (d > 0 left).
struct FrenetPoint {
  double s_m = 0.0;  ///< [m] arc length along the path
  double d_m = 0.0;  ///< [m] lateral offset, positive to the left of the direction of travel
};

}  // namespace srq
