// Boundary policy: rejection counting and stamp gating (srq/services/dds/boundary.hpp).

#include "srq/services/dds/boundary.hpp"

#include <gtest/gtest.h>

namespace srq::dds {
namespace {

TEST(DdsBoundaryGuard, CountsInputErrorsAndKeepsTheLine) {
  BoundaryGuard guard("test_node");
  EXPECT_TRUE(guard.accept("rt/points", [] {}));
  EXPECT_FALSE(guard.accept("rt/points", [] { throw ValidationError("PointCloud2.data: short"); }));
  EXPECT_FALSE(guard.accept("rt/ego_state", [] { throw ParseError("garbage"); }));
  EXPECT_EQ(guard.received(), 3U);
  EXPECT_EQ(guard.rejected(), 2U);
  EXPECT_EQ(guard.lastRejection(), "rejected rt/ego_state: garbage");
}

TEST(DdsBoundaryGuard, ProgrammerErrorsPropagate) {
  BoundaryGuard guard("test_node");
  EXPECT_THROW(guard.accept("rt/points", [] { throw InvalidArgument("bug"); }), InvalidArgument);
  EXPECT_EQ(guard.rejected(), 0U);
}

TEST(DdsStampGate, OutOfOrderAndDuplicateStampsPerTopic) {
  StampGate gate;
  gate.admit("rt/points", 10.0);
  gate.admit("rt/ego_state", 10.0);  // other topics have their own order
  gate.admit("rt/points", 10.1);
  EXPECT_THROW(gate.admit("rt/points", 10.1), ValidationError);   // duplicate
  EXPECT_THROW(gate.admit("rt/points", 10.05), ValidationError);  // out of order
  EXPECT_DOUBLE_EQ(*gate.last("rt/points"), 10.1);                // rejections change nothing
  gate.admit("rt/points", 10.2);
  EXPECT_FALSE(gate.last("rt/status").has_value());
}

TEST(DdsStampGate, StaleAgainstNewestOfAnyTopic) {
  StampGate gate(StampGateOptions{1.0});
  gate.admit("rt/ego_state", 10.0);
  gate.admit("rt/points", 12.0);
  // An ego state 1.5 s behind the newest cloud is stale; 0.9 s behind is fine.
  try {
    gate.admit("rt/ego_state", 10.5);
    FAIL() << "stale stamp accepted";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("stale"), std::string::npos) << e.what();
  }
  gate.admit("rt/ego_state", 11.1);
  gate.reset();
  gate.admit("rt/points", 1.0);  // after reset, an earlier stamp is fine
}

TEST(DdsStampGate, OptionsValidated) {
  EXPECT_THROW(StampGate(StampGateOptions{0.0}), InvalidArgument);
  std::string why;
  EXPECT_FALSE(StampGateOptions{-1.0}.IsValid(&why));
  EXPECT_FALSE(why.empty());
}

}  // namespace
}  // namespace srq::dds
