// assessRisk end to end: route profile, RiskMap, methods, options, and the real AV2 scene.
#include "srq/risk/risk_assessment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "risk/av2_scene.hpp"
#include "risk/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/srq.hpp"

namespace srq::risk {
namespace {

double profileAt(const RouteRiskProfile& p, double s, const std::vector<double>& values) {
  const auto k = static_cast<std::size_t>(std::lround(s / (p.s_m[1] - p.s_m[0])));
  return values.at(k);
}

// T-junction (diagram in test_utils.hpp). On lane 3 (route x >= 20) the phantom's path runs
// along the route, so the route risk is o(s) w(0) with PVS s = 30 + (x - 20) (lane 3 starts at
// lane 2's end, s = 30 in lane 2's frame).
TEST(AssessRisk, TJunctionRouteRiskIsOTimesWOnTheMergedLane) {
  test::Scene sc = test::tJunctionScene();
  sc.options.pedestrians_enabled = false;
  const RiskResult r = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  ASSERT_EQ(r.dynamic_pvs.size(), 1U);
  const DynamicPvs& p = r.dynamic_pvs[0];
  const RouteRiskProfile& prof = r.route_profile;
  ASSERT_EQ(prof.size(), static_cast<std::size_t>(70.0 / 0.5) + 1);
  const double w0 = lateralWeight(0.0, 3.5);
  for (double t : {2.0, 5.0, 10.0, 20.0, 30.0}) {
    const double expected = srqO(30.0 + t, p.s_start_m, p.s_end_m, 12.5, 3.0) * w0;
    EXPECT_NEAR(profileAt(prof, 30.0 + t, prof.vehicle_risk), expected, 1e-6 * expected + 1e-9)
        << "t=" << t;
    // Hand value with [s_s, s_e] = [-9.25, 26.5] (I2/I3 of paper eq. g).
    EXPECT_NEAR(profileAt(prof, 30.0 + t, prof.vehicle_risk),
                srqO(30.0 + t, -9.25, 26.5, 12.5, 3.0) * w0, 0.01 * expected);
  }
  // Nothing before the corner's lateral reach or beyond s_e + v T = 64 (x = 54).
  for (double s : {0.0, 10.0, 20.0, 26.0, 64.5, 70.0}) {
    EXPECT_EQ(profileAt(prof, s, prof.vehicle_risk), 0.0) << "s=" << s;
  }
  for (std::size_t k = 0; k < prof.size(); ++k) {
    EXPECT_DOUBLE_EQ(prof.risk[k], prof.vehicle_risk[k] + prof.pedestrian_risk[k]);
    EXPECT_EQ(prof.pedestrian_risk[k], 0.0);
  }
}

TEST(AssessRisk, RiskMapEqualsTheRouteProfileOnTheRoute) {
  test::Scene sc = test::tJunctionScene();
  sc.options.pedestrians_enabled = false;
  const RiskResult r = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const FloatGrid map = paintRiskMap(r, sc.map, sc.route, sc.grid.geometry, sc.options);
  ASSERT_EQ(map.values.size(), sc.grid.geometry.cellCount());
  const double peak = *std::max_element(r.route_profile.risk.begin(), r.route_profile.risk.end());
  ASSERT_GT(peak, 0.0);
  // The profile is the field at the route path; the map is the same field at cell centres.
  for (std::size_t k = 0; k < r.route_profile.size(); ++k) {
    const Position2d p = sc.route.path().pointAt(r.route_profile.s_m[k]);
    EXPECT_NEAR(vehicleRiskAt(r, sc.map, sc.options, p), r.route_profile.risk[k], 1e-9 * peak);
  }
  for (int x = 0; x < sc.grid.geometry.width; ++x) {
    for (int y : {59, 60}) {  // the two cell rows along the route (y in [-0.25, 0.25])
      const CellIndex c(x, y);
      const Position2d centre = sc.grid.geometry.cellCenter(c);
      EXPECT_NEAR(map.at(c), vehicleRiskAt(r, sc.map, sc.options, centre), 0.02 * peak)
          << "cell centre " << centre.transpose();
    }
  }
  // The PVS itself is painted along the side lane (x = 20, y = 20: lane 2 s = 10).
  const double along = map.at(*sc.grid.geometry.cellOf(Position2d(20.01, 20.01)));
  EXPECT_NEAR(along,
              srqO(10.0, r.dynamic_pvs[0].s_start_m, r.dynamic_pvs[0].s_end_m, 12.5, 3.0) *
                  lateralWeight(0.01, 3.5),
              0.05 * along);
  // Nothing far from every set.
  EXPECT_EQ(map.at(*sc.grid.geometry.cellOf(Position2d(-10, 30))), 0.0F);
}

TEST(AssessRisk, SideLaneFlowingAwayCarriesNoRisk) {
  test::Scene sc = test::sideLaneAwayScene();
  sc.options.pedestrians_enabled = false;
  const RiskResult r = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_TRUE(r.dynamic_pvs.empty());
  EXPECT_FALSE(r.static_pvs.has_value());
  for (double v : r.route_profile.risk) {
    EXPECT_EQ(v, 0.0);
  }
  const FloatGrid map = paintRiskMap(r, sc.map, sc.route, sc.grid.geometry, sc.options);
  EXPECT_EQ(*std::max_element(map.values.begin(), map.values.end()), 0.0F);
}

TEST(AssessRisk, LeadVehicleStopsBeforeTheHiddenLane) {
  test::Scene sc = test::leadVehicleScene();
  const RiskResult r = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  ASSERT_TRUE(r.static_pvs.has_value());
  EXPECT_NEAR(r.static_pvs->stop_route_s_m, 37.07, 0.4);
  EXPECT_TRUE(r.nodes.at(r.static_pvs->node_index).is_static);
  for (double v : r.route_profile.vehicle_risk) {
    EXPECT_EQ(v, 0.0);  // a static phantom is a stop point, not a risk profile
  }
}

TEST(AssessRisk, StreetParkingPedestrianRiskBehindTheCars) {
  test::Scene sc = test::streetParkingScene();
  sc.options.pedestrian_geodesic_reach = false;  // the straight law, by hand below
  const RiskResult r = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_TRUE(r.dynamic_pvs.empty());
  const RouteRiskProfile& prof = r.route_profile;
  // Behind car A (x = 8, s = 18) the line's o(reach) reaches the route.
  EXPECT_NEAR(profileAt(prof, 18.0, prof.pedestrian_risk), 0.279, 0.02);
  for (const PedestrianLine& line : r.ppz.lines) {
    EXPECT_NEAR(profileAt(prof, line.route_s_m, prof.pedestrian_risk),
                r.ppz.lineRisk(line, line.reach_m), 1e-9);
  }
  // Nothing behind the ego or beyond the filter distance (s = 10 + 40).
  EXPECT_EQ(profileAt(prof, 9.5, prof.risk), 0.0);
  EXPECT_EQ(profileAt(prof, 50.5, prof.risk), 0.0);
  // The RiskMap holds the pedestrian risk on the approach line behind car A, not on the left.
  const FloatGrid map = paintRiskMap(r, sc.map, sc.route, sc.grid.geometry, sc.options);
  EXPECT_GT(map.at(*sc.grid.geometry.cellOf(Position2d(8.01, -2.9))), 0.0F);
  EXPECT_EQ(map.at(*sc.grid.geometry.cellOf(Position2d(8.01, 2.9))), 0.0F);
}

TEST(AssessRisk, PedestrianRasterFeedsOnlyThePedestrianZones) {
  // The same raster passed as the pedestrian raster: identical results.
  test::Scene sc = test::streetParkingScene();
  const RiskResult one = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult same =
      assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options, RiskMethod::kSrq, &sc.grid);
  EXPECT_EQ(one.route_profile.risk, same.route_profile.risk);
  EXPECT_EQ(one.ppz.lines.size(), same.ppz.lines.size());
  // A pedestrian raster with everything VISIBLE: no pedestrian line, no pedestrian risk; the
  // vehicle side (nodes, PVS, vehicle risk) still reads the first raster.
  const VisibilityGrid clear = VisibilityGrid::filled(sc.grid.geometry, CellState::kVisible);
  const RiskResult split =
      assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options, RiskMethod::kSrq, &clear);
  ASSERT_FALSE(one.ppz.lines.empty());
  EXPECT_TRUE(split.ppz.lines.empty());
  for (double v : split.route_profile.pedestrian_risk) {
    EXPECT_EQ(v, 0.0);
  }
  EXPECT_EQ(split.nodes.size(), one.nodes.size());
  EXPECT_EQ(split.route_profile.vehicle_risk, one.route_profile.vehicle_risk);
  // And the converse on the T-junction: an all-VISIBLE vehicle raster removes the vehicle risk.
  test::Scene tj = test::tJunctionScene();
  const VisibilityGrid tj_clear = VisibilityGrid::filled(tj.grid.geometry, CellState::kVisible);
  const RiskResult vehicles_seen =
      assessRisk(tj.map, tj.route, tj_clear, tj.ego, tj.options, RiskMethod::kSrq, &tj.grid);
  EXPECT_TRUE(vehicles_seen.dynamic_pvs.empty());
  // A pedestrian raster whose size does not match its geometry is rejected.
  VisibilityGrid bad = sc.grid;
  bad.cells.pop_back();
  EXPECT_THROW(assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options, RiskMethod::kSrq, &bad),
               InvalidArgument);
}

TEST(AssessRisk, SceneOverloadGivesTheSameResult) {
  test::Scene sc = test::tJunctionScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const RiskResult a = assessRisk(scene);
  const RiskResult b = assessRisk(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_EQ(a.route_profile.risk, b.route_profile.risk);
  EXPECT_EQ(a.nodes.size(), b.nodes.size());
}

TEST(RiskMethod, ParseAndPrint) {
  for (RiskMethod m : {RiskMethod::kSrq, RiskMethod::kParticles, RiskMethod::kSetBased}) {
    EXPECT_EQ(parseRiskMethod(toString(m)), m);
  }
  EXPECT_FALSE(parseRiskMethod("set_based").has_value());
  EXPECT_FALSE(parseRiskMethod("particle").has_value());
  EXPECT_FALSE(parseRiskMethod("SRQ").has_value());
  EXPECT_FALSE(parseRiskMethod("").has_value());
}

TEST(RiskOptions, DefaultsAreValidAndEachBadFieldIsNamed) {
  std::string why;
  EXPECT_TRUE(RiskOptions().IsValid(&why)) << why;
  struct Case {
    void (*set)(RiskOptions&);
    const char* field;
  };
  const std::vector<Case> cases = {
      {[](RiskOptions& o) { o.t_pred_s = 0.0; }, "t_pred_s"},
      {[](RiskOptions& o) { o.vehicle_v_max_mps = -1.0; }, "vehicle_v_max_mps"},
      {[](RiskOptions& o) { o.pedestrian_v_max_mps = std::nan(""); }, "pedestrian_v_max_mps"},
      {[](RiskOptions& o) { o.node_step_m = 0.0; }, "node_step_m"},
      {[](RiskOptions& o) { o.node_clearance_m = -0.1; }, "node_clearance_m"},
      {[](RiskOptions& o) { o.lateral_confidence = 1.0; }, "lateral_confidence"},
      {[](RiskOptions& o) { o.route_step_m = 0.0; }, "route_step_m"},
      {[](RiskOptions& o) { o.pedestrian_footprint_m = -0.1; }, "pedestrian_footprint_m"},
      {[](RiskOptions& o) { o.pedestrian_transect_spacing_m = 0.0; },
       "pedestrian_transect_spacing_m"},
      {[](RiskOptions& o) { o.particle_count = 0; }, "particle_count"},
  };
  for (const Case& c : cases) {
    RiskOptions o;
    c.set(o);
    EXPECT_FALSE(o.IsValid(&why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
  }
  EXPECT_NEAR(RiskOptions().filterDistance_m(0.0), 25.0, 1e-12);
  EXPECT_NEAR(RiskOptions().filterDistance_m(10.0), 50.0, 1e-12);
}

// The real Argoverse 2 scene (data/av2_7fab2350): its map, a route along the ego's lane through
// the intersection, and the visibility raster of its first sweep.
TEST(AssessRisk, Av2SceneEveryNodeLiesOnACenterlineAtAVisibilityBoundary) {
  const test::Av2Scene av2 = test::loadAv2Scene();
  ASSERT_GT(av2.grid.count(CellState::kVisible), 1000U);
  ASSERT_GT(av2.grid.count(CellState::kOccupied), 100U);
  RiskOptions opt;
  const RiskResult r = assessRisk(av2.map, av2.route, av2.grid, av2.ego, opt);
  ASSERT_FALSE(r.nodes.empty());
  const double h = av2.grid.geometry.resolution_m;
  for (const IntersectingNode& n : r.nodes) {
    const Lane& lane = av2.map.at(n.lane_id);
    EXPECT_LT(lane.centerline.distanceTo(n.position_m), 1e-6) << "lane " << n.lane_id;
    // Just before and after along the lane: one side visible, the other occluded.
    // Bisection puts the node within a tenth of a cell of the boundary.
    const CellState before = av2.grid.stateAt(lane.centerline.pointAt(n.lane_s_m - 0.25 * h));
    const CellState after = av2.grid.stateAt(lane.centerline.pointAt(n.lane_s_m + 0.25 * h));
    if (n.transition == NodeTransition::kOccludedToVisible) {
      EXPECT_EQ(before, CellState::kOccluded) << "lane " << n.lane_id << " s " << n.lane_s_m;
      EXPECT_EQ(after, CellState::kVisible) << "lane " << n.lane_id << " s " << n.lane_s_m;
    } else {
      EXPECT_EQ(before, CellState::kVisible) << "lane " << n.lane_id << " s " << n.lane_s_m;
      EXPECT_EQ(after, CellState::kOccluded) << "lane " << n.lane_id << " s " << n.lane_s_m;
    }
    EXPECT_LE((n.position_m - av2.ego.position_m).norm(), opt.search_radius_m + 1e-6);
  }
  for (const DynamicPvs& p : r.dynamic_pvs) {
    EXPECT_LE(p.length_m(), opt.vehicle_v_max_mps * opt.t_pred_s + 1e-9);
    EXPECT_GE(p.conflict_route_s_m, r.ego_route_s_m);
    EXPECT_LE(p.conflict_route_s_m - r.ego_route_s_m, r.filter_distance_m + 1e-9);
  }
  for (double v : r.route_profile.risk) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0);
  }
  const FloatGrid map = paintRiskMap(r, av2.map, av2.route, av2.grid.geometry, opt);
  EXPECT_EQ(map.values.size(), av2.grid.geometry.cellCount());
}

// The footprint rule on the real sweep (0.2 m cells: a 0.25 m footprint spans 2 cells): it only
// removes phantom space, and it does remove some (lidar rasters have one-cell slivers between
// beams), every removed sample lying on a cell no 2 x 2 all-OCCLUDED block contains.
TEST(AssessRisk, Av2PedestrianFootprintOnlyRemovesSliversTooNarrowToStandIn) {
  const test::Av2Scene av2 = test::loadAv2Scene();
  RiskOptions opt;
  ASSERT_NEAR(av2.grid.geometry.resolution_m, 0.2, 1e-9);
  auto zone = [&](double footprint_m) {
    opt.pedestrian_footprint_m = footprint_m;
    return phantomPedestrianZone(RiskScene(av2.map, av2.route, av2.grid, av2.ego, opt));
  };
  const PedestrianZone fit = zone(0.25);
  const PedestrianZone any = zone(0.0);
  auto hiddenOf = [](const PedestrianZone& z) {
    std::map<std::pair<double, int>, double> h;
    for (const PedestrianLine& l : z.lines) {
      for (const PedestrianRun& r : l.runs) {
        h[{l.route_s_m, l.side}] += r.u_end_m - r.u_start_m;
      }
    }
    return h;
  };
  const auto h_fit = hiddenOf(fit);
  const auto h_any = hiddenOf(any);
  double total_fit = 0.0;
  double total_any = 0.0;
  for (const auto& [key, len] : h_any) {
    total_any += len;
  }
  for (const auto& [key, len] : h_fit) {
    total_fit += len;
    ASSERT_TRUE(h_any.contains(key)) << "route s " << key.first;
    EXPECT_LE(len, h_any.at(key) + 1e-9) << "route s " << key.first;
  }
  std::printf("AV2 hidden pedestrian line length: %.1f m without the footprint rule, %.1f with\n",
              total_any, total_fit);
  EXPECT_LT(total_fit, total_any);
  EXPECT_GT(total_fit, 0.5 * total_any);
  // Every sample the rule drops sits on an OCCLUDED cell outside every all-OCCLUDED 2 x 2 block.
  const GridGeometry& gg = av2.grid.geometry;
  auto occluded = [&](int x, int y) {
    const CellIndex c(x, y);
    return !gg.contains(c) || av2.grid.at(c) == CellState::kOccluded;
  };
  std::size_t dropped = 0;
  for (const PedestrianLine& l : any.lines) {
    for (const PedestrianRun& r : l.runs) {
      for (double u = r.u_start_m + 0.05; u < r.u_end_m - 0.05; u += 0.1) {
        const Position2d p = l.route_point_m - l.toward_route * (l.reach_m - u);
        const CellIndex c = gg.cellOfUnchecked(p);
        bool kept = false;
        for (const PedestrianLine& lf : fit.lines) {
          if (lf.route_s_m == l.route_s_m && lf.side == l.side) {
            for (const PedestrianRun& rf : lf.runs) {
              kept = kept || (u >= rf.u_start_m && u <= rf.u_end_m);
            }
          }
        }
        if (kept) {
          continue;
        }
        ++dropped;
        bool in_block = false;
        for (int oy = c.y() - 1; oy <= c.y(); ++oy) {
          for (int ox = c.x() - 1; ox <= c.x(); ++ox) {
            in_block = in_block || (occluded(ox, oy) && occluded(ox + 1, oy) &&
                                    occluded(ox, oy + 1) && occluded(ox + 1, oy + 1));
          }
        }
        EXPECT_FALSE(in_block) << "route s " << l.route_s_m << " u " << u;
      }
    }
  }
  EXPECT_GT(dropped, 0U);
}

}  // namespace
}  // namespace srq::risk
