// Intersecting nodes and their classification (paper IV-A).
#include "srq/risk/nodes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "risk/test_utils.hpp"
#include "srq/base/errors.hpp"

namespace srq::risk {
namespace {

using test::Box;

std::vector<IntersectingNode> nodesOn(const std::vector<IntersectingNode>& all, LaneId lane) {
  std::vector<IntersectingNode> out;
  for (const auto& n : all) {
    if (n.lane_id == lane) {
      out.push_back(n);
    }
  }
  return out;
}

// T-junction (diagram in test_utils.hpp): the side lane leaves the shadow at y = 3.5.
TEST(Nodes, TJunctionHasOneRelevantDynamicNodeOnTheSideLane) {
  test::Scene sc = test::tJunctionScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const auto nodes = findNodes(scene);
  ASSERT_EQ(nodes.size(), 1U);
  const IntersectingNode& n = nodes[0];
  EXPECT_EQ(n.lane_id, 2);
  EXPECT_EQ(n.transition, NodeTransition::kOccludedToVisible);
  // Cells at x = 20.125: ray to (20.125, y) misses the corner (17, 3) for y < 3.55, so the first
  // visible cell row ends at y = 3.5 -> lane 2 s = 30 - 3.5.
  EXPECT_NEAR(n.lane_s_m, 26.5, 0.03);
  EXPECT_NEAR(n.position_m.x(), 20.0, 1e-9);
  EXPECT_NEAR(n.position_m.y(), 3.5, 0.03);
  EXPECT_NEAR(n.route_s_m, 30.0, 1e-6);  // route starts at x = -10
  EXPECT_NEAR(n.route_d_m, 3.5, 0.03);
  EXPECT_FALSE(n.is_static);  // outside the route corridor
  EXPECT_TRUE(n.is_relevant);
  ASSERT_TRUE(n.conflict_distance_m.has_value());
  // Enters the route lane (|d| <= 1.75) 1.75 m further down.
  EXPECT_NEAR(*n.conflict_distance_m, 1.75, 0.04);
  EXPECT_NEAR(*n.conflict_route_s_m, 30.0, 0.01);
}

// Side lane flowing away (diagram in test_utils.hpp).
TEST(Nodes, SideLaneFlowingAwayIsIrrelevant) {
  test::Scene sc = test::sideLaneAwayScene();
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const auto nodes = nodesOn(findNodes(scene), 2);
  ASSERT_EQ(nodes.size(), 1U);
  EXPECT_EQ(nodes[0].transition, NodeTransition::kVisibleToOccluded);
  EXPECT_NEAR(nodes[0].position_m.y(), 3.5, 0.03);
  EXPECT_FALSE(nodes[0].is_relevant);
  EXPECT_FALSE(nodes[0].is_static);
  EXPECT_FALSE(nodes[0].conflict_route_s_m.has_value());
}

// Lead vehicle (diagram in test_utils.hpp): the road bends out of the truck's shadow.
TEST(Nodes, LeadVehicleGivesAStaticNodeInsideTheEgoFrs) {
  test::Scene sc = test::leadVehicleScene(8.0);
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_NEAR(scene.egoRouteS_m(), 10.0, 1e-9);
  EXPECT_NEAR(scene.egoReach_m(), 8.0 * 3.0 + 0.5 * 2.0 * 9.0, 1e-9);
  const auto nodes = findNodes(scene);
  ASSERT_EQ(nodes.size(), 1U);
  const IntersectingNode& n = nodes[0];
  EXPECT_EQ(n.lane_id, 2);
  EXPECT_EQ(n.transition, NodeTransition::kOccludedToVisible);
  // Shadow |y| <= x / 5 meets (20 + t, t) at t = 5: lane s = 5 sqrt(2); cells quantise by 0.25 m.
  EXPECT_NEAR(n.lane_s_m, 5.0 * std::sqrt(2.0), 0.4);
  EXPECT_NEAR(n.route_s_m, 30.0 + n.lane_s_m, 1e-6);
  EXPECT_TRUE(n.is_static);
  EXPECT_TRUE(n.is_relevant);
  EXPECT_NEAR(*n.conflict_distance_m, 0.0, 1e-12);
}

TEST(Nodes, StaticNeedsTheEgoToReachItWithinTPred) {
  // Ego standing still: FRS = 0.5 * 2 * 9 = 9 m < 27 m to the node, so the node is dynamic.
  test::Scene sc = test::leadVehicleScene(0.0);
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  const auto nodes = findNodes(scene);
  ASSERT_EQ(nodes.size(), 1U);
  EXPECT_FALSE(nodes[0].is_static);
  EXPECT_TRUE(nodes[0].is_relevant);  // still on the route ahead
}

// A straight route lane with two hidden stretches (3 m: room for a stopped car), all inside the
// ego's FRS:
//
//   visible  [10..13 occluded]  visible  [20..23 occluded]  visible
//   E=====================================================>  lane 1 (-10,0)->(50,0)
//
// Four static nodes; only the first one along the route is relevant (paper IV-A-3).
TEST(Nodes, OnlyTheFirstStaticNodeIsRelevant) {
  LaneMap map({test::makeLane(1, {{-10, 0}, {50, 0}})});
  const Route route = Route::build(map, {1});
  VisibilityGrid grid =
      VisibilityGrid::filled(test::gridOver(-15, -10, 55, 10), CellState::kVisible);
  test::fillBox(grid, Box{10, -3, 13, 3}, CellState::kOccluded);
  test::fillBox(grid, Box{20, -3, 23, 3}, CellState::kOccluded);
  RiskOptions opt;
  const RiskScene scene(map, route, grid, test::egoAt(0, 0, 10.0), opt);
  const auto nodes = findNodes(scene);
  ASSERT_EQ(nodes.size(), 4U);
  int relevant = 0;
  for (const auto& n : nodes) {
    EXPECT_TRUE(n.is_static);
    relevant += n.is_relevant ? 1 : 0;
    if (n.is_relevant) {
      EXPECT_NEAR(n.position_m.x(), 10.0, 0.03);
      EXPECT_EQ(n.transition, NodeTransition::kVisibleToOccluded);
    }
  }
  EXPECT_EQ(relevant, 1);
}

// A straight route lane (ego at x = 0, 10 m/s: FRS 39 m) with a 1 m sliver of shadow and a 3 m
// one, as the lidar's blind ring beside the ego leaves on lanes leaving the ego's body:
//
//   E=====[10..11 occluded]=====[16..19 occluded]=====>   lane 1 (-10,0)->(50,0)
//
// No car fits in the sliver (it would stand on VISIBLE centreline, where it would have been
// seen), so its two nodes stay dynamic and the first static node is at x = 16 (route s 26); with
// the rule off (0 m) it is the sliver's entry at x = 10 (route s 20).
TEST(Nodes, StaticNodeNeedsRoomForAStoppedCar) {
  LaneMap map({test::makeLane(1, {{-10, 0}, {50, 0}})});
  const Route route = Route::build(map, {1});
  VisibilityGrid grid =
      VisibilityGrid::filled(test::gridOver(-15, -10, 55, 10), CellState::kVisible);
  test::fillBox(grid, Box{10, -3, 11, 3}, CellState::kOccluded);
  test::fillBox(grid, Box{16, -3, 19, 3}, CellState::kOccluded);
  RiskOptions opt;
  EXPECT_DOUBLE_EQ(opt.static_min_hidden_length_m, 2.5);
  auto firstStatic = [&](const RiskOptions& o) -> std::optional<IntersectingNode> {
    const RiskScene scene(map, route, grid, test::egoAt(0, 0, 10.0), o);
    const auto nodes = findNodes(scene);
    EXPECT_EQ(nodes.size(), 4U);
    for (const auto& n : nodes) {
      if (n.is_static && n.is_relevant) {
        return n;
      }
    }
    return std::nullopt;
  };
  const auto with_rule = firstStatic(opt);
  ASSERT_TRUE(with_rule.has_value());
  EXPECT_NEAR(with_rule->position_m.x(), 16.0, 0.03);
  EXPECT_NEAR(with_rule->route_s_m, 26.0, 0.03);
  EXPECT_EQ(with_rule->transition, NodeTransition::kVisibleToOccluded);
  {
    const RiskScene scene(map, route, grid, test::egoAt(0, 0, 10.0), opt);
    for (const auto& n : findNodes(scene)) {
      if (n.position_m.x() < 12.0) {
        EXPECT_FALSE(n.is_static) << "sliver node at x = " << n.position_m.x();
      }
    }
  }
  opt.static_min_hidden_length_m = 0.0;
  const auto without_rule = firstStatic(opt);
  ASSERT_TRUE(without_rule.has_value());
  EXPECT_NEAR(without_rule->route_s_m, 20.0, 0.03);
  // 3 m of room is enough, 3.2 m is not: the 16..19 stretch is measured to a tenth of a cell.
  opt.static_min_hidden_length_m = 3.2;
  EXPECT_FALSE(firstStatic(opt).has_value());
}

// A short shadow that reaches the end of its lane goes on in the next lane: kept static (the
// stretch is not measured past the lane's end, so the rule cannot drop a node there).
//
//   E======[11..12 occluded | 12..12.5 occluded]=====>   lane 1 (-10,0)->(12,0), lane 3 ->(50,0)
TEST(Nodes, ShortShadowAtTheLaneEndStaysStatic) {
  LaneMap map({test::makeLane(1, {{-10, 0}, {12, 0}}, {3}), test::makeLane(3, {{12, 0}, {50, 0}})});
  const Route route = Route::build(map, {1, 3});
  VisibilityGrid grid =
      VisibilityGrid::filled(test::gridOver(-15, -10, 55, 10), CellState::kVisible);
  test::fillBox(grid, Box{11, -3, 12.5, 3}, CellState::kOccluded);
  RiskOptions opt;
  const RiskScene scene(map, route, grid, test::egoAt(0, 0, 10.0), opt);
  const auto nodes = findNodes(scene);
  std::optional<IntersectingNode> first;
  for (const auto& n : nodes) {
    if (n.is_static && n.is_relevant) {
      first = n;
    }
  }
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->lane_id, 1);
  EXPECT_NEAR(first->route_s_m, 21.0, 0.03);
}

// A parked car right beside the centerline where it enters a shadow:
//
//        [car y 0.3..1.5, x 9.5..10.5]
//   E============|=========>   visible x < 10, occluded x >= 10
//
// The node at x = 10 is 0.3 m from the car: excluded with a 0.5 m clearance, kept with 0.
TEST(Nodes, NodesTooCloseToOtherVehiclesAreExcluded) {
  LaneMap map({test::makeLane(1, {{-10, 0}, {50, 0}})});
  const Route route = Route::build(map, {1});
  VisibilityGrid grid =
      VisibilityGrid::filled(test::gridOver(-15, -10, 55, 25), CellState::kVisible);
  test::fillBox(grid, Box{10, -3, 55, 3}, CellState::kOccluded);
  test::fillBox(grid, Box{9.5, 0.3, 10.5, 1.5}, CellState::kOccupied);
  RiskOptions opt;
  opt.node_clearance_m = 0.5;
  {
    const RiskScene scene(map, route, grid, test::egoAt(0, 0, 5.0), opt);
    EXPECT_TRUE(nodesOn(findNodes(scene), 1).empty());
  }
  opt.node_clearance_m = 0.0;
  {
    const RiskScene scene(map, route, grid, test::egoAt(0, 0, 5.0), opt);
    const auto n = nodesOn(findNodes(scene), 1);
    ASSERT_EQ(n.size(), 1U);
    EXPECT_NEAR(n[0].position_m.x(), 10.0, 0.03);
  }
}

TEST(Nodes, NodesOnlyOnLanesWithinTheSearchRadius) {
  test::Scene sc = test::tJunctionScene();
  sc.options.search_radius_m = 15.0;  // lane 2 is 20 m from the ego
  const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
  EXPECT_TRUE(findNodes(scene).empty());
}

TEST(Nodes, EveryNodeSitsOnAVisibleOccludedBoundaryOfItsCenterline) {
  for (const test::Scene& sc :
       {test::tJunctionScene(), test::leadVehicleScene(), test::sideLaneAwayScene()}) {
    const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
    for (const auto& n : findNodes(scene)) {
      const Lane& lane = sc.map.at(n.lane_id);
      EXPECT_LT(lane.centerline.distanceTo(n.position_m), 1e-6);
      const double h = sc.grid.geometry.resolution_m;
      const CellState before = sc.grid.stateAt(lane.centerline.pointAt(n.lane_s_m - 0.25 * h));
      const CellState after = sc.grid.stateAt(lane.centerline.pointAt(n.lane_s_m + 0.25 * h));
      const bool o_to_v = before == CellState::kOccluded && after == CellState::kVisible;
      const bool v_to_o = before == CellState::kVisible && after == CellState::kOccluded;
      EXPECT_TRUE(n.transition == NodeTransition::kOccludedToVisible ? o_to_v : v_to_o);
    }
  }
}

TEST(RiskScene, RejectsInvalidOptionsNamingTheField) {
  test::Scene sc = test::tJunctionScene();
  sc.options.t_pred_s = -1.0;
  try {
    const RiskScene scene(sc.map, sc.route, sc.grid, sc.ego, sc.options);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("t_pred_s"), std::string::npos);
  }
  sc.options = RiskOptions();
  sc.grid.cells.pop_back();
  EXPECT_THROW(RiskScene(sc.map, sc.route, sc.grid, sc.ego, sc.options), InvalidArgument);
}

}  // namespace
}  // namespace srq::risk
