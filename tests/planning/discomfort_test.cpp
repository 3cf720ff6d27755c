// Tests for planning/include/srq/planning/discomfort.hpp (paper, Evaluation: discomfort score).
#include "srq/planning/discomfort.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "srq/base/errors.hpp"

namespace srq::planning {
namespace {

TEST(DiscomfortScore, ConstantAccelerationAboveThreshold) {
  // |a| = 5 for 2 s, a_th = 4: (1/T) * integral (5 - 4) dt = 1.
  EXPECT_DOUBLE_EQ(discomfortScore({0.0, 1.0, 2.0}, {-5.0, -5.0, -5.0}), 1.0);
}

TEST(DiscomfortScore, BelowThresholdIsZero) {
  EXPECT_DOUBLE_EQ(discomfortScore({0.0, 1.0, 2.0}, {3.9, -3.9, 0.0}), 0.0);
}

TEST(DiscomfortScore, TriangleHandComputed) {
  //  a: 0 -> 6 -> 0 over [0, 2] s. |a| > 4 for t in (2/3, 4/3): two triangles of height 2 and
  //  base 1/3 each: area 2 * (2 * 1/3 / 2) = 2/3; divided by T = 2: 1/3.
  EXPECT_NEAR(discomfortScore({0.0, 1.0, 2.0}, {0.0, 6.0, 0.0}), 1.0 / 3.0, 1e-12);
}

TEST(DiscomfortScore, SignChangeInsideASegment) {
  //  a: -6 -> +6 over [0, 1] s: |a| > 4 for t < 1/6 and t > 5/6, two triangles of height 2,
  //  base 1/6: area 2 * (2 * 1/6 / 2) = 1/3; T = 1.
  EXPECT_NEAR(discomfortScore({0.0, 1.0}, {-6.0, 6.0}), 1.0 / 3.0, 1e-12);
}

TEST(DiscomfortScore, CustomThresholdAndUnevenSampling) {
  //  a = 3 on [0, 0.5], then 3 -> 1 on [0.5, 3]; a_th = 2: above for 0.5 s at height 1 (0.5)
  //  plus a triangle from t = 0.5 to 0.5 + 2.5 / 2 with height 1: 0.625. T = 3.
  EXPECT_NEAR(discomfortScore({0.0, 0.5, 3.0}, {3.0, 3.0, 1.0}, 2.0), (0.5 + 0.625) / 3.0, 1e-12);
}

TEST(DiscomfortScore, FewerThanTwoSamplesIsZero) {
  EXPECT_DOUBLE_EQ(discomfortScore({}, {}), 0.0);
  EXPECT_DOUBLE_EQ(discomfortScore({1.0}, {9.0}), 0.0);
}

TEST(DiscomfortScore, RejectsBadInput) {
  EXPECT_THROW(discomfortScore({0.0, 1.0}, {0.0}), InvalidArgument);
  EXPECT_THROW(discomfortScore({0.0, 0.0}, {0.0, 1.0}), InvalidArgument);
  EXPECT_THROW(discomfortScore({0.0, 1.0}, {0.0, std::nan("")}), InvalidArgument);
  EXPECT_THROW(discomfortScore({0.0, 1.0}, {0.0, 1.0}, -1.0), InvalidArgument);
}

}  // namespace
}  // namespace srq::planning
