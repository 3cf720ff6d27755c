#include "srq/eval/ego_dynamics.hpp"

#include <algorithm>

namespace srq::eval {

EgoKinematics stepEgo(const EgoKinematics& x, double a_cmd_mps2, double jerk_mps3,
                      double max_decel_mps2, double max_accel_mps2, double dt_s) {
  EgoKinematics out = x;
  if (x.v_mps <= 0.0 && a_cmd_mps2 <= 0.0) {
    out.v_mps = 0.0;
    out.a_mps2 = 0.0;
    return out;
  }
  // From standstill the brake is released at once (no negative acceleration left to unwind).
  const double a_prev = x.v_mps <= 0.0 ? std::max(0.0, x.a_mps2) : x.a_mps2;
  const double da = std::clamp(a_cmd_mps2 - a_prev, -jerk_mps3 * dt_s, jerk_mps3 * dt_s);
  const double a = std::clamp(a_prev + da, -max_decel_mps2, max_accel_mps2);
  out.a_mps2 = a;
  const double v1 = x.v_mps + a * dt_s;
  if (v1 < 0.0) {
    // Stops inside the step.
    out.s_m = x.s_m + x.v_mps * x.v_mps / (2.0 * -a);
    out.v_mps = 0.0;
  } else {
    out.s_m = x.s_m + x.v_mps * dt_s + 0.5 * a * dt_s * dt_s;
    out.v_mps = v1;
  }
  return out;
}

}  // namespace srq::eval
