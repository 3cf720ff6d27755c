#pragma once
// Shapes of the simulated world: oriented boxes (vehicles, pedestrians) and convex prisms
// (buildings, parked cars), with the overlap and ray tests the simulator needs.

#include <optional>
#include <vector>

#include "srq/base/types.hpp"

namespace srq::eval {

/// A rectangle in the map frame with a height: vehicles, pedestrians, parked cars.
struct OrientedBox {
  Position2d center_m{0.0, 0.0};  ///< [m] map-frame centre of the footprint
  double yaw_rad = 0.0;           ///< [rad] heading of the length axis
  double length_m = 4.5;          ///< [m] extent along the heading
  double width_m = 1.8;           ///< [m] extent across the heading
  double height_m = 1.5;          ///< [m] top above ground (bottom is the ground, z = 0)

  /// Footprint corners, counter-clockwise, starting at front-left... (rear-right first).
  std::vector<Position2d> corners() const;
};

/// A vertical prism over a convex polygon, from the ground to height_m.
struct ConvexPrism {
  std::vector<Position2d> polygon_m;  ///< [m] convex footprint, counter-clockwise
  double height_m = 10.0;             ///< [m] top above ground
};

/// The prism of a box.
ConvexPrism toPrism(const OrientedBox& box);

/// True when the polygon (>= 3 points) is convex and counter-clockwise (collinear runs allowed).
bool isConvexCcw(const std::vector<Position2d>& polygon);
/// The polygon in counter-clockwise order (reversed when given clockwise).
std::vector<Position2d> toCcw(std::vector<Position2d> polygon);

/// Separating-axis test of two convex polygons; touching counts as overlap.
bool convexOverlap(const std::vector<Position2d>& a, const std::vector<Position2d>& b);
/// Overlap of two boxes' footprints (separating-axis theorem).
bool boxesOverlap(const OrientedBox& a, const OrientedBox& b);
/// Point in convex CCW polygon (boundary included).
bool pointInConvex(const Position2d& p, const std::vector<Position2d>& polygon);

/// Parameter interval [t_in, t_out] of the line p + t d inside a convex CCW polygon
/// (Cyrus-Beck clipping), or nullopt when the line misses it. t is unbounded here; callers clip.
struct ParamInterval {
  double t_in = 0.0;
  double t_out = 0.0;
};
std::optional<ParamInterval> clipLineConvex(const Position2d& p, const Vector2d& d,
                                            const std::vector<Position2d>& polygon);

/// True when the open segment a -> b crosses the interior of the convex polygon. Touching the
/// boundary at one point does not block.
bool segmentBlocked(const Position2d& a, const Position2d& b,
                    const std::vector<Position2d>& polygon);

/// First hit t > t_min of the 3D ray o + t d with the prism (sides and top), or nullopt.
/// d need not be unit length; t is in units of |d|.
std::optional<double> rayPrism(const Position3d& o, const Position3d& d, const ConvexPrism& prism,
                               double t_min = 1e-9);
/// Hit of the ray with the ground plane z = 0 (t > 0), or nullopt when it never descends.
std::optional<double> rayGround(const Position3d& o, const Position3d& d);

}  // namespace srq::eval
