#pragma once
// Private to risk/src: g(s) of srq.hpp without the argument checks, for the inner loops of
// painting and profiles (the PVS there are valid by construction). Same formula as srqG.

#include <algorithm>

namespace srq::risk::detail {

inline double srqGUnchecked(double s_m, double s_start_m, double s_end_m, double v_max_mps,
                            double t_pred_s) {
  const double x_lo = std::max(s_start_m, s_m - v_max_mps * t_pred_s);
  const double x_hi = std::min(s_end_m, s_m);
  if (!(x_hi > x_lo) || !(t_pred_s > 0.0)) {
    return 0.0;
  }
  const double u0 = s_m - x_hi;
  const double u1 = s_m - x_lo;
  return std::max(0.0, v_max_mps * (u1 - u0) - (u1 * u1 - u0 * u0) / (2.0 * t_pred_s));
}

}  // namespace srq::risk::detail
