// Tests for planning/include/srq/planning/speed_limits.hpp (paper IV-E "Speed Limit").
#include "srq/planning/speed_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "planning/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/lane_map.hpp"
#include "srq/risk/route.hpp"

namespace srq::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(OcclusionSpeedLimit, PaperLinearLaw) {
  OcclusionLaw o;
  o.c_th_min = 1.0;
  o.c_th_max = 100.0;
  o.v_occ_max_mps = 8.0;
  o.v_occ_min_mps = 2.0;
  EXPECT_EQ(occlusionSpeedLimit(0.5, o), kInf);  // below c_th_min: no limit
  EXPECT_DOUBLE_EQ(occlusionSpeedLimit(1.0, o), 8.0);
  EXPECT_DOUBLE_EQ(occlusionSpeedLimit(50.5, o), 5.0);  // midway
  EXPECT_DOUBLE_EQ(occlusionSpeedLimit(100.0, o), 2.0);
  EXPECT_DOUBLE_EQ(occlusionSpeedLimit(1e6, o), 2.0);  // above c_th_max: v_occ_min
}

//  risk   .  .  1  2  1  .  .  .  .  .  .  .  3  1  .
//  s [m]        5 5.5 6                     10 10.5
//  gap 6 -> 10 = 4 m > 2 m: two clusters.
TEST(ClusterRisk, HandComputedClusters) {
  std::vector<double> s;
  std::vector<double> r;
  for (int i = 0; i <= 40; ++i) {
    s.push_back(0.5 * i);
    r.push_back(0.0);
  }
  r[10] = 1.0;  // s = 5
  r[11] = 2.0;  // s = 5.5
  r[12] = 1.0;  // s = 6
  r[20] = 3.0;  // s = 10
  r[21] = 1.0;  // s = 10.5
  SpeedLimitOptions o;
  o.vehicle.c_th_min = 0.5;
  o.vehicle.c_th_max = 3.5;
  o.vehicle.v_occ_max_mps = 9.0;
  o.vehicle.v_occ_min_mps = 3.0;
  const auto clusters = clusterRisk(s, r, o);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].risk_class, RiskClass::kVehicle);
  EXPECT_DOUBLE_EQ(clusters[0].s_begin_m, 5.0);
  EXPECT_DOUBLE_EQ(clusters[0].s_end_m, 6.0);
  EXPECT_DOUBLE_EQ(clusters[0].total_risk, 4.0 * 0.5);  // r_c = sum r ds, ds = 0.5 m
  EXPECT_DOUBLE_EQ(clusters[0].weighted_s_m, (5.0 * 1 + 5.5 * 2 + 6.0 * 1) / 4.0);
  EXPECT_EQ(clusters[0].num_points, 3u);
  EXPECT_DOUBLE_EQ(clusters[1].weighted_s_m, (10.0 * 3 + 10.5 * 1) / 4.0);
  // r_c = 2: 9 + (3 - 9) / (3.5 - 0.5) * (2 - 0.5) = 6 m/s.
  EXPECT_DOUBLE_EQ(clusters[0].v_limit_mps, 6.0);
  // Lead rule: in force from min(s_begin, p_c - (1 s * v_c + 2 m)) to s_end.
  EXPECT_DOUBLE_EQ(clusters[0].apply_begin_m, 5.5 - (6.0 + 2.0));
  EXPECT_DOUBLE_EQ(clusters[0].apply_end_m, 6.0);
}

// r_c = sum r_k ds_k does not depend on the sampling: the same density r = 2 on [5, 7] m sampled
// every 0.5 m and every 0.25 m gives r_c = 2 x 2 m = 4 either way (the plain sum of the points,
// 10 and 18, would not).
TEST(ClusterRisk, ClusterRiskIsTheIntegralOfTheDensity) {
  SpeedLimitOptions o;
  o.vehicle.c_th_min = 1.0;
  o.vehicle.c_th_max = 7.0;
  for (const double step : {0.5, 0.25}) {
    std::vector<double> s;
    std::vector<double> r;
    for (int i = 0; i * step <= 20.0; ++i) {
      s.push_back(i * step);
      // samples strictly inside (5, 7): 2 m / step points, each standing for step metres
      r.push_back(s.back() > 5.0 + 1e-9 && s.back() < 7.0 + 1e-9 ? 2.0 : 0.0);
    }
    const auto c = clusterRisk(s, r, o);
    ASSERT_EQ(c.size(), 1u) << step;
    EXPECT_NEAR(c[0].total_risk, 4.0, 1e-12) << step;
  }
  EXPECT_EQ(sampleLengths({0.0, 0.5, 1.5, 2.0}, 9.0), (std::vector<double>{0.5, 0.75, 0.75, 0.5}));
  EXPECT_EQ(sampleLengths({3.0}, 9.0), (std::vector<double>{9.0}));
}

// Vehicle and pedestrian risk are clustered apart with their own laws and never added; the
// combined limit is the minimum.
//   vehicle:    r = 4 on s 10..11   (r_c = 4 x 0.5 x 3 = 6)
//   pedestrian: r = 4 on s 10.5..11 (r_c = 4 x 0.5 x 2 = 4)
TEST(ComputeSpeedLimits, VehicleAndPedestrianHaveTheirOwnLaws) {
  std::vector<double> s;
  std::vector<double> veh;
  std::vector<double> ped;
  for (int i = 0; i <= 80; ++i) {
    s.push_back(0.5 * i);
    veh.push_back(s.back() >= 10.0 && s.back() <= 11.0 ? 4.0 : 0.0);
    ped.push_back(s.back() >= 10.5 && s.back() <= 11.0 ? 4.0 : 0.0);
  }
  SpeedLimitOptions o;
  o.vehicle = {2.0, 10.0, 8.0, 4.0};    // r_c 6: 8 - 4 / 8 x 4 = 6 m/s
  o.pedestrian = {1.0, 5.0, 6.0, 2.0};  // r_c 4: 6 - 4 / 4 x 3 = 3 m/s
  const auto p = computeSpeedLimits(s, veh, ped, std::nullopt, nullptr, o);
  ASSERT_EQ(p.clusters.size(), 2u);
  EXPECT_EQ(p.clusters[0].risk_class, RiskClass::kVehicle);
  EXPECT_DOUBLE_EQ(p.clusters[0].total_risk, 6.0);
  EXPECT_DOUBLE_EQ(p.clusters[0].v_limit_mps, 6.0);
  EXPECT_EQ(p.clusters[1].risk_class, RiskClass::kPedestrian);
  EXPECT_DOUBLE_EQ(p.clusters[1].total_risk, 4.0);
  EXPECT_DOUBLE_EQ(p.clusters[1].v_limit_mps, 3.0);
  EXPECT_DOUBLE_EQ(p.vLimitAt(10.75), 3.0);  // both hold: the minimum
  // Summed (r_c 10) under the vehicle law it would have been 4 m/s; as the pedestrian 2 m/s.
  EXPECT_THROW(computeSpeedLimits(s, veh, {1.0}, std::nullopt, nullptr, o), InvalidArgument);
}

// Placement at p_c (the paper): from the lead-in before p_c to p_c, not to the cluster's end.
//   r = 1 on s 10..20 (p_c = 15, r_c = 0.5 x 21 = 10.5 -> v_c)
TEST(ClusterRisk, PlacementAtPcEndsAtPc) {
  std::vector<double> s;
  std::vector<double> r;
  for (int i = 0; i <= 80; ++i) {
    s.push_back(0.5 * i);
    r.push_back(s.back() >= 10.0 && s.back() <= 20.0 ? 1.0 : 0.0);
  }
  SpeedLimitOptions o;
  o.vehicle = {0.5, 20.5, 9.0, 1.0};  // r_c 10.5: 9 - 8 / 20 x 10 = 5 m/s
  const auto over = clusterRisk(s, r, o);
  o.placement = LimitPlacement::kAtPc;
  const auto at = clusterRisk(s, r, o);
  ASSERT_EQ(over.size(), 1u);
  ASSERT_EQ(at.size(), 1u);
  EXPECT_DOUBLE_EQ(at[0].weighted_s_m, 15.0);
  EXPECT_DOUBLE_EQ(at[0].v_limit_mps, 5.0);
  // Lead 1 s x 5 m/s + 2 m = 7 m before p_c.
  EXPECT_DOUBLE_EQ(over[0].apply_begin_m, 8.0);  // min(s_begin 10, 15 - 7)
  EXPECT_DOUBLE_EQ(over[0].apply_end_m, 20.0);
  EXPECT_DOUBLE_EQ(at[0].apply_begin_m, 8.0);
  EXPECT_DOUBLE_EQ(at[0].apply_end_m, 15.0);
  EXPECT_EQ(toString(LimitPlacement::kAtPc), std::string("p_c"));
  EXPECT_EQ(parseLimitPlacement("cluster"), LimitPlacement::kCluster);
  EXPECT_FALSE(parseLimitPlacement("end").has_value());
}

TEST(ClusterRisk, GapEqualToThresholdStaysOneCluster) {
  SpeedLimitOptions o = test::sceneLimitOptions();
  o.cluster_gap_m = 2.0;
  const auto one = clusterRisk({0.0, 2.0}, {1.0, 1.0}, o);
  EXPECT_EQ(one.size(), 1u);
  const auto two = clusterRisk({0.0, 2.5}, {1.0, 1.0}, o);
  EXPECT_EQ(two.size(), 2u);
}

TEST(ClusterRisk, LowRiskClusterHasNoLimit) {
  SpeedLimitOptions o;
  o.vehicle.c_th_min = 10.0;
  const auto c = clusterRisk({1.0, 1.5}, {2.0, 3.0}, o);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FALSE(c[0].hasLimit());
  const auto p = computeSpeedLimits({1.0, 1.5}, {2.0, 3.0}, std::nullopt, nullptr, o);
  EXPECT_DOUBLE_EQ(p.vLimitAt(1.2), o.default_road_limit_mps);
}

TEST(ClusterRisk, RejectsBadInput) {
  SpeedLimitOptions o;
  EXPECT_THROW(clusterRisk({0.0, 1.0}, {1.0}, o), InvalidArgument);
  EXPECT_THROW(clusterRisk({0.0, 1.0}, {1.0, -1.0}, o), InvalidArgument);
  EXPECT_THROW(clusterRisk({1.0, 0.0}, {1.0, 1.0}, o), InvalidArgument);
  EXPECT_THROW(clusterRisk({0.0, std::nan("")}, {1.0, 1.0}, o), InvalidArgument);
  o.vehicle.c_th_max = o.vehicle.c_th_min;
  EXPECT_THROW(clusterRisk({0.0}, {1.0}, o), InvalidArgument);
}

TEST(SpeedLimitOptions, IsValidNamesTheField) {
  SpeedLimitOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.vehicle.v_occ_min_mps = 10.0;
  o.vehicle.v_occ_max_mps = 5.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("v_occ_max_mps"), std::string::npos);
}

TEST(StopPointLimit, ComfortableBrakingCurve) {
  // stop at 50 m, margin 2 m, 2 m/s^2: sqrt(2 * 2 * (48 - s)).
  EXPECT_DOUBLE_EQ(stopPointLimit(40.0, 50.0, 2.0, 2.0), std::sqrt(32.0));
  EXPECT_DOUBLE_EQ(stopPointLimit(48.0, 50.0, 2.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(stopPointLimit(60.0, 50.0, 2.0, 2.0), 0.0);
}

//  road 13.89 ........[apply 37.4 ... cluster 40.5 .. 49.5]........ stop 80 (margin 2)
TEST(ComputeSpeedLimits, CombinesClusterStopAndRoad) {
  const SpeedLimitOptions o = test::sceneLimitOptions();
  const auto risk = test::triangularRisk(45.0, 5.0, 5.0);  // r_c = 0.5 m x 50 = 25
  const auto p = computeSpeedLimits(risk.s_m, risk.risk, 80.0, nullptr, o);
  ASSERT_EQ(p.clusters.size(), 1u);
  const RiskCluster& c = p.clusters[0];
  EXPECT_NEAR(c.total_risk, 25.0, 1e-9);
  EXPECT_NEAR(c.weighted_s_m, 45.0, 1e-9);
  const double v_c = o.vehicle.v_occ_max_mps + (o.vehicle.v_occ_min_mps - o.vehicle.v_occ_max_mps) /
                                                   (o.vehicle.c_th_max - o.vehicle.c_th_min) *
                                                   (25.0 - o.vehicle.c_th_min);
  EXPECT_NEAR(c.v_limit_mps, v_c, 1e-9);
  EXPECT_NEAR(c.apply_begin_m, 45.0 - (v_c + 2.0), 1e-9);
  EXPECT_DOUBLE_EQ(p.vLimitAt(10.0), o.default_road_limit_mps);
  EXPECT_NEAR(p.vLimitAt(c.apply_begin_m + 0.01), v_c, 1e-12);
  EXPECT_NEAR(p.vLimitAt(47.0), v_c, 1e-12);
  // Just before the cluster's range the stop point's braking curve is the tighter one.
  EXPECT_DOUBLE_EQ(p.vLimitAt(c.apply_begin_m - 0.01),
                   std::sqrt(2.0 * 2.0 * (78.0 - (c.apply_begin_m - 0.01))));
  EXPECT_DOUBLE_EQ(p.vLimitAt(70.0), std::min(o.default_road_limit_mps, std::sqrt(2 * 2.0 * 8.0)));
  EXPECT_DOUBLE_EQ(p.vLimitAt(78.0), 0.0);
  EXPECT_DOUBLE_EQ(p.vLimitAt(100.0), 0.0);
  EXPECT_NEAR(p.minOver(20.0, 38.0), v_c, 1e-12);  // reaches into the cluster's range
  // Sampled output: uniform step, covers the stop point plus the extension.
  ASSERT_GE(p.s_m.size(), 2u);
  EXPECT_DOUBLE_EQ(p.s_m[1] - p.s_m[0], o.sample_step_m);
  EXPECT_GE(p.s_m.back(), 80.0 + o.extend_beyond_m - 1e-9);
  for (std::size_t i = 0; i < p.s_m.size(); ++i) {
    EXPECT_DOUBLE_EQ(p.v_limit_mps[i], p.vLimitAt(p.s_m[i]));
  }
}

//  lane 1: straight (0,0) -> (50,0), 10 m/s; lane 2: quarter circle, R = 20 m, turning left,
//  15 m/s. Curvature limit on the arc: sqrt(2 / (1 / 20)) = sqrt(40) = 6.32 m/s.
TEST(ComputeSpeedLimits, RouteCurvatureAndLaneLimits) {
  Lane straight;
  straight.id = 1;
  straight.centerline = Polyline({{0.0, 0.0}, {25.0, 0.0}, {50.0, 0.0}});
  straight.speed_limit_mps = 10.0;
  straight.successors = {2};
  Lane arc;
  arc.id = 2;
  std::vector<Position2d> pts;
  for (int i = 0; i <= 18; ++i) {
    const double th = M_PI / 2.0 * i / 18.0;
    pts.emplace_back(50.0 + 20.0 * std::sin(th), 20.0 - 20.0 * std::cos(th));
  }
  arc.centerline = Polyline(pts);
  arc.speed_limit_mps = 15.0;
  const LaneMap map({straight, arc});
  const Route route = Route::build(map, {1, 2});
  SpeedLimitOptions o;
  const auto p = computeSpeedLimits({}, {}, std::nullopt, &route, o);
  EXPECT_NEAR(p.s_m.back(), route.length_m(), 1e-9);
  EXPECT_DOUBLE_EQ(p.vLimitAt(10.0), 10.0);
  EXPECT_NEAR(p.vLimitAt(50.0 + 15.0), std::sqrt(40.0), 1e-6);
}

}  // namespace
}  // namespace srq::planning
