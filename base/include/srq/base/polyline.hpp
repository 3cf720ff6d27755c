#pragma once
// A 2D polyline with arc length: the centerline of a lane or the path of a route.

#include <vector>

#include "srq/base/types.hpp"

namespace srq {

/// An open polyline in the map frame, parametrised by arc length s in [0, length_m()].
/// Consecutive duplicate points are removed on construction.
class Polyline {
 public:
  Polyline() = default;
  /// @throws InvalidArgument if fewer than 2 distinct points remain or a coordinate is not finite.
  explicit Polyline(std::vector<Position2d> points);

  const std::vector<Position2d>& points() const { return points_; }
  /// Cumulative arc length at each vertex [m]; front() == 0, back() == length_m().
  const std::vector<double>& vertexArcLengths() const { return s_; }
  double length_m() const { return s_.empty() ? 0.0 : s_.back(); }
  bool empty() const { return points_.empty(); }

  /// Point at arc length s [m]; s is clamped to [0, length_m()].
  Position2d pointAt(double s_m) const;
  /// Heading of the segment containing s [rad], atan2 convention (0 = +x, CCW positive).
  double headingAt(double s_m) const;
  /// Unit tangent at s.
  Vector2d tangentAt(double s_m) const;
  /// Signed curvature at s [1/m], > 0 turning left. Vertex curvature is the Menger curvature of
  /// the vertex and its neighbours (exact for points on a circle), linearly interpolated between
  /// vertices; the end vertices take their neighbour's value.
  double curvatureAt(double s_m) const;

  /// Frenet projection of p: s of the closest point and signed lateral distance (d > 0 left).
  /// Points beyond the ends project onto the extension of the first/last segment, so s may be
  /// negative or exceed length_m().
  FrenetPoint project(const Position2d& p) const;
  /// Euclidean distance from p to the polyline (segments only, no extension) [m].
  double distanceTo(const Position2d& p) const;

  /// Resampled copy with vertices every step_m along s, always keeping both end points.
  /// @throws InvalidArgument if step_m <= 0 or not finite.
  Polyline resampled(double step_m) const;
  /// Sub-polyline between s0 and s1 (clamped, s0 < s1).
  Polyline slice(double s0_m, double s1_m) const;
  /// The polyline reversed (direction of travel flipped).
  Polyline reversed() const;

 private:
  /// Index i of the segment [i, i+1] containing s (clamped).
  std::size_t segmentIndex(double s_m) const;

  std::vector<Position2d> points_;
  std::vector<double> s_;
  std::vector<double> vertex_curvature_;
};

}  // namespace srq
