#include "srq/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <string>

namespace srq::eval {
namespace {

// Paper V-B: (1/T) int max(0, |a| - 4) dt. Trace of 10 steps of 0.1 s (T = 1 s): two steps at
// -6 (excess 2 each), one at +5 (excess 1), the rest below 4: integral (2 + 2 + 1) * 0.1 = 0.5,
// score 0.5 / 1 = 0.5.
TEST(MetricsTest, DiscomfortIntegralHandComputed) {
  const std::vector<double> a = {0.0, -6.0, -6.0, 5.0, 3.9, -4.0, 1.0, 0.0, 0.0, 2.0};
  EXPECT_NEAR(discomfortPiecewiseConstant(a, 0.1), 0.5, 1e-12);
  EXPECT_NEAR(discomfortPiecewiseConstant(a, 0.1, 5.0), (1.0 + 1.0) * 0.1 / 1.0, 1e-12);
  EXPECT_EQ(discomfortPiecewiseConstant({}, 0.1), 0.0);
}

TEST(MetricsTest, SummaryRatesAndTraversal) {
  std::vector<RunResult> runs(4);
  // Moved-in strings, not `r.scenario = "s"`: GCC 12 at -O3 reports a false -Wrestrict inside
  // the inlined assignment from a literal.
  for (auto& r : runs) {
    r.scenario = std::string("s");
    r.method = std::string("m");
  }
  runs[0].through = true;
  runs[0].through_time_s = 10.0;
  runs[1].through = true;
  runs[1].through_time_s = 20.0;
  runs[2].collided = true;   // excluded from traversal
  runs[3].timed_out = true;  // counts as the 40 s limit
  runs[3].frozen = true;     // and stood >= 5 s under an occlusion limit
  runs[0].limited_s = 6.0;
  runs[0].graded_s = 1.5;
  runs[1].limited_s = 2.0;
  runs[1].graded_s = 0.5;
  runs[0].discomfort = 0.4;
  RunResult other;
  other.scenario = std::string("s");
  other.method = std::string("x");
  runs.push_back(other);
  const SummaryRow row = summarize(runs, "s", 1, "m", 40.0);
  EXPECT_EQ(row.runs, 4);
  EXPECT_DOUBLE_EQ(row.collision_rate, 0.25);
  EXPECT_DOUBLE_EQ(row.freeze_rate, 0.25);
  EXPECT_DOUBLE_EQ(row.timeout_rate, 0.25);
  EXPECT_DOUBLE_EQ(row.graded_share, 2.0 / 8.0);  // time-weighted over runs
  EXPECT_DOUBLE_EQ(row.limited_s, 8.0 / 4.0);
  EXPECT_DOUBLE_EQ(row.traversal_time_s, (10.0 + 20.0 + 40.0) / 3.0);
  EXPECT_DOUBLE_EQ(row.discomfort, 0.1);
}

}  // namespace
}  // namespace srq::eval
