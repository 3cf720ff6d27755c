// Speed limits and speed profiles across DDS (srq/services/dds/convert_planning.hpp): the
// rebuilt limit profile must evaluate exactly like the original.

#include "srq/services/dds/convert_planning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

template <typename F>
void expectRejected(F&& f, const std::string& field) {
  try {
    f();
    FAIL() << "expected ValidationError naming " << field;
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
        << "message '" << e.what() << "' does not name " << field;
  }
}

// A hand-made base limit: s = 0 1 2 3 4, base = 10 10 5 5 8.
//   entries: road [0,1]@10, [1,2]@10, [2,3]@5, [3,4]@5, [4,4]@8; between samples the smaller
//   neighbour holds, e.g. v(1.5) = min(10, 5) = 5.
planning::SpeedLimitProfile handMadeBase() {
  planning::SpeedLimitProfile p;
  p.s_m = {0, 1, 2, 3, 4};
  p.base_limit_mps = {10, 10, 5, 5, 8};
  p.v_limit_mps = p.base_limit_mps;
  return p;
}

TEST(DdsSpeedLimits, OneRoadEntryPerSampleKeepsTheGrid) {
  SpeedLimitsMessage m = toSpeedLimits(handMadeBase(), 0.5, {2.0, "map"});
  ASSERT_EQ(m.limits.size(), 5U);
  EXPECT_EQ(m.limits[0].reason, "road");
  EXPECT_DOUBLE_EQ(m.limits[1].s_start_m, 1.0);
  EXPECT_DOUBLE_EQ(m.limits[1].s_end_m, 2.0);
  EXPECT_DOUBLE_EQ(m.limits[2].v_max_mps, 5.0);
  EXPECT_DOUBLE_EQ(m.limits[4].s_start_m, 4.0);
  EXPECT_DOUBLE_EQ(m.limits[4].s_end_m, 4.0);
  const StampedLimits back = fromSpeedLimits(m.view());
  EXPECT_DOUBLE_EQ(back.ego_s_m, 0.5);
  EXPECT_DOUBLE_EQ(back.header.stamp_s, 2.0);
  const planning::SpeedLimitProfile orig = handMadeBase();
  EXPECT_EQ(back.limits.s_m, orig.s_m);
  EXPECT_EQ(back.limits.base_limit_mps, orig.base_limit_mps);
  EXPECT_EQ(back.limits.v_limit_mps, orig.v_limit_mps);
  for (double s = -1.0; s <= 5.0; s += 0.25) {
    EXPECT_EQ(back.limits.vLimitAt(s), orig.vLimitAt(s)) << "s = " << s;
  }
  EXPECT_DOUBLE_EQ(back.limits.vLimitAt(1.5), 5.0);
}

// computeSpeedLimits without a route: constant road limit, one risk cluster at s 30..34 and a
// static stop point at 50 m.
//   s:    0 ........ 30 [cluster] 34 ........ 50 (stop) ........ 200
TEST(DdsSpeedLimits, RoundTripOfComputedLimitsIsExact) {
  std::vector<double> s;
  std::vector<double> r;
  for (int k = 0; k <= 120; ++k) {
    s.push_back(0.5 * k);
    r.push_back(s.back() >= 30.0 && s.back() <= 34.0 ? 10.0 : 0.0);
  }
  planning::SpeedLimitOptions opts;
  opts.vehicle.c_th_min =
      1.0;  // r_c = 9 x 10 x 0.5 m = 45 lies between the thresholds: a finite limit
  opts.vehicle.c_th_max = 100.0;
  const planning::SpeedLimitProfile orig = planning::computeSpeedLimits(s, r, 50.0, nullptr, opts);
  ASSERT_FALSE(orig.clusters.empty());
  ASSERT_TRUE(orig.clusters[0].hasLimit());

  SpeedLimitsMessage m = toSpeedLimits(orig, 12.0, {5.0, "map"});
  std::size_t occlusion = 0;
  std::size_t stop = 0;
  for (const SpeedLimitValue& e : m.limits) {
    occlusion += e.reason == "occlusion" ? 1 : 0;
    stop += e.reason == "stop" ? 1 : 0;
    if (e.reason == "occlusion") {
      EXPECT_DOUBLE_EQ(e.risk, orig.clusters[0].total_risk);
      EXPECT_DOUBLE_EQ(e.v_max_mps, orig.clusters[0].v_limit_mps);
    }
  }
  EXPECT_EQ(occlusion, 1U);
  EXPECT_EQ(stop, 1U);

  const StampedLimits back = fromSpeedLimits(m.view());
  EXPECT_EQ(back.limits.s_m, orig.s_m);  // the sample grid crosses unchanged
  EXPECT_EQ(back.limits.v_limit_mps, orig.v_limit_mps);
  ASSERT_TRUE(back.limits.stop_s_m.has_value());
  EXPECT_DOUBLE_EQ(*back.limits.stop_s_m, 50.0);
  for (double q = -3.0; q <= 230.0; q += 0.37) {
    EXPECT_EQ(back.limits.vLimitAt(q), orig.vLimitAt(q)) << "s = " << q;
    EXPECT_EQ(back.limits.minOver(q, q + 4.1), orig.minOver(q, q + 4.1)) << "s = " << q;
  }
}

TEST(DdsSpeedLimits, RejectsBadEntries) {
  auto base = [] { return toSpeedLimits(handMadeBase(), 0.0, {1.0, "map"}); };
  SpeedLimitsMessage m = base();
  m.limits[1].reason = "vibes";
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.limits[1].reason");
  m = base();
  m.limits[0].s_end_m = -1.0;
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.limits[0].s_end_m");
  m = base();
  m.limits[1].s_start_m = 0.0;  // not after sample 0
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.limits[1].s_start_m");
  m = base();
  m.limits[2].v_max_mps = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.limits[2].v_max_mps");
  m = base();
  m.limits.clear();
  expectRejected([&] { fromSpeedLimits(m.view()); }, "has no 'road' entry");
  m = base();
  m.limits.push_back({9.0, 9.0, 0.0, "stop", 0.0});
  m.limits.push_back({12.0, 12.0, 0.0, "stop", 0.0});
  expectRejected([&] { fromSpeedLimits(m.view()); }, "a second 'stop' entry");
  m = base();
  m.limits.push_back({9.0, 9.0, 0.0, "stop", 0.0});
  m.stop_decel_mps2 = 0.0;
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.stop_decel_mps2");
  m = base();
  m.ego_s_m = std::numeric_limits<double>::infinity();
  expectRejected([&] { fromSpeedLimits(m.view()); }, "SpeedLimits.ego_s_m");
}

planning::SpeedProfile smallProfile() {
  planning::SpeedProfile p;
  p.t_s = {0.0, 0.1, 0.2};
  p.s_m = {5.0, 5.5, 6.0};
  p.v_mps = {5.0, 5.0, 5.0};
  p.a_mps2 = {0.0, 0.0, 0.0};
  p.j_mps3 = {0.0, 0.0, 0.0};
  p.summary.status = planning::PlanStatus::kInfeasibleStart;
  p.summary.termination = "CONVERGENCE";
  p.summary.iterations = 7;
  p.summary.final_cost = 1.25;
  p.summary.max_limit_violation_mps = 0.5;
  p.summary.usable = true;
  return p;
}

TEST(DdsSpeedProfile, RoundTripKeepsArraysAndSummary) {
  SpeedProfileMessage m = toSpeedProfile(smallProfile(), {3.0, "map"});
  EXPECT_EQ(m.status, "infeasible_start");
  const planning::SpeedProfile back = fromSpeedProfile(m.view());
  const planning::SpeedProfile in = smallProfile();
  EXPECT_EQ(back.t_s, in.t_s);
  EXPECT_EQ(back.s_m, in.s_m);
  EXPECT_EQ(back.v_mps, in.v_mps);
  EXPECT_EQ(back.summary.status, planning::PlanStatus::kInfeasibleStart);
  EXPECT_EQ(back.summary.termination, "CONVERGENCE");
  EXPECT_EQ(back.summary.iterations, 7);
  EXPECT_DOUBLE_EQ(back.summary.max_limit_violation_mps, 0.5);
  EXPECT_TRUE(back.summary.usable);
}

TEST(DdsSpeedProfile, RejectsRaggedArraysAndUnknownStatus) {
  SpeedProfileMessage m = toSpeedProfile(smallProfile(), {3.0, "map"});
  m.v_mps.pop_back();
  expectRejected([&] { fromSpeedProfile(m.view()); }, "SpeedProfile.v_mps");
  m = toSpeedProfile(smallProfile(), {3.0, "map"});
  m.a_mps2[1] = std::numeric_limits<double>::quiet_NaN();
  expectRejected([&] { fromSpeedProfile(m.view()); }, "SpeedProfile.a_mps2[1]");
  m = toSpeedProfile(smallProfile(), {3.0, "map"});
  m.status = "great";
  expectRejected([&] { fromSpeedProfile(m.view()); }, "SpeedProfile.status");
}

}  // namespace
}  // namespace srq::dds
