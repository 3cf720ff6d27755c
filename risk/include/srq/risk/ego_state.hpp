#pragma once
// The ego vehicle's state as the risk stage sees it.

#include "srq/base/types.hpp"

namespace srq::risk {

/// Ego state in the map frame. The position is projected onto the route to get the ego's route s.
struct EgoState {
  Position2d position_m{0.0, 0.0};  ///< [m] map-frame reference point (vehicle centre)
  double yaw_rad = 0.0;             ///< [rad] heading, 0 = +x, CCW positive
  double speed_mps = 0.0;           ///< [m/s] longitudinal speed (>= 0)
  double accel_mps2 = 0.0;          ///< [m/s^2] longitudinal acceleration (informative)
  /// [m] footprint length (typical sedan), centred on position_m: the phantom pedestrian zone
  /// starts at the front (route s of the ego + length / 2), and heatmaps draw the box.
  double length_m = 4.6;
  double width_m = 1.9;  ///< [m] footprint width (drawing only)
};

}  // namespace srq::risk
