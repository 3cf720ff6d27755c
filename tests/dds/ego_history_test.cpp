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
