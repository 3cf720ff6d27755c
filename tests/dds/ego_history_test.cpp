#include "srq/services/dds/ego_history.hpp"

#include <gtest/gtest.h>

namespace srq::dds {
namespace {

StampedEgoState at(double stamp_s) {
  StampedEgoState e;
  e.stamp_s = stamp_s;
  return e;
}

TEST(EgoHistory, EmptyHasNoState) {
  const EgoHistory h;
  EXPECT_EQ(h.nearest(1.0), nullptr);
  EXPECT_EQ(h.newest(), nullptr);
}

// States at 1.0, 1.5, 3.0 (binary-exact, so the tie at 1.25 is exact).
TEST(EgoHistory, NearestByStampAndOldestOfTies) {
  EgoHistory h;
  for (double t : {1.0, 1.5, 3.0}) {
    h.push(at(t));
  }
  EXPECT_EQ(h.nearest(2.5)->stamp_s, 3.0);
  EXPECT_EQ(h.nearest(-5.0)->stamp_s, 1.0);
  EXPECT_EQ(h.nearest(1.25)->stamp_s, 1.0);  // tie 1.0 / 1.5: the oldest
  EXPECT_EQ(h.newest()->stamp_s, 3.0);
}

// Matching within a tolerance, and "passed": a state newer than stamp + tolerance has come.
TEST(EgoHistory, MatchingWithinToleranceAndPassed) {
  EgoHistory h;
  EXPECT_EQ(h.matching(1.0, 0.05), nullptr);
  EXPECT_FALSE(h.passed(1.0, 0.05));
  h.push(at(1.0));
  h.push(at(1.5));
  EXPECT_EQ(h.matching(1.5, 0.0)->stamp_s, 1.5);
  EXPECT_EQ(h.matching(1.25, 0.25)->stamp_s, 1.0);  // the tie: the oldest, within 0.25
  EXPECT_EQ(h.matching(1.25, 0.125), nullptr);      // nearest 0.25 away
  EXPECT_TRUE(h.passed(1.25, 0.125));               // 1.5 > 1.375: no match will follow
  EXPECT_FALSE(h.passed(1.25, 0.25));               // 1.5 is not > 1.5
  EXPECT_FALSE(h.passed(2.0, 0.0));                 // a state at 2.0 may still come
}

TEST(EgoHistory, DropsTheOldestBeyondCapacity) {
  EgoHistory h(2);
  h.push(at(1.0));
  h.push(at(2.0));
  h.push(at(3.0));
  EXPECT_EQ(h.nearest(0.0)->stamp_s, 2.0);  // 1.0 is gone
  EXPECT_EQ(h.newest()->stamp_s, 3.0);
}

}  // namespace
}  // namespace srq::dds
