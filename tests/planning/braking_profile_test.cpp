// Tests for brakingProfile() (planning/include/srq/planning/speed_optimizer.hpp): the best
// braking profile at the jerk and deceleration bounds, checked against the closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "planning/test_utils.hpp"
#include "srq/planning/speed_optimizer.hpp"

namespace srq::planning {
namespace {

SpeedLimitProfile openRoad() {
  return computeSpeedLimits({}, {}, std::nullopt, nullptr, SpeedLimitOptions{});
}

//  v0 = 10 m/s, a0 = 0; j_min = -4, a_min = -4.5, j_max = 2:
//   A: jerk -4 for 1.125 s (a 0 -> -4.5), B: hold -4.5, C: jerk +2 for 2.25 s (a -> 0, v -> 0).
//   C starts when v = a_min^2 / (2 j_max) = 5.0625 m/s.
TEST(BrakingProfile, MatchesClosedFormStop) {
  PlannerOptions o;
  o.horizon_s = 6.0;
  const auto p = brakingProfile(openRoad(), PlannerState{0.0, 10.0, 0.0}, o);
  const double tA = 4.5 / 4.0;
  const double vA = 10.0 - 0.5 * 4.0 * tA * tA;
  const double sA = 10.0 * tA - 4.0 * tA * tA * tA / 6.0;
  const double vC = 4.5 * 4.5 / (2.0 * 2.0);
  const double tB = (vA - vC) / 4.5;
  const double sB = vA * tB - 0.5 * 4.5 * tB * tB;
  const double tC = 4.5 / 2.0;
  const double sC = vC * tC - 0.5 * 4.5 * tC * tC + 2.0 * tC * tC * tC / 6.0;
  const double t_stop = tA + tB + tC;
  const double s_stop = sA + sB + sC;
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    const double t = p.t_s[k];
    if (t >= t_stop) {
      EXPECT_NEAR(p.v_mps[k], 0.0, 1e-9);
      EXPECT_NEAR(p.s_m[k], s_stop, 1e-6);
      EXPECT_NEAR(p.a_mps2[k], 0.0, 1e-9);
    } else if (t <= tA) {
      EXPECT_NEAR(p.a_mps2[k], -4.0 * t, 1e-9);
      EXPECT_NEAR(p.v_mps[k], 10.0 - 2.0 * t * t, 1e-9);
    } else if (t > tA && t <= tA + tB) {
      EXPECT_NEAR(p.a_mps2[k], -4.5, 1e-9);
    }
  }
  EXPECT_EQ(p.summary.status, PlanStatus::kOk);  // no limit is violated on an open road
  test::expectFiniteWithinBounds(p, o, 1e-9);
}

TEST(BrakingProfile, StartBelowDecelerationBoundEasesOff) {
  PlannerOptions o;
  const auto p = brakingProfile(openRoad(), PlannerState{0.0, 8.0, -6.0}, o);
  // a rises at j_max from -6 to -4.5 (0.75 s), then holds; never below -6, v never negative.
  EXPECT_NEAR(p.a_mps2[5], -6.0 + 2.0 * 0.5, 1e-9);
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_GE(p.v_mps[k], 0.0);
    EXPECT_GE(p.a_mps2[k], -6.0 - 1e-12);
  }
  EXPECT_DOUBLE_EQ(p.v_mps.back(), 0.0);
}

TEST(BrakingProfile, StandingStillStaysStill) {
  PlannerOptions o;
  const auto p = brakingProfile(openRoad(), PlannerState{3.0, 0.0, 0.0}, o);
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_DOUBLE_EQ(p.s_m[k], 3.0);
    EXPECT_DOUBLE_EQ(p.v_mps[k], 0.0);
  }
}

}  // namespace
}  // namespace srq::planning
