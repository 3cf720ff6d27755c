#include "srq/risk/route.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"

namespace srq {
namespace {

//  lane 1: (0,0)->(10,0), lane 2: (10,0)->(10,20) (left turn), lane 3: (10,0)->(30,0) (straight)
//  lane 4: (50,50)->(60,50), unconnected
LaneMap makeMap() {
  std::vector<Lane> lanes(4);
  lanes[0] = Lane{1, Polyline({{0, 0}, {10, 0}}), 3.0, 10.0, {2, 3}, {}, false};
  lanes[1] = Lane{2, Polyline({{10, 0}, {10, 20}}), 4.0, 8.0, {}, {}, true};
  lanes[2] = Lane{3, Polyline({{10, 0}, {30, 0}}), 3.5, 12.0, {}, {}, false};
  lanes[3] = Lane{4, Polyline({{50, 50}, {60, 50}}), 3.5, 12.0, {}, {}, false};
  return LaneMap(std::move(lanes));
}

TEST(LaneMap, LinksAreMadeMutual) {
  const LaneMap map = makeMap();
  ASSERT_NE(map.find(2), nullptr);
  EXPECT_EQ(map.find(2)->predecessors, std::vector<LaneId>{1});
  EXPECT_EQ(map.find(99), nullptr);
  EXPECT_THROW((void)map.at(99), ValidationError);
}

TEST(LaneMap, FingerprintFollowsTheFinalLinksAndGeometry) {
  const LaneMap map = makeMap();
  const LaneMap copy = map;
  EXPECT_EQ(copy.fingerprint(), map.fingerprint());
  EXPECT_NE(LaneMap().fingerprint(), map.fingerprint());
  // The same links given from the other end: made mutual, the maps are the same.
  std::vector<Lane> from_preds = makeMap().lanes();
  from_preds[0].successors.clear();
  from_preds[1].predecessors = {1};
  from_preds[2].predecessors = {1};
  EXPECT_EQ(LaneMap(from_preds).fingerprint(), map.fingerprint());
  // One link less, one end point 1 cm off, one vertex more on the same line: other maps.
  std::vector<Lane> fewer_links = makeMap().lanes();
  fewer_links[0].successors = {2};
  fewer_links[2].predecessors.clear();
  EXPECT_NE(LaneMap(fewer_links).fingerprint(), map.fingerprint());
  std::vector<Lane> moved = makeMap().lanes();
  moved[3].centerline = Polyline({{50, 50}, {60, 50.01}});
  EXPECT_NE(LaneMap(moved).fingerprint(), map.fingerprint());
  std::vector<Lane> split = makeMap().lanes();
  split[2].centerline = Polyline({{10, 0}, {20, 0}, {30, 0}});
  EXPECT_NE(LaneMap(split).fingerprint(), map.fingerprint());
}

TEST(LaneMap, LanesNearSortsByDistance) {
  const LaneMap map = makeMap();
  const auto near = map.lanesNear({9.0, 1.0}, 1.5);
  ASSERT_EQ(near.size(), 3U);
  EXPECT_EQ(near[0], 1);  // 1.0 m from lane 1 and lane 3, 1.0 m from lane 2: ties by id order
  EXPECT_TRUE(map.lanesNear({40.0, 40.0}, 1.0).empty());
}

// The spatial index returns exactly what a scan of every lane returns, on a real city map (AV2,
// coordinates in the thousands of metres) at query radii from below one bucket to many.
TEST(LaneMap, LanesNearMatchesALinearScanOnARealMap) {
  const LaneMap map = loadAv2MapJson(
      std::string(SRQ_DATA_DIR) +
      "/av2_7fab2350/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json");
  ASSERT_GT(map.size(), 50U);
  Position2d lo = map.lanes().front().centerline.points().front();
  Position2d hi = lo;
  for (const Lane& lane : map.lanes()) {
    for (const Position2d& q : lane.centerline.points()) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(lo.x() - 30.0, hi.x() + 30.0);
  std::uniform_real_distribution<double> uy(lo.y() - 30.0, hi.y() + 30.0);
  std::uniform_real_distribution<double> ur(0.0, 90.0);
  std::size_t nonempty = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Position2d p(ux(rng), uy(rng));
    const double radius = ur(rng);
    std::vector<std::pair<double, LaneId>> expected;
    for (const Lane& lane : map.lanes()) {
      const double d = lane.centerline.distanceTo(p);
      if (d <= radius) {
        expected.emplace_back(d, lane.id);
      }
    }
    std::sort(expected.begin(), expected.end());
    std::vector<LaneId> expected_ids;
    for (const auto& e : expected) {
      expected_ids.push_back(e.second);
    }
    ASSERT_EQ(map.lanesNear(p, radius), expected_ids)
        << "p = " << p.transpose() << ", r = " << radius;
    nonempty += expected_ids.empty() ? 0 : 1;
  }
  EXPECT_GT(nonempty, 100U);  // the queries really hit lanes
  EXPECT_TRUE(map.lanesNear(lo, -1.0).empty());
}

// Fuzz-style inputs (fuzz_lanes_yaml feeds such files): a lane map file with one far-off point
// made the spatial index loop over every bucket of a 1e9 m box (a hang), and a point at 1e300 m
// turned into an out-of-range int64 bucket index (UBSan). Such lanes stay out of the buckets and
// are a candidate of every query, so lanesNear still finds them.
TEST(LaneMap, FarOffPointsDoNotBlowUpTheIndex) {
  std::vector<Lane> lanes(3);
  lanes[0] = Lane{1, Polyline({{0, 0}, {10, 0}}), 3.0, 10.0, {}, {}, false};
  lanes[1] = Lane{2, Polyline({{0, 0}, {1e9, 1e9}}), 3.0, 10.0, {}, {}, false};
  lanes[2] = Lane{3, Polyline({{1e300, 0}, {1e300, 1e3}}), 3.0, 10.0, {}, {}, false};
  const LaneMap map(std::move(lanes), "far.yaml");
  EXPECT_EQ(map.lanesNear({5.0, 1.0}, 2.0), (std::vector<LaneId>{1}));  // lane 2 is 2.8 m off
  EXPECT_EQ(map.lanesNear({5e8, 5e8}, 1.0), (std::vector<LaneId>{2}));
  EXPECT_EQ(map.lanesNear({1e300, 500.0}, 1.0), (std::vector<LaneId>{3}));
}

TEST(LaneMap, RejectsInvalidLanes) {
  std::vector<Lane> dangling{Lane{1, Polyline({{0, 0}, {1, 0}}), 3.0, 10.0, {7}, {}, false}};
  EXPECT_THROW(LaneMap(dangling, "x.yaml"), ValidationError);
  std::vector<Lane> narrow{Lane{1, Polyline({{0, 0}, {1, 0}}), 0.0, 10.0, {}, {}, false}};
  EXPECT_THROW(LaneMap(narrow, "x.yaml"), ValidationError);
  std::vector<Lane> dup(2, Lane{1, Polyline({{0, 0}, {1, 0}}), 3.0, 10.0, {}, {}, false});
  try {
    LaneMap m(dup, "dup.yaml");
    FAIL() << "duplicate id accepted";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("lane 1"), std::string::npos);
  }
}

TEST(Route, ConcatenatesConnectedLanes) {
  const LaneMap map = makeMap();
  const Route r = Route::build(map, {1, 2});
  EXPECT_NEAR(r.length_m(), 30.0, 1e-9);
  EXPECT_EQ(r.path().points().size(), 3U);  // the shared join point is not repeated
  ASSERT_EQ(r.laneStarts_m().size(), 3U);
  EXPECT_NEAR(r.laneStarts_m()[1], 10.0, 1e-9);
  EXPECT_EQ(r.laneIndexAt(5.0), 0U);
  EXPECT_EQ(r.laneIndexAt(12.0), 1U);
  EXPECT_DOUBLE_EQ(r.widthAt(12.0), 4.0);
  EXPECT_DOUBLE_EQ(r.speedLimitAt(3.0), 10.0);
  const FrenetPoint ego = r.projectEgo({4.0, -0.5});
  EXPECT_NEAR(ego.s_m, 4.0, 1e-9);
  EXPECT_NEAR(ego.d_m, -0.5, 1e-9);
  const FrenetPoint on_second = r.projectEgo({11.0, 15.0});
  EXPECT_NEAR(on_second.s_m, 25.0, 1e-9);
  EXPECT_NEAR(on_second.d_m, -1.0, 1e-9);
}

TEST(Route, DisconnectedLanesAreARouteError) {
  const LaneMap map = makeMap();
  EXPECT_THROW(Route::build(map, {1, 4}), RouteError);
  EXPECT_THROW(Route::build(map, {2, 3}), RouteError);
  EXPECT_THROW(Route::build(map, {1, 42}), RouteError);
  EXPECT_THROW(Route::build(map, {}), RouteError);
  try {
    (void)Route::build(map, {1, 4});
  } catch (const RouteError& e) {
    EXPECT_NE(std::string(e.what()).find("lane 4"), std::string::npos);
  }
}

}  // namespace
}  // namespace srq
