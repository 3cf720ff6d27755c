#include "srq/eval/ego_dynamics.hpp"

#include <gtest/gtest.h>

namespace srq::eval {
namespace {

TEST(EgoDynamicsTest, JerkLimitsTheAccelerationChange) {
  // From a = 0, commanding -8 with jerk 30 m/s^3 over 0.02 s: a = -0.6.
  const EgoKinematics x = stepEgo({0.0, 10.0, 0.0}, -8.0, 30.0, 8.0, 2.5, 0.02);
  EXPECT_NEAR(x.a_mps2, -0.6, 1e-12);
  EXPECT_NEAR(x.v_mps, 10.0 - 0.6 * 0.02, 1e-12);
  EXPECT_NEAR(x.s_m, 10.0 * 0.02 - 0.5 * 0.6 * 0.02 * 0.02, 1e-12);
}

TEST(EgoDynamicsTest, AccelerationClampedToLimits) {
  EgoKinematics x{0.0, 10.0, -7.9};
  x = stepEgo(x, -20.0, 1000.0, 8.0, 2.5, 0.02);
  EXPECT_NEAR(x.a_mps2, -8.0, 1e-12);
  x = stepEgo({0.0, 5.0, 2.4}, 10.0, 1000.0, 8.0, 2.5, 0.02);
  EXPECT_NEAR(x.a_mps2, 2.5, 1e-12);
}

TEST(EgoDynamicsTest, StopsWithoutReversing) {
  // 0.1 m/s at -8 m/s^2 stops after 0.0125 s, having covered v^2 / (2 a) = 0.000625 m.
  const EgoKinematics x = stepEgo({5.0, 0.1, -8.0}, -8.0, 30.0, 8.0, 2.5, 0.02);
  EXPECT_EQ(x.v_mps, 0.0);
  EXPECT_NEAR(x.s_m, 5.0 + 0.000625, 1e-12);
  // Stopped and told to brake: stays put with a = 0.
  const EgoKinematics y = stepEgo(x, -3.0, 30.0, 8.0, 2.5, 0.02);
  EXPECT_EQ(y.v_mps, 0.0);
  EXPECT_EQ(y.a_mps2, 0.0);
  EXPECT_EQ(y.s_m, x.s_m);
}

TEST(EgoDynamicsTest, StartsFromStandstill) {
  // Brake released at once, then the jerk bound: a = 6 * 0.1 = 0.6 after one 0.1 s step.
  const EgoKinematics x = stepEgo({0.0, 0.0, -2.0}, 2.0, 6.0, 8.0, 2.5, 0.1);
  EXPECT_NEAR(x.a_mps2, 0.6, 1e-12);
  EXPECT_NEAR(x.v_mps, 0.06, 1e-12);
}

}  // namespace
}  // namespace srq::eval
