// markOcclusionLimits (eval/include/srq/eval/method.hpp): what the freeze and graded-share
// metrics read from a frame's limits, on hand-made limits without a route (road 13.89 m/s).
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "srq/eval/method.hpp"

namespace srq::eval {
namespace {

// Vehicle risk r on s [20, 24] (r_c = 9 x 0.5 x r) under the law 1 / 10 / 8 / 2 m/s.
planning::SpeedLimitProfile limitsWith(double r, std::optional<double> stop_s,
                                       const planning::SpeedLimitOptions& o) {
  std::vector<double> s;
  std::vector<double> v;
  for (int k = 0; k <= 200; ++k) {
    s.push_back(0.5 * k);
    v.push_back(s.back() >= 20.0 && s.back() <= 24.0 ? r : 0.0);
  }
  return planning::computeSpeedLimits(s, v, stop_s, nullptr, o);
}

planning::SpeedLimitOptions law() {
  planning::SpeedLimitOptions o;
  o.vehicle = {1.0, 10.0, 8.0, 2.0};
  return o;
}

TEST(MarkOcclusionLimits, GradedWhenTheClusterLimitIsStrictlyInsideTheLaw) {
  const auto o = law();
  // r = 1: r_c 4.5 -> 8 - 6 / 9 x 3.5 = 5.67 m/s, graded; in force from 20 - (5.67 + 2) on.
  const auto graded = limitsWith(1.0, std::nullopt, o);
  FramePlan p;
  markOcclusionLimits(graded, 21.0, 0.0, o, p);
  EXPECT_TRUE(p.cluster_limited);
  EXPECT_TRUE(p.cluster_graded);
  EXPECT_TRUE(p.occlusion_binding);  // 5.67 < road 13.89
  // r = 10: r_c 45 > c_th_max -> v_occ_min 2 m/s: limited, not graded.
  const auto saturated = limitsWith(10.0, std::nullopt, o);
  FramePlan q;
  markOcclusionLimits(saturated, 21.0, 0.0, o, q);
  EXPECT_TRUE(q.cluster_limited);
  EXPECT_FALSE(q.cluster_graded);
  // Approaching at 5 m/s from 9 m: the limit from p_c 22 - (2 + 2) = 18 m is within 5 + 5 m.
  FramePlan approach;
  markOcclusionLimits(saturated, 9.0, 5.0, o, approach);
  EXPECT_TRUE(approach.cluster_limited);
  FramePlan early;
  markOcclusionLimits(saturated, 9.0, 0.0, o, early);  // standing: only 5 m ahead
  EXPECT_FALSE(early.cluster_limited);
  // Past the cluster (s 30 > s_end 24): nothing holds.
  FramePlan after;
  markOcclusionLimits(saturated, 30.0, 0.0, o, after);
  EXPECT_FALSE(after.cluster_limited);
  EXPECT_FALSE(after.occlusion_binding);
}

TEST(MarkOcclusionLimits, StopPointAheadHoldsAStandingEgo) {
  const auto o = law();  // stop margin 2 m
  // No risk; the static phantom's stop point at 100 m: a standing ego at 97.5 m (stop curve 0
  // from 98 m on) is held by it, a standing ego at 10 m is not (over [10, 15] the stop curve is
  // >= sqrt(2 x 2 x 83) = 18.2 m/s, the road's 13.89 m/s binds).
  const auto lim = limitsWith(0.0, 100.0, o);
  FramePlan held;
  markOcclusionLimits(lim, 97.5, 0.0, o, held);
  EXPECT_TRUE(held.occlusion_binding);
  EXPECT_FALSE(held.cluster_limited);
  FramePlan free;
  markOcclusionLimits(lim, 10.0, 0.0, o, free);
  EXPECT_FALSE(free.occlusion_binding);
}

}  // namespace
}  // namespace srq::eval
