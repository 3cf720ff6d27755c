// One lidar frame of scenario 1 through the real mapping and risk stages: the ego at the start of
// its left turn, where the proposed method used to stop for good. The lowest beam comes below the
// vehicle raster's target height only ~1.5 m from the sensor, so a sliver beside the ego's body
// stays OCCLUDED; the right-turn lane leaves the body through it (0.8 m of hidden centreline).
// No car fits there, so it must not become the static PVS's stop point.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "srq/eval/eval_config.hpp"
#include "srq/eval/scenario.hpp"
#include "srq/eval/sensing.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/risk/risk_assessment.hpp"

namespace srq::eval {
namespace {

struct Frame {
  risk::RiskResult risk;
  planning::SpeedLimitProfile limits;
};

Frame assessAt(const Scenario& sc, const EvalConfig& cfg, double ego_s_m,
               const risk::RiskOptions& risk_options) {
  SensingOptions so = cfg.eval.sensing;
  so.mode = SensingMode::kLidar;
  Sensor sensor(so, cfg.mapping);
  const Polyline& path = sc.route.path();
  const Position2d ego_xy = path.pointAt(ego_s_m);
  const double yaw = path.headingAt(ego_s_m);
  const Position3d sensor_m(ego_xy.x() + sc.ego.sensor_forward_m * std::cos(yaw),
                            ego_xy.y() + sc.ego.sensor_forward_m * std::sin(yaw),
                            sc.ego.sensor_height_m);
  WorldShapes world;
  for (const Occluder& o : sc.occluders) {
    world.statics.push_back(o.prism);
  }
  const SensingResult sensed = sensor.sense(world, sensor_m, ego_xy, yaw);
  risk::EgoState ego;
  ego.position_m = ego_xy;
  ego.yaw_rad = yaw;
  ego.length_m = sc.ego.length_m;
  ego.width_m = sc.ego.width_m;
  Frame f;
  f.risk = risk::assessRisk(sc.lanes, sc.route, sensed.grid_vehicle, ego, risk_options,
                            risk::RiskMethod::kSrq, &sensed.grid);
  const planning::SpeedLimitOptions& lim = cfg.method(Method::kProposed).limits;
  std::optional<double> stop;
  if (f.risk.static_pvs) {
    stop = f.risk.static_pvs->stop_route_s_m;
  }
  f.limits =
      planning::computeSpeedLimits(f.risk.route_profile.s_m, f.risk.route_profile.vehicle_risk,
                                   f.risk.route_profile.pedestrian_risk, stop, &sc.route, lim);
  return f;
}

TEST(LidarBlindRing, SliverBesideTheEgoIsNoStopPoint) {
  const std::string dir = std::string(SRQ_SOURCE_DIR) + "/eval";
  const Scenario sc = loadScenario(dir + "/scenarios/s1_left_turn.yaml");
  const EvalConfig cfg = loadEvalConfig(dir + "/config/eval.yaml");
  // Route s 75.1 m: 2.1 m into the left-turn arc, where the ego stood until the time limit.
  constexpr double kEgoS = 75.1;
  risk::RiskOptions opt = cfg.method(Method::kProposed).risk;
  const Frame f = assessAt(sc, cfg, kEgoS, opt);
  // Any stop point lies beyond the ego's front and the stop margin: the ego may move on.
  if (f.risk.static_pvs) {
    EXPECT_GT(f.risk.static_pvs->stop_route_s_m, kEgoS + 0.5 * sc.ego.length_m + 5.0);
  }
  EXPECT_GE(f.limits.minOver(kEgoS, kEgoS + 5.0), 1.0);

  // Without the room rule the sliver's entry on the right-turn lane (lane 12) is the static
  // node, less than a metre ahead of the ego's centre, and the limit ahead is 0: the freeze.
  opt.static_min_hidden_length_m = 0.0;
  const Frame old = assessAt(sc, cfg, kEgoS, opt);
  ASSERT_TRUE(old.risk.static_pvs.has_value());
  EXPECT_EQ(old.risk.static_pvs->lane_id, 12);
  EXPECT_LT(old.risk.static_pvs->stop_route_s_m, kEgoS + 1.0);
  EXPECT_LT(old.limits.minOver(kEgoS, kEgoS + 5.0), 0.1);
}

}  // namespace
}  // namespace srq::eval
