// Phantom agent zone (paper IV-B) and the conflict-point filter (paper IV-D).
#include "srq/risk/phantom_zones.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "risk/test_utils.hpp"
#include "srq/base/errors.hpp"
#include "srq/risk/risk_assessment.hpp"
#include "srq/risk/srq.hpp"

namespace srq::risk {
namespace {

using test::Box;

PhantomZones zonesOf(const test::Scene& sc) {
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  return inferPhantomZones(scene, findNodes(scene));
}

/// The zone's line at route s (lines are one route step apart), or nullptr.
const PedestrianLine* lineAt(const PedestrianZone& z, double route_s) {
  for (const PedestrianLine& l : z.lines) {
    if (std::abs(l.route_s_m - route_s) < 1e-6) {
      return &l;
    }
  }
  return nullptr;
}

// T-junction (diagram in test_utils.hpp), v_max T = 37.5 m. The node at lane-2 s = 26.5 is
// 1.75 m from the route corridor, so the PVS may reach 37.5 - 1.75 = 35.75 m upstream: all of
// lane 2's occluded 26.5 m, then 9.25 m into its predecessor lane 4 (lane-4 s from 10.75 to 20).
TEST(DynamicPvs, TJunctionWalksUpstreamThroughThePredecessorUntilOutOfReach) {
  test::Scene sc = test::tJunctionScene();
  const PhantomZones z = zonesOf(sc);
  EXPECT_FALSE(z.static_pvs.has_value());
  ASSERT_EQ(z.dynamic_pvs.size(), 1U);
  const DynamicPvs& p = z.dynamic_pvs[0];
  EXPECT_EQ(p.lane_id, 2);
  EXPECT_NEAR(p.s_end_m, 26.5, 0.03);
  EXPECT_NEAR(p.s_start_m, 26.5 - 35.75, 0.06);
  EXPECT_LE(p.length_m(), p.v_max_mps * p.t_pred_s);  // paper IV-C: s_e - s_s <= v_max T
  EXPECT_NEAR(p.conflict_route_s_m, 30.0, 0.01);
  EXPECT_NEAR(p.conflict_pvs_s_m, 26.5 + 1.75, 0.05);
  EXPECT_NEAR(p.conflict_position_m.y(), 1.75, 0.01);
  ASSERT_EQ(p.occluded_pieces.size(), 2U);
  EXPECT_EQ(p.occluded_pieces[0].lane_id, 4);
  EXPECT_NEAR(p.occluded_pieces[0].lane_s0_m, 10.75, 0.06);
  EXPECT_NEAR(p.occluded_pieces[0].lane_s1_m, 20.0, 1e-9);
  EXPECT_NEAR(p.occluded_pieces[0].pvs_s0_m, p.s_start_m, 1e-9);
  EXPECT_EQ(p.occluded_pieces[1].lane_id, 2);
  EXPECT_NEAR(p.occluded_pieces[1].lane_s0_m, 0.0, 1e-9);
  EXPECT_NEAR(p.occluded_pieces[1].pvsS(p.occluded_pieces[1].lane_s1_m), p.s_end_m, 1e-9);
  // Reachable beyond s_e: the rest of lane 2 (3.5 m) and 34 m of lane 3 (= v_max T in total).
  ASSERT_EQ(p.reach_pieces.size(), 2U);
  double reach_len = 0.0;
  for (const auto& pc : p.reach_pieces) {
    reach_len += pc.lane_s1_m - pc.lane_s0_m;
  }
  EXPECT_NEAR(reach_len, 37.5, 1e-9);
  EXPECT_EQ(p.reach_pieces[1].lane_id, 3);
  EXPECT_NEAR(p.reach_pieces[1].pvs_s0_m, 30.0, 1e-9);  // lane 3 starts at lane 2's end
}

TEST(DynamicPvs, StopsWhereTheCenterlineTurnsVisible) {
  // A second viewpoint sees lane 4 above y = 36: the PVS stops there (6 m into lane 4), before
  // running out of reach.
  test::Scene sc = test::tJunctionScene();
  test::fillBox(sc.grid, Box{18, 36, 22, 55}, CellState::kVisible);
  const PhantomZones z = zonesOf(sc);
  ASSERT_EQ(z.dynamic_pvs.size(), 1U);
  EXPECT_NEAR(z.dynamic_pvs[0].s_start_m, 26.5 - 26.5 - 6.0, 0.05);
}

TEST(DynamicPvs, ShorterReachGivesAShorterPvs) {
  test::Scene sc = test::tJunctionScene();
  sc.options.vehicle_v_max_mps = 5.0;  // v T = 15 m -> 13.25 m upstream of the node
  const PhantomZones z = zonesOf(sc);
  ASSERT_EQ(z.dynamic_pvs.size(), 1U);
  EXPECT_NEAR(z.dynamic_pvs[0].s_start_m, 26.5 - 13.25, 0.06);
  ASSERT_EQ(z.dynamic_pvs[0].occluded_pieces.size(), 1U);
}

TEST(DynamicPvs, FilteredWhenTheConflictIsBeyondTheThresholdDistance) {
  // Ego standing 26 m before the conflict (x = -6, route s = 4): filter distance
  // max(25 m, 5 s * 0) = 25 m.
  test::Scene sc = test::tJunctionScene(0.0);
  sc.ego.position_m = Position2d(-6.0, 0.0);
  const PhantomZones z = zonesOf(sc);
  EXPECT_TRUE(z.dynamic_pvs.empty());
  EXPECT_EQ(z.filtered_pvs_count, 1U);
  sc.options.filter_min_distance_m = 30.0;
  EXPECT_EQ(zonesOf(sc).dynamic_pvs.size(), 1U);
}

// T-junction plus a static phantom on the route before the junction:
//
//   ##### | 2 |
//   E====[occluded x 14..17]=====+=====>   the route is hidden at x in [14, 17]
//
// The first static node (route s = 24) lies before the PVS's conflict (route s = 30): the PVS is
// filtered out (paper IV-D) and the static PVS is the stop point.
TEST(DynamicPvs, FilteredWhenTheConflictIsBeyondTheStaticNode) {
  test::Scene sc = test::tJunctionScene(5.0);
  test::fillBox(sc.grid, Box{14, -1.5, 17, 1.5}, CellState::kOccluded);
  const PhantomZones z = zonesOf(sc);
  ASSERT_TRUE(z.static_pvs.has_value());
  EXPECT_NEAR(z.static_pvs->stop_route_s_m, 24.0, 0.03);
  EXPECT_TRUE(z.dynamic_pvs.empty());
  EXPECT_EQ(z.filtered_pvs_count, 1U);
}

TEST(StaticPvs, LeadVehicleGivesTheStopPoint) {
  test::Scene sc = test::leadVehicleScene(8.0);
  const PhantomZones z = zonesOf(sc);
  ASSERT_TRUE(z.static_pvs.has_value());
  EXPECT_EQ(z.static_pvs->lane_id, 2);
  EXPECT_NEAR(z.static_pvs->stop_route_s_m, 30.0 + 5.0 * std::sqrt(2.0), 0.4);
  EXPECT_NEAR((z.static_pvs->position_m - Position2d(25, 5)).norm(), 0.0, 0.4);
  EXPECT_TRUE(z.dynamic_pvs.empty());
}

// Y-merge upstream of the T-junction's side lane: lane 2 has two occluded predecessors, lane 4
// (20,35)->(20,30) of a = 5 m and lane 5 (20 - 8/sqrt2, 30 + 8/sqrt2)->(20,30) of b = 8 m, both
// in the building's shadow and shorter than the budget left after lane 2 (35.75 - 26.5 = 9.25 m).
// A phantom may hide on either branch: the hidden length is 26.5 + a + b = 39.5 m (the longest
// branch alone would give 34.5 m), and o = (s_e - s_s) g grows with it.
//
//      lane 5 \  | lane 4
//              \ |
//   y=30  ####   v      lane 2 (20,30)->(20,0) as in the T-junction
TEST(DynamicPvs, MergingBranchesAddTheirHiddenLength) {
  test::Scene sc = test::tJunctionScene();
  const double b = 8.0;
  const double k = b / std::sqrt(2.0);
  std::vector<Lane> lanes;
  lanes.push_back(test::makeLane(1, {{-10, 0}, {20, 0}}, {3}));
  lanes.push_back(test::makeLane(3, {{20, 0}, {60, 0}}));
  lanes.push_back(test::makeLane(2, {{20, 30}, {20, 0}}, {3}));
  lanes.push_back(test::makeLane(4, {{20, 35}, {20, 30}}, {2}));
  lanes.push_back(test::makeLane(5, {{20 - k, 30 + k}, {20, 30}}, {2}));
  sc.map = LaneMap(std::move(lanes));
  sc.route = Route::build(sc.map, {1, 3});
  const PhantomZones z = zonesOf(sc);
  ASSERT_EQ(z.dynamic_pvs.size(), 1U);
  const DynamicPvs& p = z.dynamic_pvs[0];
  EXPECT_NEAR(p.s_end_m, 26.5, 0.03);
  EXPECT_NEAR(p.length_m(), 26.5 + 5.0 + 8.0, 0.06);
  ASSERT_EQ(p.occluded_pieces.size(), 3U);
  double hidden = 0.0;
  for (const LanePiece& pc : p.occluded_pieces) {
    hidden += pc.lane_s1_m - pc.lane_s0_m;
    if (pc.lane_id != 2) {
      // Each branch keeps its true distance upstream of the merge (lane 2's s = 0, PVS s 0).
      EXPECT_NEAR(pc.pvsS(pc.lane_s1_m), 0.0, 1e-9) << pc.lane_id;
    }
  }
  EXPECT_NEAR(hidden, p.length_m(), 1e-9);
  const double s = p.conflict_pvs_s_m;
  EXPECT_NEAR(p.longitudinalRisk(s),
              p.length_m() * srqG(s, p.s_start_m, p.s_end_m, p.v_max_mps, p.t_pred_s), 1e-9);
}

// A node on an oncoming lane inside the route corridor is not static: the lead vehicle scene
// with lane 9 running lane 2's centerline the other way ((40,20)->(20,0)).
TEST(StaticPvs, OncomingLaneInTheCorridorIsNotStatic) {
  test::Scene sc = test::leadVehicleScene(8.0);
  std::vector<Lane> lanes;
  lanes.push_back(test::makeLane(1, {{-10, 0}, {20, 0}}, {2}));
  lanes.push_back(test::makeLane(2, {{20, 0}, {40, 20}}));
  lanes.push_back(test::makeLane(9, {{40, 20}, {20, 0}}));
  sc.map = LaneMap(std::move(lanes));
  sc.route = Route::build(sc.map, {1, 2});
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const auto nodes = findNodes(scene);
  int on9 = 0;
  for (const IntersectingNode& n : nodes) {
    if (n.lane_id == 9) {
      ++on9;
      EXPECT_FALSE(n.is_static) << "oncoming lane node at route s " << n.route_s_m;
    }
  }
  EXPECT_GT(on9, 0);
  const PhantomZones z = inferPhantomZones(scene, nodes);
  ASSERT_TRUE(z.static_pvs.has_value());
  EXPECT_EQ(z.static_pvs->lane_id, 2);
  // With the rule off (180 deg) the oncoming node counts as static again.
  sc.options.static_max_heading_deg = 180.0;
  const RiskScene loose(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  int static9 = 0;
  for (const IntersectingNode& n : findNodes(loose)) {
    static9 += n.lane_id == 9 && n.is_static ? 1 : 0;
  }
  EXPECT_GT(static9, 0);
}

TEST(DynamicPvs, NoneForASideLaneFlowingAway) {
  const PhantomZones z = zonesOf(test::sideLaneAwayScene());
  EXPECT_TRUE(z.dynamic_pvs.empty());
  EXPECT_EQ(z.filtered_pvs_count, 0U);
  EXPECT_FALSE(z.static_pvs.has_value());
}

// Street parking with a gap (diagram in test_utils.hpp).
TEST(PedestrianZone, BehindParkedCarsAheadOfTheEgoUpToTheFilterDistance) {
  test::Scene sc = test::streetParkingScene();
  sc.options.pedestrian_geodesic_reach =
      false;  // straight lines, walls or not (as the paper draws them)
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const PedestrianZone z = phantomPedestrianZone(scene);
  const double reach = 6.0 / 3.6 * 3.0;
  EXPECT_NEAR(z.reach_m, reach, 1e-12);
  ASSERT_FALSE(z.lines.empty());
  const double filter = scene.filterDistance_m();
  EXPECT_NEAR(filter, 40.0, 1e-12);  // 5 s * 8 m/s
  for (const PedestrianLine& line : z.lines) {
    EXPECT_EQ(line.side, -1) << "nothing hides the left side";
    EXPECT_GE(line.route_s_m, scene.egoRouteS_m() - 1e-9);
    EXPECT_LE(line.route_s_m, scene.egoRouteS_m() + filter + 1e-9);
    for (const PedestrianRun& run : line.runs) {
      ASSERT_LT(run.u_start_m, run.u_end_m);
      // Every run is occluded, within v_ped T of the route, and behind the parking row.
      const Position2d mid = line.pointAt(0.5 * (run.u_start_m + run.u_end_m));
      EXPECT_EQ(sc.grid.stateAt(mid), CellState::kOccluded);
      const double x = line.route_s_m - 10.0;
      const bool beside_car =
          (x > 5.2 && x < 9.8) || (x > 22.2 && x < 26.8) || (x > 28.2 && x < 32.8);
      if (beside_car) {  // behind a parked car, not in its shadow in the gap
        EXPECT_GE(reach - run.u_end_m, 3.75 - 0.2) << "route s " << line.route_s_m;
      }
      EXPECT_LE(reach - run.u_start_m, reach + 1e-9);
    }
  }
  // Behind car A (x = 8, route s = 18): hidden from 3.75 m (the car's far side) to 5 m.
  const PedestrianLine* behind_a = lineAt(z, 18.0);
  ASSERT_NE(behind_a, nullptr);
  ASSERT_EQ(behind_a->runs.size(), 1U);
  EXPECT_NEAR(behind_a->runs[0].u_start_m, 0.0, 1e-9);
  EXPECT_NEAR(reach - behind_a->runs[0].u_end_m, 3.75, 0.15);
  // In the gap at x = 21 the sidewalk is seen through the gap down to about y = -4.2.
  const PedestrianLine* gap = lineAt(z, 31.0);
  ASSERT_NE(gap, nullptr);
  EXPECT_GT(reach - gap->runs.back().u_end_m, 3.75 + 0.3);
  // Hand value of the risk on the route behind car A: o(reach) with [s_s, s_e] = [0, u_e].
  const double ue = behind_a->runs[0].u_end_m;
  EXPECT_NEAR(z.lineRisk(*behind_a, reach), srqO(reach, 0.0, ue, 6.0 / 3.6, 3.0), 1e-12);
  // u_e = 5 - 3.8125 (first sample behind the car): o = 1.1875 * 0.2350 = 0.279.
  EXPECT_NEAR(z.lineRisk(*behind_a, reach), 0.279, 0.02);
  // Before the ego (x < 0) nothing is hidden, and no line starts behind the ego.
  EXPECT_EQ(lineAt(z, 8.0), nullptr);
}

// With the geodesic reach a phantom must walk around the parked cars (y in
// [-3.75, -2]) to the route (y = 0) within v_ped T = 5 m. The raster walk counts as reaching
// within 1.0275 * 20 + 1 = 21.55 cells = 5.39 m (its bound for 16-neighbour steps between cell
// centres). Behind car A (x in [5, 10]) the walk past its nearer end is at least that end's
// distance + 3.75 m: 5.75 m at x = 7, 7.5, 8 (walled in). 1 m from an end (x = 6, 9) the farthest
// sample, 5 m out, walks 1.6 m to the car's corner + 3.75 m = 5.35 m: the whole line is kept.
TEST(PedestrianZone, GeodesicReachWalksAroundTheParkedCars) {
  test::Scene sc = test::streetParkingScene();
  sc.options.pedestrian_geodesic_reach = true;
  const RiskScene geodesic_scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const PedestrianZone geo = phantomPedestrianZone(geodesic_scene);
  sc.options.pedestrian_geodesic_reach = false;
  const RiskScene straight_scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const PedestrianZone straight = phantomPedestrianZone(straight_scene);
  auto hidden = [](const PedestrianLine* l) {
    double sum = 0.0;
    for (const PedestrianRun& r : l != nullptr ? l->runs : std::vector<PedestrianRun>{}) {
      sum += r.u_end_m - r.u_start_m;
    }
    return sum;
  };
  const double reach = 6.0 / 3.6 * 3.0;
  for (const double s : {17.0, 17.5, 18.0}) {
    ASSERT_NE(lineAt(straight, s), nullptr) << "route s " << s;
    EXPECT_EQ(lineAt(geo, s), nullptr) << "route s " << s;
  }
  for (const double s : {16.0, 19.0}) {
    const PedestrianLine* l = lineAt(geo, s);
    ASSERT_NE(l, nullptr) << "route s " << s;
    ASSERT_EQ(l->runs.size(), 1U) << "route s " << s;
    EXPECT_NEAR(reach - l->runs[0].u_end_m, 3.75, 0.15) << "route s " << s;
    EXPECT_NEAR(hidden(l), hidden(lineAt(straight, s)), 1e-9) << "route s " << s;
  }
  // 0.5 m from its end (x = 9.5): hidden from the car's far side (3.75 m) out to the reach, as
  // straight (the farthest sample, 5 m out, walks 1.35 m to the car's corner + 3.75 m).
  const PedestrianLine* near_end = lineAt(geo, 19.5);
  ASSERT_NE(near_end, nullptr);
  ASSERT_EQ(near_end->runs.size(), 1U);
  EXPECT_NEAR(reach - near_end->runs[0].u_end_m, 3.75, 0.15);
  EXPECT_NEAR(hidden(near_end), hidden(lineAt(straight, 19.5)), 1e-9);
  // In the 12 m gap between cars A and B (x = 21) nothing walls the sidewalk in: the same runs.
  const PedestrianLine* gap = lineAt(geo, 31.0);
  ASSERT_NE(gap, nullptr);
  EXPECT_NEAR(hidden(gap), hidden(lineAt(straight, 31.0)), 1e-9);
  // The walk only removes phantom space: every geodesic line is a straight one, with no more.
  for (const PedestrianLine& l : geo.lines) {
    const PedestrianLine* st = lineAt(straight, l.route_s_m);
    ASSERT_NE(st, nullptr) << "route s " << l.route_s_m;
    EXPECT_LE(hidden(&l), hidden(st) + 1e-9) << "route s " << l.route_s_m;
  }
  EXPECT_LT(geo.lines.size(), straight.lines.size());
}

// A pedestrian-sized pocket enclosed by occupied cells (a courtyard behind a closed wall) next to
// the route: occluded, within the straight reach, but no walk leads out of it.
TEST(PedestrianZone, AWalledInPocketIsNoPhantomSpace) {
  test::Scene sc = test::streetParkingScene();
  sc.options.pedestrian_geodesic_reach = true;
  VisibilityGrid& g = sc.grid;
  const GridGeometry& gg = g.geometry;
  // Clear the cars (a seen sidewalk), then a one-cell wall ring around x in [14, 16], y in
  // [-4.6, -2.4] with an occluded inside.
  for (CellState& c : g.cells) {
    c = CellState::kVisible;
  }
  const CellIndex lo = *gg.cellOf(Position2d(14.0, -4.6));
  const CellIndex hi = *gg.cellOf(Position2d(16.0, -2.4));
  for (int cy = lo.y(); cy <= hi.y(); ++cy) {
    for (int cx = lo.x(); cx <= hi.x(); ++cx) {
      const bool ring = cx == lo.x() || cx == hi.x() || cy == lo.y() || cy == hi.y();
      g.at(CellIndex(cx, cy)) = ring ? CellState::kOccupied : CellState::kOccluded;
    }
  }
  const RiskScene geodesic_scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_TRUE(phantomPedestrianZone(geodesic_scene).lines.empty());
  sc.options.pedestrian_geodesic_reach = false;
  const RiskScene straight_scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const PedestrianZone straight = phantomPedestrianZone(straight_scene);
  ASSERT_FALSE(straight.lines.empty());  // 2.6-4.4 m from the route: inside the 5 m reach
  for (const PedestrianLine& l : straight.lines) {
    EXPECT_GT(l.route_s_m, 24.0 - 1e-9);
    EXPECT_LT(l.route_s_m, 26.0 + 1e-9);
  }
  // A one-cell door in the wall toward the route opens it again.
  g.at(CellIndex((lo.x() + hi.x()) / 2, hi.y())) = CellState::kVisible;
  sc.options.pedestrian_geodesic_reach = true;
  const RiskScene opened(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_FALSE(phantomPedestrianZone(opened).lines.empty());
}

// Nothing walls a pedestrian in on open ground, whatever the route's angle to the raster: the
// 8-neighbour walk overstates a straight distance by up to 8.2 % (at 22.5 deg), so the reach test
// must not drop the far end of a line the straight walk reaches. Route at 22.5 deg, all occluded.
TEST(PedestrianZone, GeodesicReachKeepsOpenGroundAtAnyAngle) {
  constexpr double kAngle = 22.5 * 3.14159265358979 / 180.0;
  std::vector<Lane> lanes;
  lanes.push_back(test::makeLane(1, {{0, 0}, {60.0 * std::cos(kAngle), 60.0 * std::sin(kAngle)}}));
  test::Scene sc{LaneMap(std::move(lanes)), Route(), VisibilityGrid(), test::egoAt(0, 0, 8.0),
                 RiskOptions()};
  sc.route = Route::build(sc.map, {1});
  sc.grid = VisibilityGrid::filled(test::gridOver(-20, -20, 70, 50), CellState::kOccluded);
  sc.options.pedestrian_geodesic_reach = true;
  const PedestrianZone geo =
      phantomPedestrianZone(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options));
  sc.options.pedestrian_geodesic_reach = false;
  const PedestrianZone straight =
      phantomPedestrianZone(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options));
  ASSERT_EQ(geo.lines.size(), straight.lines.size());
  ASSERT_FALSE(geo.lines.empty());
  for (std::size_t i = 0; i < geo.lines.size(); ++i) {
    ASSERT_EQ(geo.lines[i].runs.size(), straight.lines[i].runs.size()) << "line " << i;
    for (std::size_t k = 0; k < geo.lines[i].runs.size(); ++k) {
      EXPECT_EQ(geo.lines[i].runs[k].u_start_m, straight.lines[i].runs[k].u_start_m);
      EXPECT_EQ(geo.lines[i].runs[k].u_end_m, straight.lines[i].runs[k].u_end_m);
    }
  }
}

// A phantom pedestrian needs room to stand. On 0.25 m cells a 0.5 m footprint always spans
// k = 2 cells: a one-cell-wide hidden strip beside the route (x in [14, 20], 2.75-3 m off it)
// holds none, a 2 x 2-cell pocket (x in [30, 30.5], 2.5-3 m off) does. Without the rule both do.
TEST(PedestrianZone, ANarrowHiddenSliverHoldsNoPedestrian) {
  test::Scene sc = test::streetParkingScene();
  VisibilityGrid& g = sc.grid;
  for (CellState& c : g.cells) {
    c = CellState::kVisible;
  }
  test::fillBox(g, Box{14.0, -3.0, 20.0, -2.76}, CellState::kOccluded);  // one row of centres
  test::fillBox(g, Box{30.0, -3.0, 30.5, -2.5}, CellState::kOccluded);   // 2 x 2 centres
  auto lineRange = [&](double footprint_m) {
    sc.options.pedestrian_footprint_m = footprint_m;
    const PedestrianZone z =
        phantomPedestrianZone(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options));
    std::vector<double> s;
    for (const PedestrianLine& l : z.lines) {
      EXPECT_EQ(l.side, -1);
      s.push_back(l.route_s_m);
    }
    return s;
  };
  const std::vector<double> off = lineRange(0.0);
  // Route s = x + 10; lines every 0.5 m; cells [14, 20) and [30, 30.5) along x.
  EXPECT_EQ(off, (std::vector<double>{24.0, 24.5, 25.0, 25.5, 26.0, 26.5, 27.0, 27.5, 28.0, 28.5,
                                      29.0, 29.5, 40.0}));
  EXPECT_EQ(lineRange(0.25), off);  // k = 1 on 0.25 m cells: every hidden cell fits
  EXPECT_EQ(lineRange(0.5), (std::vector<double>{40.0}));
}

// Transects across a line's step weigh a hidden pocket by its length along the route, not by
// whether the line itself crosses it. Street-parking scene (route s = x + 10, 0.25 m cells, ego
// front at s 12.3), everything seen but two pockets 1-2 m right of the route, uniform across it,
// so that every transect through one has the runs of the line through it and a line's risk is
// its share of the step times that line's: x in [30, 30.75) (s [40, 40.75)) and x in [2, 2.75)
// (s [12, 12.75), straddling the front). One transect per 0.5 m step: lines at s 40 and 40.5
// (1.0 m of route for 0.75 m hidden) and 12.5 (0.5 m for the 0.45 m ahead of the front). Ten:
// shares 0.5 and 1 at 40 and 40.5, and 0.9 at 12.5 (the part of [12.25, 12.75] behind the
// front left out), which sum to the hidden lengths exactly.
TEST(PedestrianZone, TransectsWeighAHiddenPocketByItsLengthAlongTheRoute) {
  test::Scene sc = test::streetParkingScene();
  VisibilityGrid& g = sc.grid;
  for (CellState& c : g.cells) {
    c = CellState::kVisible;
  }
  test::fillBox(g, Box{30.0, -2.0, 30.75, -1.0}, CellState::kOccluded);
  test::fillBox(g, Box{2.0, -2.0, 2.75, -1.0}, CellState::kOccluded);
  const auto zone = [&](double spacing_m) {
    sc.options.pedestrian_transect_spacing_m = spacing_m;
    return phantomPedestrianZone(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options));
  };
  const PedestrianZone one = zone(0.5);
  const PedestrianZone ten = zone(0.05);
  EXPECT_EQ(one.transects_per_line, 1);
  EXPECT_EQ(ten.transects_per_line, 10);
  std::vector<double> s_one;
  for (const PedestrianLine& l : one.lines) {
    s_one.push_back(l.route_s_m);
  }
  ASSERT_EQ(s_one, (std::vector<double>{12.5, 40.0, 40.5}));
  const double r_far = one.lineRisk(*lineAt(one, 40.0), one.reach_m);
  const double r_front = one.lineRisk(*lineAt(one, 12.5), one.reach_m);
  ASSERT_GT(r_far, 0.0);
  EXPECT_NEAR(one.lineRisk(*lineAt(one, 40.5), one.reach_m), r_far, 1e-12);
  // The transects' runs are the line's, weighted by their share.
  for (const PedestrianLine& l : ten.lines) {
    const PedestrianLine* ref = lineAt(one, l.route_s_m);
    ASSERT_NE(ref, nullptr) << "route s " << l.route_s_m;
    ASSERT_EQ(ref->runs.size(), 1U);
    for (const PedestrianRun& run : l.runs) {
      EXPECT_EQ(run.u_start_m, ref->runs[0].u_start_m);
      EXPECT_EQ(run.u_end_m, ref->runs[0].u_end_m);
      EXPECT_NEAR(run.weight, 0.1, 1e-12);
    }
  }
  ASSERT_EQ(ten.lines.size(), 3U);
  EXPECT_EQ(lineAt(ten, 40.0)->runs.size(), 5U);
  EXPECT_EQ(lineAt(ten, 40.5)->runs.size(), 10U);
  EXPECT_EQ(lineAt(ten, 12.5)->runs.size(), 9U);
  const double step = sc.options.route_step_m;
  EXPECT_NEAR(step * (one.lineRisk(*lineAt(one, 40.0), one.reach_m) +
                      one.lineRisk(*lineAt(one, 40.5), one.reach_m)),
              1.0 * r_far, 1e-12);
  EXPECT_NEAR(step * (ten.lineRisk(*lineAt(ten, 40.0), ten.reach_m) +
                      ten.lineRisk(*lineAt(ten, 40.5), ten.reach_m)),
              0.75 * r_far, 1e-12);
  EXPECT_NEAR(step * ten.lineRisk(*lineAt(ten, 12.5), ten.reach_m), 0.45 * r_front, 1e-12);
  // The set-based indicator keeps one transect per line.
  RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_EQ(assessRisk(scene, RiskMethod::kSetBased).ppz.transects_per_line, 1);
}

// The zone starts at the ego's front: a pedestrian who reaches the route beside the body meets
// its side, which no speed limit prevents. Street-parking scene, ego centre at route s = 10 and
// 4.6 m long: front at 12.3, so the first line is at 12.5 (0.5 m step). A hidden strip beside
// the doors (x in [-2, 2], 1-2 m off the route, the lidar's blind ring) gives no line; the same
// strip moved ahead of the bumper (x in [2.5, 4.5]) gives one at every step over it.
TEST(PedestrianZone, StartsAtTheEgoFrontNotBesideItsBody) {
  test::Scene sc = test::streetParkingScene();
  VisibilityGrid& g = sc.grid;
  for (CellState& c : g.cells) {
    c = CellState::kVisible;
  }
  auto lineS = [&]() {
    std::vector<double> s;
    for (const PedestrianLine& l :
         phantomPedestrianZone(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options)).lines) {
      EXPECT_EQ(l.side, -1);
      s.push_back(l.route_s_m);
    }
    return s;
  };
  test::fillBox(g, Box{-2.0, -2.0, 2.0, -1.0}, CellState::kOccluded);
  EXPECT_TRUE(lineS().empty());
  sc.ego.length_m = 0.0;  // a point ego: the strip from its centre on is phantom space
  EXPECT_EQ(lineS(), (std::vector<double>{10.0, 10.5, 11.0, 11.5}));
  sc.ego.length_m = 4.6;
  test::fillBox(g, Box{2.5, -2.0, 4.5, -1.0}, CellState::kOccluded);
  EXPECT_EQ(lineS(), (std::vector<double>{12.5, 13.0, 13.5, 14.0}));
  sc.ego.length_m = std::nan("");
  EXPECT_THROW(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options), InvalidArgument);
}

TEST(PedestrianZone, DisabledByOption) {
  test::Scene sc = test::streetParkingScene();
  sc.options.pedestrians_enabled = false;
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_TRUE(phantomPedestrianZone(scene).lines.empty());
}

}  // namespace
}  // namespace srq::risk
