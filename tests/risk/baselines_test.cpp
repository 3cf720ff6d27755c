// The two baselines: particles (Yu et al. 2019) and set-based (Koschi & Althoff 2020).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "risk/test_utils.hpp"
#include "srq/risk/particles.hpp"
#include "srq/risk/set_based.hpp"
#include "srq/risk/srq.hpp"

namespace srq::risk {
namespace {

TEST(Particles, ApproachTheSrqShapeForASinglePvs) {
  test::Scene sc = test::singlePvsScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult srq = assessRisk(scene, RiskMethod::kSrq);
  const RiskResult par = assessParticles(scene);
  ASSERT_EQ(srq.dynamic_pvs.size(), 1U);
  ASSERT_EQ(par.dynamic_pvs.size(), 1U);
  EXPECT_NEAR(par.dynamic_pvs[0].s_start_m, srq.dynamic_pvs[0].s_start_m, 0.05);
  EXPECT_NEAR(par.dynamic_pvs[0].s_end_m, srq.dynamic_pvs[0].s_end_m, 0.05);
  EXPECT_EQ(par.dynamic_pvs[0].particle_count, sc.options.particle_count);
  EXPECT_TRUE(par.nodes.empty());
  const auto& a = srq.route_profile.vehicle_risk;
  const auto& b = par.route_profile.vehicle_risk;
  ASSERT_EQ(a.size(), b.size());
  const double peak = *std::max_element(a.begin(), a.end());
  ASSERT_GT(peak, 0.0);
  // Monte Carlo (4e4 particles) plus half-bin discretisation of g_hat: within 3 % of the peak.
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(b[k], a[k], 0.03 * peak) << "s=" << srq.route_profile.s_m[k];
  }
  // And the particle g_hat along the PVS frame agrees with g within 3 % of its peak.
  const DynamicPvs& p = par.dynamic_pvs[0];
  const double g_peak = srqG(p.s_end_m, p.s_start_m, p.s_end_m, 12.5, 3.0);
  for (std::size_t i = 0; i < p.particle_g.size(); ++i) {
    const double s = p.s_start_m + (static_cast<double>(i) + 0.5) * p.particle_bin_m;
    EXPECT_NEAR(p.particle_g[i], srqG(s, p.s_start_m, p.s_end_m, 12.5, 3.0), 0.03 * g_peak)
        << "s=" << s;
  }
}

TEST(Particles, DeterministicForASeed) {
  test::Scene sc = test::singlePvsScene();
  sc.options.particle_count = 2000;
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult a = assessParticles(scene);
  const RiskResult b = assessParticles(scene);
  EXPECT_EQ(a.route_profile.risk, b.route_profile.risk);
  test::Scene sc2 = sc;
  sc2.options.particle_seed = 99;
  const RiskScene scene2(sc2.map, sc2.route, sc2.grid, sc2.ego, sc2.options);
  EXPECT_NE(assessParticles(scene2).route_profile.risk, a.route_profile.risk);
}

TEST(Particles, SpreadOverEveryOccludedLaneStretch) {
  // T-junction: lane 2 (26.5 m hidden) and lane 4 (20 m hidden) share N_k by length.
  test::Scene sc = test::tJunctionScene();
  sc.options.pedestrians_enabled = false;
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult r = assessParticles(scene);
  ASSERT_EQ(r.dynamic_pvs.size(), 2U);
  const double total_len = r.dynamic_pvs[0].length_m() + r.dynamic_pvs[1].length_m();
  EXPECT_NEAR(total_len, 46.5, 0.05);
  int total = 0;
  for (const auto& p : r.dynamic_pvs) {
    total += p.particle_count;
    EXPECT_NEAR(p.particle_count, 40000.0 * p.length_m() / total_len, 0.51);
  }
  EXPECT_NEAR(total, 40000, 2);
}

TEST(Particles, NoRiskForASideLaneFlowingAway) {
  test::Scene sc = test::sideLaneAwayScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult r = assessParticles(scene);
  EXPECT_TRUE(r.dynamic_pvs.empty());
  for (double v : r.route_profile.risk) {
    EXPECT_EQ(v, 0.0);
  }
}

// T-junction (diagram in test_utils.hpp): every hidden point of lanes 2 and 4 within
// v_max T = 37.5 m (lane-graph distance) of the conflict at y = 1.75 can reach the route.
TEST(SetBased, MarksEveryReachableOccludedPointWithOne) {
  test::Scene sc = test::tJunctionScene();
  sc.options.pedestrians_enabled = false;
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult r = assessSetBased(scene);
  ASSERT_FALSE(r.dynamic_pvs.empty());
  const FloatGrid map = paintRiskMap(r, sc.map, sc.route, sc.grid.geometry, sc.options);
  int reachable = 0;
  int unreachable = 0;
  for (double y = 4.0; y <= 49.5; y += 0.5) {
    const Position2d p(20.01, y + 0.01);
    ASSERT_EQ(sc.grid.stateAt(p), CellState::kOccluded);
    const double dist_to_conflict = y - 1.75;
    const float v = map.at(*sc.grid.geometry.cellOf(p));
    if (dist_to_conflict <= 37.5 - 0.3) {
      EXPECT_EQ(v, 1.0F) << "y=" << y;
      ++reachable;
    } else if (dist_to_conflict >= 37.5 + 0.3) {
      EXPECT_EQ(v, 0.0F) << "y=" << y;
      ++unreachable;
    }
  }
  EXPECT_GT(reachable, 60);
  EXPECT_GT(unreachable, 15);
  // The route is marked 1 where the reachable set covers it (lane 3 up to x = 20 + 37.5 - 1.75
  // - 1.75), and every value is 0 or 1.
  for (std::size_t k = 0; k < r.route_profile.size(); ++k) {
    const double v = r.route_profile.risk[k];
    EXPECT_TRUE(v == 0.0 || v == 1.0);
    const double x = r.route_profile.s_m[k] - 10.0;
    if (x >= 20.5 && x <= 53.5) {
      EXPECT_EQ(v, 1.0) << "x=" << x;
    }
    if (x < 17.0 || x > 58.5) {
      EXPECT_EQ(v, 0.0) << "x=" << x;
    }
  }
  // Koschi's static edges: no static node here.
  EXPECT_FALSE(r.static_pvs.has_value());
}

TEST(SetBased, PedestrianLinesCountFully) {
  test::Scene sc = test::streetParkingScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult r = assessSetBased(scene);
  ASSERT_TRUE(r.ppz.set_based);
  ASSERT_FALSE(r.ppz.lines.empty());
  for (const PedestrianLine& line : r.ppz.lines) {
    const auto k = static_cast<std::size_t>(std::lround(line.route_s_m / 0.5));
    EXPECT_EQ(r.route_profile.pedestrian_risk[k], 1.0);
  }
}

TEST(SetBased, NoRiskForASideLaneFlowingAway) {
  test::Scene sc = test::sideLaneAwayScene();
  sc.options.pedestrians_enabled = false;
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult r = assessSetBased(scene);
  EXPECT_TRUE(r.dynamic_pvs.empty());
  for (double v : r.route_profile.risk) {
    EXPECT_EQ(v, 0.0);
  }
}

}  // namespace
}  // namespace srq::risk
