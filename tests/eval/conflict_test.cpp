#include "srq/eval/conflict.hpp"

#include <gtest/gtest.h>

#include "test_utils.hpp"

namespace srq::eval {
namespace {

//            agent (northbound, x = 0)
//                 ^
//                 |
//  ego --------->-+------->   route along y = 0, x from -50 to 50 (s = x + 50)
//                 |
// Ego box 4 x 2, agent box 4 x 2. Overlap while |x_ego| <= 1 + 2 = 3 (ego half length + agent
// half width) and |y_agent| <= 1 + 2 = 3.
TEST(ConflictTest, CrossingZoneIsHandComputed) {
  const test::StraightWorld w = test::crossingWorld();
  const auto z =
      computeConflictZone(w.route, BoxSize{4.0, 2.0}, 0.0, w.agent_path, BoxSize{4.0, 2.0}, 0.25);
  ASSERT_TRUE(z);
  // The entry is bisected to 1 mm (from above: the first s with an overlap).
  EXPECT_GE(z->s_in_m, 47.0);
  EXPECT_LT(z->s_in_m, 47.0 + 1e-3);
  EXPECT_NEAR(z->s_out_m, 53.0, 1e-9);
  // Agent path y from -40: u = y + 40.
  EXPECT_NEAR(z->u_in_m, 37.0, 1e-9);
  EXPECT_NEAR(z->u_out_m, 43.0, 1e-9);
}

TEST(ConflictTest, ParallelPathsNeverConflict) {
  const test::StraightWorld w = test::crossingWorld();
  const Polyline parallel({{-50.0, 10.0}, {50.0, 10.0}});
  EXPECT_FALSE(computeConflictZone(w.route, BoxSize{4.0, 2.0}, 0.0, parallel, BoxSize{4.0, 2.0}));
}

// Zone u_mid = 40. The ego needs 3 s to the middle; the agent drives 10 m/s; offset -0.5 s (the
// agent is early): it starts 10 * 2.5 = 25 m before the middle, at u = 15.
TEST(ConflictTest, ReleaseTimedToMeetTheEgo) {
  ConflictZone z{47.0, 53.0, 37.0, 43.0};
  EXPECT_NEAR(releaseArcLength(z, 3.0, 10.0, -0.5), 15.0, 1e-12);
  EXPECT_NEAR(releaseArcLength(z, 3.0, 10.0, 0.0), 10.0, 1e-12);
  // Would have to start before its path: clamped to the start.
  EXPECT_NEAR(releaseArcLength(z, 10.0, 10.0, 0.0), 0.0, 1e-12);
  // Ego already there (negative total time): starts at the middle.
  EXPECT_NEAR(releaseArcLength(z, 0.2, 10.0, -1.0), 40.0, 1e-12);
}

TEST(ConflictTest, TimeToCoverFollowsThePlan) {
  // Constant 5 m/s for 2 s, then the plan ends: 10 m in 2 s, 20 m in 2 + 10/5 = 4 s.
  const std::vector<double> t = {0.0, 1.0, 2.0};
  const std::vector<double> v = {5.0, 5.0, 5.0};
  EXPECT_NEAR(timeToCover(t, v, 0.0, 10.0, 1.0), 2.0, 1e-9);
  EXPECT_NEAR(timeToCover(t, v, 0.0, 20.0, 1.0), 4.0, 1e-9);
  // Starting half-way through the plan.
  EXPECT_NEAR(timeToCover(t, v, 1.0, 5.0, 1.0), 1.0, 1e-9);
  // Linear speed 0 -> 4 m/s over 2 s covers 4 m: 1 m at t with 2 t^2 / 2 = t^2 -> t = 1.
  EXPECT_NEAR(timeToCover({0.0, 2.0}, {0.0, 4.0}, 0.0, 1.0, 1.0), 1.0, 1e-9);
  // A stopped plan: the floor speed holds after its end.
  EXPECT_NEAR(timeToCover({0.0, 2.0}, {0.0, 0.0}, 0.0, 3.0, 1.0), 2.0 + 3.0, 1e-9);
}

}  // namespace
}  // namespace srq::eval
