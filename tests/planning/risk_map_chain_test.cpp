#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/planning/risk_grid_limits.hpp"

namespace srq::planning {
namespace {

// One straight lane (0, 0) -> (20, 0) at 13.89 m/s: route samples at s = 0, 0.5, ..., 20 (41).
// The map covers x in [0, 10), y in [-2, 2) at 1 m: samples k = 0..19 (x < 10) lie inside it,
// k = 20..40 beyond its edge. Vehicle risk 50 m^2/s in the cells x = 2..5 (s in [2, 6)).
struct Scene {
  LaneMap lanes{
      std::vector<Lane>{Lane{1, Polyline({{0.0, 0.0}, {20.0, 0.0}}), 3.5, 13.89, {}, {}, false}}};
  Route route = Route::build(lanes, {1});
  risk::RiskGridLayers grid;
  risk::RouteRiskProfile producer;  // the producer's assessed profile: 7 m^2/s everywhere
  RiskMapChainOptions options;
  Scene() {
    grid.geometry = GridGeometry{{0.0, -2.0}, 1.0, 10, 4};
    grid.vehicle_risk.assign(40, 0.0F);
    grid.pedestrian_risk.assign(40, 0.0F);
    for (int y = 0; y < 4; ++y) {
      for (int x = 2; x <= 5; ++x) {
        grid.vehicle_risk[grid.geometry.linearIndex({x, y})] = 50.0F;
      }
    }
    for (int k = 0; k <= 40; ++k) {
      producer.s_m.push_back(0.5 * k);
      producer.vehicle_risk.push_back(7.0);
      producer.pedestrian_risk.push_back(0.0);
      producer.risk.push_back(7.0);
    }
    options.limits.vehicle.c_th_min = 5.0;
    options.limits.vehicle.c_th_max = 75.0;
  }
  RiskMapFrame frame() const {
    RiskMapFrame f;
    f.grid = &grid;
    f.ego = {1.0, 5.0, 0.0};
    return f;
  }
};

// Where the corridor leaves the map the producer's own profile stands in; inside, the map's
// cells are read as they are. The limits are computeSpeedLimits on exactly that profile.
TEST(RiskMapChain, BeyondTheMapTheProducersProfileStandsIn) {
  const Scene sc;
  RiskMapFrame f = sc.frame();
  f.beyond_map = &sc.producer;
  const RiskMapLimits r = riskMapLimits(f, sc.route, sc.options);
  EXPECT_EQ(r.basis, LimitsBasis::kRiskMap);
  EXPECT_TRUE(r.rejection.empty());
  ASSERT_EQ(r.profile.s_m.size(), 41U);
  EXPECT_EQ(r.samples_beyond_map, 21U);
  std::vector<double> veh(41, 0.0);
  for (std::size_t k = 0; k < 41; ++k) {
    const double s = 0.5 * static_cast<double>(k);
    veh[k] = k >= 20 ? 7.0 : (s >= 2.0 && s < 6.0 ? 50.0 : 0.0);
    EXPECT_DOUBLE_EQ(r.profile.vehicle_risk[k], veh[k]) << "s " << s;
  }
  const SpeedLimitProfile expect = computeSpeedLimits(
      r.profile.s_m, veh, std::vector<double>(41, 0.0), std::nullopt, &sc.route, sc.options.limits);
  EXPECT_EQ(r.limits.v_limit_mps, expect.v_limit_mps);
}

// Without the producer's profile (the planner service) a map that does not cover the route is
// rejected: what it does not show is unknown, so the conservative limit, not the road speed.
TEST(RiskMapChain, AMapNotCoveringTheRouteGivesTheConservativeLimit) {
  const Scene sc;
  const RiskMapLimits r = riskMapLimits(sc.frame(), sc.route, sc.options);
  EXPECT_EQ(r.basis, LimitsBasis::kConservative);
  EXPECT_NE(r.rejection.find("outside the grid"), std::string::npos) << r.rejection;
  EXPECT_TRUE(r.profile.s_m.empty());
  EXPECT_EQ(r.limits.v_limit_mps, conservativeLimits(sc.route, 1.0, sc.options.limits).v_limit_mps);
}

// A bad value rejects the map (naming the layer); no map at all is conservative without a
// rejection; a frame the producer did not assess stops, whatever its map holds.
TEST(RiskMapChain, BadMapsNoMapAndUnassessedFrames) {
  const Scene sc;
  risk::RiskGridLayers bad = sc.grid;
  bad.pedestrian_risk[3] = std::numeric_limits<float>::quiet_NaN();
  RiskMapFrame f = sc.frame();
  f.grid = &bad;
  f.beyond_map = &sc.producer;
  RiskMapLimits r = riskMapLimits(f, sc.route, sc.options);
  EXPECT_EQ(r.basis, LimitsBasis::kConservative);
  EXPECT_NE(r.rejection.find("pedestrian_risk"), std::string::npos) << r.rejection;

  f.grid = nullptr;
  r = riskMapLimits(f, sc.route, sc.options);
  EXPECT_EQ(r.basis, LimitsBasis::kConservative);
  EXPECT_TRUE(r.rejection.empty());
  EXPECT_EQ(r.limits.v_limit_mps, conservativeLimits(sc.route, 1.0, sc.options.limits).v_limit_mps);

  f.grid = &bad;
  f.assessed = false;
  r = riskMapLimits(f, sc.route, sc.options);
  EXPECT_EQ(r.basis, LimitsBasis::kStop);
  EXPECT_EQ(r.limits.v_limit_mps, stopLimits(0.0, 20.0, sc.options.limits).v_limit_mps);
  EXPECT_DOUBLE_EQ(r.limits.vLimitAt(1.0), 0.0);
}

// The stop point travels as a map position and is projected on the route: 0.3 m beside the
// route at x = 15 is route s 15.
TEST(RiskMapChain, TheStopPositionIsProjectedOnTheRoute) {
  const Scene sc;
  RiskMapFrame f = sc.frame();
  f.beyond_map = &sc.producer;
  f.stop_m = Position2d(15.0, 0.3);
  const RiskMapLimits r = riskMapLimits(f, sc.route, sc.options);
  ASSERT_TRUE(r.limits.stop_s_m.has_value());
  const SpeedLimitProfile expect =
      computeSpeedLimits(r.profile.s_m, r.profile.vehicle_risk, r.profile.pedestrian_risk, 15.0,
                         &sc.route, sc.options.limits);
  EXPECT_DOUBLE_EQ(*r.limits.stop_s_m, *expect.stop_s_m);
  EXPECT_EQ(r.limits.v_limit_mps, expect.v_limit_mps);
}

// The plan step starts from the measured state brought inside the planner's bounds (speed
// floored at 0, a non-finite acceleration 0) and plans towards the configured v_ref, not the
// route's speed.
TEST(RiskMapChain, ThePlanStartsFromTheMeasuredStateTowardsTheConfiguredReference) {
  const Scene sc;
  RiskMapFrame f = sc.frame();
  f.beyond_map = &sc.producer;
  f.ego = {1.0, -0.5, std::numeric_limits<double>::quiet_NaN()};
  RiskMapChainOptions o = sc.options;
  o.planner.v_ref_mps = 3.0;
  const RiskMapPlan p = planRiskMapFrame(f, sc.route, o);
  PlannerState start;
  start.s_m = 1.0;
  const SpeedProfile expect = planSpeedProfile(p.limits.limits, start, 3.0, o.planner);
  EXPECT_EQ(p.profile.v_mps, expect.v_mps);
  EXPECT_EQ(p.profile.s_m, expect.s_m);
  ASSERT_FALSE(p.profile.v_mps.empty());
  EXPECT_DOUBLE_EQ(p.profile.v_mps.front(), 0.0);
  EXPECT_LE(p.profile.v_mps.back(), 3.0 + 0.1) << "towards v_ref 3, not the lane's 13.89 m/s";
}

TEST(RiskMapChain, InvalidOptionsAndAProfileOfAnotherLayoutAreErrors) {
  const Scene sc;
  RiskMapChainOptions o = sc.options;
  o.sampling.step_m = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.rfind("sampling.step_m", 0), 0U) << why;
  EXPECT_THROW((void)riskMapLimits(sc.frame(), sc.route, o), InvalidArgument);
  risk::RouteRiskProfile short_profile = sc.producer;
  short_profile.s_m.pop_back();
  short_profile.vehicle_risk.pop_back();
  short_profile.pedestrian_risk.pop_back();
  RiskMapFrame f = sc.frame();
  f.beyond_map = &short_profile;
  EXPECT_THROW((void)riskMapLimits(f, sc.route, sc.options), InvalidArgument);
}

}  // namespace
}  // namespace srq::planning
