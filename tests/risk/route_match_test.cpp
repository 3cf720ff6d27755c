#include "srq/risk/route_match.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>

#include "srq/base/errors.hpp"
#include "srq/risk/lane_io.hpp"
#include "srq/risk/route.hpp"

namespace srq {
namespace {

const std::string kDataDir = SRQ_DATA_DIR;

//  lane 1: (0,0)->(20,0); successors 2 (left turn (20,0)->(20,20)) and 3 (straight (20,0)->(40,0))
//  lane 4: (40,0)->(60,0) after 3; lane 5: (0,4)->(60,4), a parallel lane to the left, no links
LaneMap junctionMap() {
  std::vector<Lane> lanes(5);
  lanes[0] = Lane{1, Polyline({{0, 0}, {20, 0}}), 3.5, 13.9, {2, 3}, {}, false};
  lanes[1] = Lane{2, Polyline({{20, 0}, {20, 20}}), 3.5, 13.9, {}, {}, true};
  lanes[2] = Lane{3, Polyline({{20, 0}, {40, 0}}), 3.5, 13.9, {4}, {}, true};
  lanes[3] = Lane{4, Polyline({{40, 0}, {60, 0}}), 3.5, 13.9, {}, {}, false};
  lanes[4] = Lane{5, Polyline({{0, 4}, {60, 4}}), 3.5, 13.9, {}, {}, false};
  return LaneMap(std::move(lanes));
}

RoutePose pose(double t, double x, double y, double yaw) { return RoutePose{t, {x, y}, yaw}; }

TEST(RouteMatch, StraightDriveFollowsSuccessorsAndStopsAtTheMapEnd) {
  const LaneMap map = junctionMap();
  // Poses every 5 m from x = 2 to 52 on y = 0.3 (0.3 m left of the centerline), heading +x.
  std::vector<RoutePose> poses;
  for (int k = 0; k <= 10; ++k) {
    poses.push_back(pose(0.1 * k, 2.0 + 5.0 * k, 0.3, 0.0));
  }
  const RouteMatch m = matchRoute(map, poses);
  EXPECT_EQ(m.lane_ids, (std::vector<LaneId>{1, 3, 4}));
  EXPECT_EQ(m.pose_lane_ids.front(), 1);
  EXPECT_EQ(m.pose_lane_ids[3], 1);  // x = 17
  EXPECT_EQ(m.pose_lane_ids[4], 3);  // x = 22: 2 m past lane 1's end (> end_tolerance_m)
  EXPECT_EQ(m.pose_lane_ids.back(), 4);
  EXPECT_EQ(m.first_driven, 0U);
  EXPECT_EQ(m.last_driven, 2U);
  EXPECT_EQ(m.ahead_note, "lane 4 has no successor (end of the map)");
  EXPECT_NO_THROW((void)Route::build(map, m.lane_ids));
}

TEST(RouteMatch, TurnIsTakenFromTheHeadingAndTheBranchIsReportedAhead) {
  const LaneMap map = junctionMap();
  // Along lane 1, then up the left turn (heading +y).
  const std::vector<RoutePose> poses{pose(0, 10, 0, 0), pose(1, 18, 0, 0), pose(2, 20, 5, 1.5708),
                                     pose(3, 20, 12, 1.5708)};
  const RouteMatch m = matchRoute(map, poses);
  EXPECT_EQ(m.lane_ids, (std::vector<LaneId>{1, 2}));
  EXPECT_EQ(m.pose_lane_ids, (std::vector<LaneId>{1, 1, 2, 2}));

  // Stopping at x = 15 on lane 1: the route stops where lane 1 branches, and says so.
  const RouteMatch stop = matchRoute(map, {pose(0, 5, 0, 0), pose(1, 15, 0, 0)});
  EXPECT_EQ(stop.lane_ids, (std::vector<LaneId>{1}));
  EXPECT_EQ(stop.ahead_note,
            "lane 1 branches (successors 2, 3): the drive does not say which follows");
}

TEST(RouteMatch, SparsePosesAreBridgedThroughSkippedLanes) {
  const LaneMap map = junctionMap();
  // One pose on lane 1, the next already on lane 4: lane 3 lies between.
  const RouteMatch m = matchRoute(map, {pose(0, 10, 0, 0), pose(3, 50, 0, 0)});
  EXPECT_EQ(m.lane_ids, (std::vector<LaneId>{1, 3, 4}));
  EXPECT_EQ(m.pose_lane_ids, (std::vector<LaneId>{1, 4}));
  RouteMatchOptions direct;
  direct.max_bridge_lanes = 0;
  try {
    (void)matchRoute(map, {pose(0, 10, 0, 0), pose(3, 50, 0, 0)}, direct);
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0 (stamp 0.000 s) -> frame 1 (stamp 3.000 s)"),
              std::string::npos)
        << e.what();
  }
}

TEST(RouteMatch, ExtendsBehindTheFirstPoseAlongAUniquePredecessor) {
  const LaneMap map = junctionMap();
  // Start 5 m into lane 4: 5 m < 20 m behind, lane 3 is its only predecessor (20 m more).
  const RouteMatch m = matchRoute(map, {pose(0, 45, 0, 0), pose(1, 50, 0, 0)});
  EXPECT_EQ(m.lane_ids, (std::vector<LaneId>{3, 4}));
  EXPECT_EQ(m.first_driven, 1U);
  EXPECT_EQ(m.last_driven, 1U);
  RouteMatchOptions none;
  none.extend_behind_m = 0.0;
  EXPECT_EQ(matchRoute(map, {pose(0, 45, 0, 0)}, none).lane_ids, (std::vector<LaneId>{4}));
}

TEST(RouteMatch, APoseOffEveryLaneIsAGapNamingFrameAndStamp) {
  const LaneMap map = junctionMap();
  // Frame 2 is 10 m right of lane 1 (on no lane).
  try {
    (void)matchRoute(map, {pose(0, 5, 0, 0), pose(0.5, 8, 0, 0), pose(1.25, 10, -10, 0)});
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("frame 2 (stamp 1.250 s) at (10.00, -10.00) m"), std::string::npos) << msg;
    EXPECT_NE(msg.find("lies on no lane (no lane within"), std::string::npos) << msg;
  }
  // Near a lane but heading against it: the reason names the heading.
  try {
    (void)matchRoute(map, {pose(0, 5, 0, std::numbers::pi)});
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    EXPECT_NE(std::string(e.what()).find("lane 1: heading 180 deg off (at most 45)"),
              std::string::npos)
        << e.what();
  }
}

TEST(RouteMatch, ALaneChangeBreaksTheSuccessorChain) {
  const LaneMap map = junctionMap();
  // From lane 1 (y = 0) to the parallel lane 5 (y = 4): no successor link joins them.
  try {
    (void)matchRoute(map, {pose(0, 5, 0, 0), pose(1, 10, 4, 0)});
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("frame 0 (stamp 0.000 s) -> frame 1 (stamp 1.000 s): no successor chain"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("joins lane(s) 1 to lane(s) 5"), std::string::npos) << msg;
  }
}

TEST(RouteMatch, TwoEquallyGoodLanesAreAmbiguous) {
  // Lanes 2 and 3 are the same geometry after lane 1 (a duplicated lanelet): a drive onto them
  // cannot tell which one it took.
  std::vector<Lane> lanes(3);
  lanes[0] = Lane{1, Polyline({{0, 0}, {20, 0}}), 3.5, 13.9, {2, 3}, {}, false};
  lanes[1] = Lane{2, Polyline({{20, 0}, {40, 0}}), 3.5, 13.9, {}, {}, false};
  lanes[2] = Lane{3, Polyline({{20, 0}, {40, 0}}), 3.5, 13.9, {}, {}, false};
  const LaneMap map(std::move(lanes));
  try {
    (void)matchRoute(map, {pose(0, 10, 0, 0), pose(1, 30, 0, 0)});
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("frame 1 (stamp 1.000 s): lanes 2 and 3 fit the drive equally well"),
              std::string::npos)
        << msg;
  }
  // Staying on lane 1 is not ambiguous: the branch is only reported.
  EXPECT_EQ(matchRoute(map, {pose(0, 10, 0, 0)}).lane_ids, (std::vector<LaneId>{1}));
}

TEST(RouteMatch, RejectsBadInput) {
  const LaneMap map = junctionMap();
  EXPECT_THROW((void)matchRoute(map, {}), RouteError);
  EXPECT_THROW((void)matchRoute(map, {pose(0, NAN, 0, 0)}), RouteError);
  RouteMatchOptions o;
  o.search_radius_m = 0.0;
  EXPECT_THROW((void)matchRoute(map, {pose(0, 5, 0, 0)}, o), InvalidArgument);
  o = RouteMatchOptions{};
  o.extend_ahead_m = -1.0;
  EXPECT_THROW((void)matchRoute(map, {pose(0, 5, 0, 0)}, o), InvalidArgument);
}

// The real Argoverse 2 log: the ego's two sweep poses (sweep_poses_city_SE3_egovehicle.csv) moved
// 1.42 m forward to the vehicle centre, (5225.01, 2384.61) heading -32.5 deg. By hand (srq lanes
// --near 5225.01,2384.61): 0.14 m from lane 38114349, s 6.22 of 7.56 m (the left-turn pocket;
// 38114428 begins 1.34 m ahead, beyond end_tolerance_m); behind it only 38114426 (6.2 m + its
// length >= 20 m); ahead the unique successors 38114428 (intersection), 38114332, 38109824, which
// branches (38114712, 38114672) before 100 m (the whole route is 76.7 m). That is the route the
// bundled sample's manifest names by hand.
TEST(RouteMatch, Av2SweepPosesGiveTheSampleRoute) {
  const LaneMap map =
      loadLaneMap(kDataDir +
                      "/av2_7fab2350/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede_"
                      "___PIT_city_47896.json",
                  LaneMapFormat::kAv2);
  const auto centre = [](double t, double qw, double qx, double qy, double qz, double x, double y) {
    const Eigen::Matrix3d r = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    const Eigen::Vector3d c = Eigen::Vector3d(x, y, 0.0) + r * Eigen::Vector3d(1.42, 0.0, 0.0);
    return RoutePose{t, {c.x(), c.y()}, std::atan2(r(1, 0), r(0, 0))};
  };
  const std::vector<RoutePose> poses{
      centre(315966265.259836, 0.959913855389, -0.00744582713874, -0.0215228021716, -0.279368428561,
             5223.81375744, 2385.37305919),
      centre(315966265.360032, 0.960756410542, -0.00741647918764, -0.0225619593665, -0.276374878433,
             5223.8685546, 2385.33568618)};
  const RouteMatch m = matchRoute(map, poses);
  EXPECT_EQ(m.pose_lane_ids, (std::vector<LaneId>{38114349, 38114349}));
  EXPECT_EQ(m.lane_ids, (std::vector<LaneId>{38114426, 38114349, 38114428, 38114332, 38109824}));
  EXPECT_EQ(m.first_driven, 1U);
  EXPECT_EQ(m.last_driven, 1U);
  EXPECT_EQ(m.ahead_note,
            "lane 38109824 branches (successors 38114712, 38114672): the drive does not say "
            "which follows");
}

// The Lanelet2 Karlsruhe map with a synthetic drive: along the chain 45088 -> 45090 (0.9 m long)
// -> 45092 -> 45094 (45092 branches: 45094 or 45096) -> 42526 -> 45132 -> 45156, picked by hand
// from the map (srq lanes --out-yaml), sampled every 2.5 m, 0.4 m left of the centerline, heading
// 5 deg off. Expected: that chain, 45090 bridged (no pose on it), 45084 prepended (the only
// predecessor of 45088; the drive starts 5 m into 45088), nothing appended (45156 runs 173 m past
// the last pose).
TEST(RouteMatch, Lanelet2SyntheticDriveThroughABranch) {
  const LaneMap map =
      loadLaneMap(kDataDir + "/lanelet2/mapping_example.osm", LaneMapFormat::kLanelet2);
  const std::vector<LaneId> chain{45088, 45090, 45092, 45094, 42526, 45132, 45156};
  const Route driven = Route::build(map, chain);
  const double s_end = driven.laneStarts_m()[6] + 20.0;
  std::vector<RoutePose> poses;
  int k = 0;
  for (double s = 5.0; s <= s_end; s += 2.5, ++k) {
    const double h = driven.path().headingAt(s);
    const Position2d p = driven.path().pointAt(s) + 0.4 * Position2d(-std::sin(h), std::cos(h));
    poses.push_back(RoutePose{0.1 * k, p, h + 5.0 * std::numbers::pi / 180.0});
  }
  const RouteMatch m = matchRoute(map, poses);
  EXPECT_EQ(m.lane_ids,
            (std::vector<LaneId>{45084, 45088, 45090, 45092, 45094, 42526, 45132, 45156}));
  EXPECT_EQ(m.pose_lane_ids.front(), 45088);
  EXPECT_EQ(m.pose_lane_ids.back(), 45156);
  EXPECT_EQ(m.first_driven, 1U);
  EXPECT_EQ(m.last_driven, 7U);
  EXPECT_EQ(m.ahead_note, "");
  EXPECT_NO_THROW((void)Route::build(map, m.lane_ids));

  // The same drive with a 2 m sidestep at pose 20 (off the lane's half width + margin): a gap.
  std::vector<RoutePose> off = poses;
  const double h = off[20].yaw_rad;
  off[20].position_m += 4.0 * Position2d(std::sin(h), -std::cos(h));
  try {
    (void)matchRoute(map, off);
    FAIL() << "expected RouteError";
  } catch (const RouteError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 20 (stamp 2.000 s)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace srq
