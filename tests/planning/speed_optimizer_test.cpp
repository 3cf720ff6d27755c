// Tests for planning/include/srq/planning/speed_optimizer.hpp: the Ceres PJSO with speed limits
// as hard constraints (paper IV-E "Planning").
#include "srq/planning/speed_optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planning/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::planning {
namespace {

SpeedLimitProfile openRoad() {
  return computeSpeedLimits({}, {}, std::nullopt, nullptr, SpeedLimitOptions{});
}

void expectUsableOk(const SpeedProfile& p) {
  EXPECT_EQ(p.summary.status, PlanStatus::kOk) << p.summary.termination;
  EXPECT_TRUE(p.summary.usable);
  EXPECT_GE(p.summary.outer_iterations, 1);
  EXPECT_GE(p.summary.iterations, 1);
  EXPECT_FALSE(p.summary.termination.empty());
  EXPECT_TRUE(std::isfinite(p.summary.final_cost));
}

//  v0 = 5 m/s, v_ref = 12 m/s, open road (13.89 m/s), no risk.
// Measured states (recorded poses, DDS ego states) become a start inside the planner's bounds
// (defaults a in [-4.5, 2]): v floored at 0, a clamped, a non-finite a taken as 0; s untouched.
TEST(StartFromMeasured, FloorsSpeedAndClampsAcceleration) {
  const PlannerOptions o;
  const PlannerState a = startFromMeasured(12.5, 3.0, 1.0, o);
  EXPECT_EQ(a.s_m, 12.5);
  EXPECT_EQ(a.v_mps, 3.0);
  EXPECT_EQ(a.a_mps2, 1.0);
  const PlannerState b = startFromMeasured(-1.0, -0.2, 7.0, o);
  EXPECT_EQ(b.s_m, -1.0);
  EXPECT_EQ(b.v_mps, 0.0);
  EXPECT_EQ(b.a_mps2, 2.0);
  EXPECT_EQ(startFromMeasured(0.0, 1.0, -9.0, o).a_mps2, -4.5);
  EXPECT_EQ(startFromMeasured(0.0, 1.0, std::nan(""), o).a_mps2, 0.0);
}

TEST(PlanSpeedProfile, NoRiskAcceleratesSmoothlyAndNeverBrakes) {
  PlannerOptions o;
  const auto p = planSpeedProfile(openRoad(), PlannerState{0.0, 5.0, 0.0}, 12.0, o);
  expectUsableOk(p);
  ASSERT_EQ(p.t_s.size(), 81u);
  EXPECT_DOUBLE_EQ(p.t_s[1], 0.1);
  test::expectFiniteWithinBounds(p, o);
  test::expectExactKinematics(p, o.dt_s);
  for (std::size_t k = 1; k < p.t_s.size(); ++k) {
    EXPECT_GE(p.a_mps2[k], -1e-3) << "brakes at knot " << k;
    EXPECT_GE(p.v_mps[k], p.v_mps[k - 1] - 1e-6) << "knot " << k;
    EXPECT_LE(p.v_mps[k], 12.0 + 1e-2) << "overshoots v_ref at knot " << k;
  }
  EXPECT_GT(p.v_mps.back(), 11.0);  // nearly at v_ref after 8 s
  EXPECT_LE(p.summary.max_limit_violation_mps, 0.0);
  EXPECT_LE(p.summary.max_kinematic_residual, o.kinematic_tolerance);
}

TEST(PlanSpeedProfile, CruisingAtReferenceStaysThere) {
  PlannerOptions o;
  const auto p = planSpeedProfile(openRoad(), PlannerState{0.0, 12.0, 0.0}, 12.0, o);
  expectUsableOk(p);
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_NEAR(p.v_mps[k], 12.0, 1e-6);
    EXPECT_NEAR(p.s_m[k], 12.0 * p.t_s[k], 1e-6);
  }
}

//  v0 = 12 m/s ---------------> [apply .. cluster 40.5 - 49.5, p_c = 45, v_c = 5.58 m/s] ---->
TEST(PlanSpeedProfile, RiskClusterAheadSlowsBeforeWeightedPosition) {
  const SpeedLimitOptions lo = test::sceneLimitOptions();
  const auto risk = test::triangularRisk(45.0, 5.0, 5.0);
  const auto limits = computeSpeedLimits(risk.s_m, risk.risk, std::nullopt, nullptr, lo);
  ASSERT_EQ(limits.clusters.size(), 1u);
  const RiskCluster& c = limits.clusters[0];
  PlannerOptions o;
  const auto p = planSpeedProfile(limits, PlannerState{0.0, 12.0, 0.0}, 12.0, o);
  expectUsableOk(p);
  test::expectFiniteWithinBounds(p, o);
  test::expectExactKinematics(p, o.dt_s);
  EXPECT_LE(p.summary.max_limit_violation_mps, 0.05);
  int inside = 0;
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_LE(p.v_mps[k], limits.vLimitAt(p.s_m[k]) + 0.05) << "knot " << k;
    if (p.s_m[k] >= c.s_begin_m && p.s_m[k] <= c.s_end_m) {
      ++inside;
      EXPECT_LE(p.v_mps[k], c.v_limit_mps + 0.05) << "knot " << k << " inside the cluster";
    }
  }
  EXPECT_GE(inside, 5) << "the plan should reach into the cluster within the horizon";
  // Slows before p_c, not at it: already at the cluster limit well before p_c, and braking
  // starts before the limit's range begins.
  std::size_t first_slow = 0;
  while (first_slow < p.t_s.size() && p.v_mps[first_slow] > c.v_limit_mps + 0.05) {
    ++first_slow;
  }
  ASSERT_LT(first_slow, p.t_s.size());
  EXPECT_LT(p.s_m[first_slow], c.weighted_s_m - 5.0);
  EXPECT_LE(p.s_m[first_slow], c.apply_begin_m + 1e-6);
  std::size_t first_brake = 0;
  while (first_brake < p.t_s.size() && p.a_mps2[first_brake] > -0.1) {
    ++first_brake;
  }
  ASSERT_LT(first_brake, p.t_s.size());
  EXPECT_LT(p.s_m[first_brake], c.apply_begin_m - 10.0);
}

//  v0 = 8 m/s ---------------------------------------> | stop point 40 m (standoff 2 m)
TEST(PlanSpeedProfile, StaticStopPointStopsBeforeIt) {
  const SpeedLimitOptions lo;
  const auto limits = computeSpeedLimits({}, {}, 40.0, nullptr, lo);
  PlannerOptions o;
  o.horizon_s = 12.0;  // long enough to come to rest
  const auto p = planSpeedProfile(limits, PlannerState{0.0, 8.0, 0.0}, 12.0, o);
  expectUsableOk(p);
  test::expectFiniteWithinBounds(p, o);
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_LE(p.s_m[k], 40.0 - lo.stop_margin_m + 1e-3) << "knot " << k;
    EXPECT_LE(p.v_mps[k],
              stopPointLimit(p.s_m[k], 40.0, lo.stop_decel_mps2, lo.stop_margin_m) + 1e-6)
        << "knot " << k;
  }
  EXPECT_LT(p.v_mps.back(), 0.05);
  EXPECT_GT(p.s_m.back(), 30.0);  // and it does get close, it does not stop early
}

//  v0 = 14 m/s, stop point 15 m ahead: even full braking cannot stop in time.
TEST(PlanSpeedProfile, InfeasibleStartBrakesAtTheBound) {
  const auto limits = computeSpeedLimits({}, {}, 15.0, nullptr, SpeedLimitOptions{});
  PlannerOptions o;
  const auto p = planSpeedProfile(limits, PlannerState{0.0, 14.0, 0.0}, 12.0, o);
  EXPECT_EQ(p.summary.status, PlanStatus::kInfeasibleStart);
  EXPECT_STREQ(toString(p.summary.status), "infeasible_start");
  EXPECT_TRUE(p.summary.usable);
  EXPECT_GT(p.summary.max_limit_violation_mps, o.limit_tolerance_mps);
  test::expectFiniteWithinBounds(p, o, 1e-9);
  const double a_lowest = *std::min_element(p.a_mps2.begin(), p.a_mps2.end());
  EXPECT_NEAR(a_lowest, o.a_min_mps2, 1e-9);     // at the deceleration bound
  EXPECT_NEAR(p.j_mps3[0], o.j_min_mps3, 1e-9);  // braking in at the jerk bound
  for (std::size_t k = 1; k < p.t_s.size(); ++k) {
    EXPECT_LE(p.v_mps[k], p.v_mps[k - 1] + 1e-12);
  }
  EXPECT_DOUBLE_EQ(p.v_mps.back(), 0.0);
}

//  v0 = 8 m/s, a cluster 4-20 m ahead far above c_th_max (v_occ_min 2.78 m/s, held from its
//  first point on): full braking cannot get down to it in time. The plan brakes at the bounds until
//  it meets the limit and then holds it (the braking profile alone would stop in the road),
//  and reports the start as infeasible with the violation it could not avoid.
TEST(PlanSpeedProfile, TooFastForAClusterRightAheadBrakesToItsLimitNotToAStop) {
  const SpeedLimitOptions lo = test::sceneLimitOptions();
  const auto risk = test::triangularRisk(12.0, 8.0, 100.0);  // far above c_th_max: v_occ_min
  const auto limits = computeSpeedLimits(risk.s_m, risk.risk, std::nullopt, nullptr, lo);
  ASSERT_EQ(limits.clusters.size(), 1U);
  const double v_c = limits.clusters[0].v_limit_mps;
  ASSERT_NEAR(v_c, 2.78, 1e-9);
  const PlannerOptions o;
  const PlannerState start{0.0, 8.0, 0.0};
  const auto p = planSpeedProfile(limits, start, 13.0, o);
  EXPECT_EQ(p.summary.status, PlanStatus::kInfeasibleStart) << p.summary.termination;
  EXPECT_TRUE(p.summary.usable);
  EXPECT_GT(p.summary.max_limit_violation_mps, o.limit_tolerance_mps);
  test::expectFiniteWithinBounds(p, o, 1e-6);
  const auto braking = brakingProfile(limits, start, o);
  EXPECT_DOUBLE_EQ(braking.v_mps.back(), 0.0);  // what the plan used to be
  // It never stops. Full braking meets v_c in its easing-off phase, and the jerk bound (2 m/s^3
  // from -3.8 m/s^2 back to 0) takes the plan below v_c on the way: measured minimum 1.43 m/s.
  EXPECT_GT(*std::min_element(p.v_mps.begin(), p.v_mps.end()), 0.5 * v_c);
  // Full braking meets v_c at s_meet; one knot (8 m/s * 0.1 s) on, the limit holds again.
  double s_meet = 0.0;
  for (std::size_t k = 1; k < braking.v_mps.size(); ++k) {
    if (braking.v_mps[k] <= v_c) {
      s_meet = braking.s_m[k];
      break;
    }
  }
  ASSERT_GT(s_meet, limits.clusters[0].apply_begin_m);
  int held = 0;
  for (std::size_t k = 0; k < p.v_mps.size(); ++k) {
    if (p.s_m[k] >= s_meet + start.v_mps * o.dt_s && p.s_m[k] <= limits.clusters[0].apply_end_m) {
      EXPECT_LE(p.v_mps[k], v_c + o.limit_tolerance_mps) << "knot " << k;
      ++held;
    }
  }
  EXPECT_GT(held, 0);
  // Braking starts at once: the first interval's jerk is at its bound.
  EXPECT_NEAR(p.j_mps3[0], o.j_min_mps3, 0.05);
}

//  lane 1 straight 50 m, lane 2 quarter circle R = 20 m: v <= sqrt(2 / 0.05) on the arc.
TEST(PlanSpeedProfile, CurvatureLimitHolds) {
  Lane straight;
  straight.id = 1;
  straight.centerline = Polyline({{0.0, 0.0}, {50.0, 0.0}});
  straight.successors = {2};
  Lane arc;
  arc.id = 2;
  std::vector<Position2d> pts;
  for (int i = 0; i <= 30; ++i) {
    const double th = M_PI / 2.0 * i / 30.0;
    pts.emplace_back(50.0 + 20.0 * std::sin(th), 20.0 - 20.0 * std::cos(th));
  }
  arc.centerline = Polyline(pts);
  const LaneMap map({straight, arc});
  const Route route = Route::build(map, {1, 2});
  const auto limits = computeSpeedLimits({}, {}, std::nullopt, &route, SpeedLimitOptions{});
  PlannerOptions o;
  const auto p = planSpeedProfile(limits, PlannerState{0.0, 12.0, 0.0}, 13.0, o);
  expectUsableOk(p);
  int on_arc = 0;
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    if (p.s_m[k] > 52.0 && p.s_m[k] < route.length_m() - 2.0) {
      ++on_arc;
      EXPECT_LE(p.v_mps[k], std::sqrt(40.0) + 0.05) << "knot " << k;
    }
  }
  EXPECT_GT(on_arc, 3);
}

//  v0 = 0.34 m/s, a0 = -1.94 m/s^2: v reaches 0 before a can return to 0 at j_max = 2 m/s^3
//  (0.34 < 1.94^2 / 4): the plan eases off at j_max to standstill.
TEST(PlanSpeedProfile, StoppingStartEasesOffToStandstill) {
  PlannerOptions o;
  const auto p = planSpeedProfile(openRoad(), PlannerState{0.0, 0.34, -1.94}, 5.0, o);
  EXPECT_EQ(p.summary.status, PlanStatus::kOk) << p.summary.termination;
  EXPECT_NEAR(p.a_mps2[1], -1.94 + 2.0 * 0.1, 1e-9);
  for (std::size_t k = 0; k < p.t_s.size(); ++k) {
    EXPECT_GE(p.v_mps[k], 0.0);
  }
  EXPECT_DOUBLE_EQ(p.v_mps.back(), 0.0);
}

//  Accelerating from 4.6 m/s towards 10.4 m/s into a short cluster (limit 7.09 m/s on
//  [38.6, 48.5] m): the plan rides the braking envelope down to the limit (found by a random
//  search over scenes, where the active set used to cycle).
TEST(PlanSpeedProfile, ShortClusterWhileAccelerating) {
  const auto risk = test::triangularRisk(47.7, 1.1, 10.6);
  const auto limits =
      computeSpeedLimits(risk.s_m, risk.risk, std::nullopt, nullptr, test::sceneLimitOptions());
  PlannerOptions o;
  const auto p = planSpeedProfile(limits, PlannerState{0.0, 4.63, -0.82}, 10.42, o);
  expectUsableOk(p);
  EXPECT_LE(p.summary.max_limit_violation_mps, 0.05);
  test::expectFiniteWithinBounds(p, o);
  EXPECT_GT(p.s_m.back(), 40.0);  // it does not stop
}

TEST(PlanSpeedProfile, RejectsInvalidInput) {
  const auto limits = openRoad();
  PlannerOptions o;
  EXPECT_THROW(planSpeedProfile(limits, PlannerState{0.0, -1.0, 0.0}, 10.0, o), InvalidArgument);
  EXPECT_THROW(planSpeedProfile(limits, PlannerState{0.0, std::nan(""), 0.0}, 10.0, o),
               InvalidArgument);
  EXPECT_THROW(planSpeedProfile(limits, PlannerState{0.0, 1.0, 0.0}, -2.0, o), InvalidArgument);
  o.j_max_mps3 = -1.0;
  EXPECT_THROW(planSpeedProfile(limits, PlannerState{0.0, 1.0, 0.0}, 10.0, o), InvalidArgument);
}

TEST(PlannerOptions, IsValidAndKnotCount) {
  PlannerOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.numIntervals(), 80);
  o.dt_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("dt_s"), std::string::npos);
}

//  hand-made limit: road 13.89, a cluster limit of 5 m/s in force on [30, 40] m.
//  From 10 m/s: constant deceleration (100 - 25) / (2 * 30) = 1.25 m/s^2 for 4 s, reaching
//  30 m exactly, then 5 m/s.
TEST(ConstantDecelerationProfile, HandComputed) {
  SpeedLimitProfile limits;
  for (int i = 0; i <= 400; ++i) {
    limits.s_m.push_back(0.5 * i);
    limits.base_limit_mps.push_back(13.89);
  }
  RiskCluster c;
  c.s_begin_m = c.apply_begin_m = 30.0;
  c.s_end_m = c.apply_end_m = 40.0;
  c.weighted_s_m = 35.0;
  c.v_limit_mps = 5.0;
  limits.clusters.push_back(c);
  for (double s : limits.s_m) {
    limits.v_limit_mps.push_back(limits.vLimitAt(s));
  }
  const auto p =
      constantDecelerationProfile(limits, PlannerState{0.0, 10.0, 0.0}, 12.0, PlannerOptions{});
  EXPECT_NEAR(p.v_mps[20], 10.0 - 1.25 * 2.0, 1e-9);
  EXPECT_NEAR(p.a_mps2[20], -1.25, 1e-12);
  EXPECT_NEAR(p.s_m[40], 30.0, 1e-9);
  EXPECT_NEAR(p.v_mps[60], 5.0, 1e-9);
  EXPECT_NEAR(p.s_m[80], 30.0 + 5.0 * 4.0, 1e-9);
  EXPECT_LE(p.summary.max_limit_violation_mps, 1e-9);
}

}  // namespace
}  // namespace srq::planning
