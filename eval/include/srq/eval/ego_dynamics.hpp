#pragma once
// Longitudinal ego dynamics along the route: a point mass with bounded acceleration and jerk.

#include "srq/eval/options.hpp"

namespace srq::eval {

struct EgoKinematics {
  double s_m = 0.0;     ///< [m] route s of the box centre
  double v_mps = 0.0;   ///< [m/s] speed (>= 0; the ego never reverses)
  double a_mps2 = 0.0;  ///< [m/s^2] acceleration during the last step

  bool operator==(const EgoKinematics&) const = default;
};

/// One step of dt: the acceleration moves toward a_cmd by at most jerk_mps3 * dt, is clamped to
/// [-max_decel, max_accel], and is held over the step (exact constant-acceleration integration).
/// A speed that would turn negative stops at 0 within the step (s advances by v^2 / (2|a|)); a
/// stopped ego with a_cmd <= 0 stays stopped with a = 0.
EgoKinematics stepEgo(const EgoKinematics& x, double a_cmd_mps2, double jerk_mps3,
                      double max_decel_mps2, double max_accel_mps2, double dt_s);

}  // namespace srq::eval
