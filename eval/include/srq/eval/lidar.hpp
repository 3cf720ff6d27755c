#pragma once
// A simulated spinning lidar: rays cast against the world's prisms and the ground plane z = 0.

#include <vector>

#include "srq/eval/options.hpp"
#include "srq/eval/shapes.hpp"

namespace srq::eval {

/// One scan in the map frame.
struct LidarScan {
  std::vector<Position3d> points_m;  ///< [m] map-frame returns (ground and shapes)
  /// Index into the prism list of the shape each return hit; -1 for the ground.
  std::vector<int> hit_shape;
};

/// Casts channels x (360 / azimuth_step) rays from `origin_m` (beams evenly spread over
/// [min_elevation, max_elevation], azimuths k * step relative to yaw_rad) against every prism and
/// the ground; each ray returns its nearest hit within max_range_m (horizontal + vertical
/// Euclidean distance), or nothing.
LidarScan simulateLidar(const std::vector<ConvexPrism>& prisms, const Position3d& origin_m,
                        double yaw_rad, const LidarOptions& options);

}  // namespace srq::eval
