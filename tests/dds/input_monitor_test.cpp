// InputMonitor: gaps in the stamps of a service's main input and stalls of it (wall clock),
// with hand-made stamps and clock values (no sleeping).
#include "srq/services/dds/input_monitor.hpp"

#include <gtest/gtest.h>

#include "srq/base/errors.hpp"

namespace srq::dds {
namespace {

using Clock = InputMonitor::Clock;
using std::chrono::milliseconds;

TEST(InputMonitor, CountsGapsAgainstTheSmallestRecentInterval) {
  InputMonitor m("rt/points");
  const Clock::time_point t0{};
  EXPECT_FALSE(m.accepted(100.0, t0));
  EXPECT_FALSE(m.periodS().has_value());
  // The first interval has nothing to compare with: a long one is not a gap yet.
  EXPECT_FALSE(m.accepted(100.3, t0 + milliseconds(300)));
  EXPECT_FALSE(m.accepted(100.4, t0 + milliseconds(400)));
  EXPECT_NEAR(*m.periodS(), 0.1, 1e-9);
  EXPECT_FALSE(m.accepted(100.5, t0 + milliseconds(500)));
  EXPECT_FALSE(m.accepted(100.64, t0 + milliseconds(640)));  // 1.4 periods: jitter
  EXPECT_EQ(m.gaps(), 0U);
  EXPECT_TRUE(m.accepted(100.94, t0 + milliseconds(940)));  // 3 periods: 2 frames lost
  EXPECT_EQ(m.gaps(), 1U);
  EXPECT_NE(m.lastFault().find("gap on rt/points: 0.300 s between stamps 100.640 and 100.940"),
            std::string::npos)
      << m.lastFault();
  EXPECT_NE(m.lastFault().find("about 2 frame(s) lost"), std::string::npos) << m.lastFault();
  // The long interval does not raise the period: the minimum stays 0.1 s.
  EXPECT_NEAR(*m.periodS(), 0.1, 1e-9);
}

TEST(InputMonitor, StallOnceAfterStallSecondsThenFreshAgain) {
  InputMonitor m("rt/speed_limits", InputMonitorOptions{.stall_s = 1.0});
  const Clock::time_point t0{};
  EXPECT_FALSE(m.checkStall(t0 + milliseconds(5000))) << "nothing to go stale before any input";
  EXPECT_DOUBLE_EQ(m.ageS(t0), -1.0);
  m.accepted(10.0, t0);
  EXPECT_FALSE(m.checkStall(t0 + milliseconds(1000)));  // exactly stall_s: not yet
  EXPECT_FALSE(m.stale());
  EXPECT_TRUE(m.checkStall(t0 + milliseconds(1001)));
  EXPECT_TRUE(m.stale());
  EXPECT_FALSE(m.checkStall(t0 + milliseconds(3000))) << "one stall, counted once";
  EXPECT_EQ(m.stalls(), 1U);
  EXPECT_DOUBLE_EQ(m.ageS(t0 + milliseconds(3000)), 3.0);
  EXPECT_EQ(m.lastFault(),
            "stall: no rt/speed_limits for more than 1.000 s since stamp 10.000; the last output "
            "is stale");
  m.accepted(10.1, t0 + milliseconds(3100));
  EXPECT_FALSE(m.stale());
  EXPECT_TRUE(m.checkStall(t0 + milliseconds(4200)));
  EXPECT_EQ(m.stalls(), 2U);
}

TEST(InputMonitor, NotedFaultAndOptionChecks) {
  InputMonitor m("rt/points");
  m.note("frame 1.000000: degenerate scan");
  EXPECT_EQ(m.lastFault(), "frame 1.000000: degenerate scan");
  EXPECT_THROW(InputMonitor("x", InputMonitorOptions{.gap_factor = 1.0}), InvalidArgument);
  EXPECT_THROW(InputMonitor("x", InputMonitorOptions{.stall_s = 0.0}), InvalidArgument);
  EXPECT_THROW(InputMonitor("x", InputMonitorOptions{.period_window = 0}), InvalidArgument);
}

}  // namespace
}  // namespace srq::dds
