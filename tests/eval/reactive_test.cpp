#include "srq/eval/reactive.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace srq::eval {
namespace {

// Defaults: max accel 2.5 m/s^2, full braking 8 m/s^2 reached at 30 m/s^3; reactive time margin
// 1 s, stop margin 1 m. Fine steps so that the step-wise integration is close to the analytic one.
constexpr double kFineDt = 1e-3;

// Ramp 0 -> -8 m/s^2 at 30 m/s^3 takes tr = 8/30 s and covers v tr - J tr^3 / 6 at speed
// v - J tr^2 / 2 after it; then v'^2 / (2 * 8) to standstill.
TEST(ReactiveTest, BrakingDistanceMatchesTheJerkRamp) {
  const EgoLimits lim;
  const double tr = 8.0 / 30.0;
  const double v = 10.0;
  const double ramp = v * tr - 30.0 * tr * tr * tr / 6.0;
  const double v1 = v - 0.5 * 30.0 * tr * tr;
  const double expected = ramp + v1 * v1 / 16.0;  // 7.5596 m
  EXPECT_NEAR(brakingDistance({0.0, v, 0.0}, lim, kFineDt), expected, 0.02);
  EXPECT_EQ(brakingDistance({5.0, 0.0, 0.0}, lim, kFineDt), 0.0);
  // Already braking at full strength: no ramp, v^2 / 16.
  EXPECT_NEAR(brakingDistance({0.0, v, -8.0}, lim, kFineDt), v * v / 16.0, 0.02);
}

// From standstill: ramp 0 -> 2.5 m/s^2 in tr = 2.5/30 s (J tr^3 / 6 covered, J tr^2 / 2 gained),
// then constant 2.5 m/s^2 until 10 m are covered.
TEST(ReactiveTest, FullThrottleTimeIsHandComputed) {
  const EgoLimits lim;
  const double tr = 2.5 / 30.0;
  const double s_r = 30.0 * tr * tr * tr / 6.0;
  const double v_r = 0.5 * 30.0 * tr * tr;
  const double tau = (-v_r + std::sqrt(v_r * v_r + 2.0 * 2.5 * (10.0 - s_r))) / 2.5;
  EXPECT_NEAR(timeAtFullThrottle({0.0, 0.0, 0.0}, 10.0, lim, kFineDt, 100.0), tr + tau, 0.01);
  EXPECT_TRUE(std::isinf(timeAtFullThrottle({0.0, 0.0, 0.0}, 10.0, lim, kFineDt, 2.0)));
  EXPECT_EQ(timeAtFullThrottle({12.0, 3.0, 0.0}, 10.0, lim, kFineDt, 1.0), 0.0);
}

// Zone: ego s in [50, 60], agent u in [40, 46].
constexpr ConflictZone kZone{50.0, 60.0, 40.0, 46.0};

TEST(ReactiveTest, NothingToDoWhenTheEgoClearsFirstOrSomeoneHasPassed) {
  const EgoLimits lim;
  const ReactiveOptions opt;
  // Ego out after 60/10 = 6 s, + 1 s margin < agent in after 40/5 = 8 s.
  EXPECT_FALSE(reactiveCommand(kZone, 0.0, 5.0, {0.0, 10.0, 0.0}, opt, lim, 0.02).active);
  // Agent past u_out; ego past s_out.
  EXPECT_FALSE(reactiveCommand(kZone, 47.0, 10.0, {45.0, 10.0, 0.0}, opt, lim, 0.02).active);
  EXPECT_FALSE(reactiveCommand(kZone, 30.0, 10.0, {61.0, 1.0, 0.0}, opt, lim, 0.02).active);
}

TEST(ReactiveTest, StopsBeforeTheZoneWhenItCan) {
  const EgoLimits lim;
  const ReactiveOptions opt;
  // 30 m to the zone at 10 m/s (braking distance ~7.6 m): constant deceleration to stop 1 m
  // before it, 100 / (2 * 29).
  const Reaction r = reactiveCommand(kZone, 30.0, 10.0, {20.0, 10.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(r.active);
  EXPECT_FALSE(r.go);
  EXPECT_NEAR(r.a_mps2, -100.0 / 58.0, 1e-12);
  // Within 5 cm of the stop point: full braking.
  const Reaction close = reactiveCommand(kZone, 30.0, 10.0, {48.96, 1.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(close.active);
  EXPECT_EQ(close.a_mps2, -8.0);
  // Stopped before the zone: hold.
  const Reaction hold = reactiveCommand(kZone, 30.0, 10.0, {45.0, 0.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(hold.active);
  EXPECT_FALSE(hold.go);
  EXPECT_EQ(hold.a_mps2, 0.0);
}

TEST(ReactiveTest, ClearsTheZoneWhenTooCloseToStopAndThereIsTime) {
  const EgoLimits lim;
  const ReactiveOptions opt;
  // 5 m to the zone at 10 m/s: cannot stop (7.6 m). Full throttle covers the 15 m to s_out in
  // ~1.4 s (10 t + 1.25 t^2 = 15), the agent needs 20 / 10 = 2 s to u_in: go.
  const Reaction go = reactiveCommand(kZone, 20.0, 10.0, {45.0, 10.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(go.active);
  EXPECT_TRUE(go.go);
  EXPECT_EQ(go.a_mps2, 2.5);
  // The agent 1 s away: no way out, full braking.
  const Reaction brake = reactiveCommand(kZone, 30.0, 10.0, {45.0, 10.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(brake.active);
  EXPECT_FALSE(brake.go);
  EXPECT_EQ(brake.a_mps2, -8.0);
}

// Stopped 2 m inside the zone with the agent 0.5 s away: pulling out cannot clear the remaining
// 8 m in time (~2.6 s from standstill), so it holds rather than drive into the agent's path.
TEST(ReactiveTest, StoppedInsideTheZoneHoldsUnlessItCanClear) {
  const EgoLimits lim;
  const ReactiveOptions opt;
  const Reaction hold = reactiveCommand(kZone, 35.0, 10.0, {52.0, 0.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(hold.active);
  EXPECT_FALSE(hold.go);
  EXPECT_EQ(hold.a_mps2, 0.0);
  // 1 m from s_out with the agent 1.5 s away (0.9 s needed from standstill): go.
  const Reaction go = reactiveCommand(kZone, 25.0, 10.0, {59.0, 0.0, 0.0}, opt, lim, 0.02);
  EXPECT_TRUE(go.go);
}

}  // namespace
}  // namespace srq::eval
