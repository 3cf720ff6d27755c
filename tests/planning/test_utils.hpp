#pragma once
// Shared scenes for the planning tests: route risk profiles and profile checks.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"

namespace srq::planning::test {

/// Route risk sampled every step_m over [0, length_m): a triangular bump of height peak centred
/// at center_m with half-width half_width_m (zero elsewhere).
struct RiskSamples {
  std::vector<double> s_m;
  std::vector<double> risk;
};

inline RiskSamples triangularRisk(double center_m, double half_width_m, double peak,
                                  double length_m = 200.0, double step_m = 0.5) {
  RiskSamples r;
  for (int i = 0; i * step_m < length_m; ++i) {
    const double s = i * step_m;
    const double d = std::abs(s - center_m);
    r.s_m.push_back(s);
    r.risk.push_back(d < half_width_m ? peak * (1.0 - d / half_width_m) : 0.0);
  }
  return r;
}

/// Speed limit options for the hand-made scenes: thresholds on the scale of triangularRisk()
/// at its 0.5 m step (r_c = sum r ds: c_th_min = 0.5, c_th_max = 50), everything else default.
inline SpeedLimitOptions sceneLimitOptions() {
  SpeedLimitOptions o;
  o.vehicle.c_th_min = 0.5;
  o.vehicle.c_th_max = 50.0;
  // The scenes' hand-computed limits use this law whatever the shipped calibration is.
  o.vehicle.v_occ_max_mps = 8.33;
  o.vehicle.v_occ_min_mps = 2.78;
  return o;
}

/// Every knot finite, the jerk and acceleration bounds held (to tol), v >= 0.
inline void expectFiniteWithinBounds(const SpeedProfile& p, const PlannerOptions& o,
                                     double tol = 1e-6) {
  const std::size_t n = p.t_s.size();
  ASSERT_EQ(p.s_m.size(), n);
  ASSERT_EQ(p.v_mps.size(), n);
  ASSERT_EQ(p.a_mps2.size(), n);
  ASSERT_EQ(p.j_mps3.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_TRUE(std::isfinite(p.s_m[k]) && std::isfinite(p.v_mps[k]) &&
                std::isfinite(p.a_mps2[k]) && std::isfinite(p.j_mps3[k]))
        << "knot " << k;
    EXPECT_GE(p.v_mps[k], -tol) << "knot " << k;
    if (k > 0) {
      EXPECT_GE(p.a_mps2[k], o.a_min_mps2 - tol) << "knot " << k;
      EXPECT_LE(p.a_mps2[k], o.a_max_mps2 + tol) << "knot " << k;
    }
    EXPECT_GE(p.j_mps3[k], o.j_min_mps3 - tol) << "knot " << k;
    EXPECT_LE(p.j_mps3[k], o.j_max_mps3 + tol) << "knot " << k;
  }
}

/// The knots follow piecewise-constant jerk exactly: a, v, s integrated from the previous knot.
inline void expectExactKinematics(const SpeedProfile& p, double dt, double tol = 1e-9) {
  for (std::size_t k = 0; k + 1 < p.t_s.size(); ++k) {
    const double j = p.j_mps3[k];
    const double a = p.a_mps2[k];
    const double v = p.v_mps[k];
    const double s = p.s_m[k];
    EXPECT_NEAR(p.a_mps2[k + 1], a + j * dt, tol) << "knot " << k;
    EXPECT_NEAR(p.v_mps[k + 1], v + a * dt + j * dt * dt / 2, tol) << "knot " << k;
    EXPECT_NEAR(p.s_m[k + 1], s + v * dt + a * dt * dt / 2 + j * dt * dt * dt / 6, tol)
        << "knot " << k;
  }
}

}  // namespace srq::planning::test
