// Small closed-loop run with a fixed seed: asserts direction only.
//  * proposed collides less than baseline 1 (summed over the scenarios run),
//  * baseline 3 takes the longest (mean traversal time, frozen runs counted at the time limit).
// Fast sensing; N is smaller under the sanitizers (SRQ_EVAL_TEST_RUNS).
#include <gtest/gtest.h>

#include "srq/eval/batch.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/report.hpp"

#ifndef SRQ_EVAL_TEST_RUNS
#define SRQ_EVAL_TEST_RUNS 16
#endif

namespace srq::eval {
namespace {

TEST(EvalDirectionTest, ProposedSaferThanBaseline1AndBaseline3Slowest) {
  const std::string dir = std::string(SRQ_SOURCE_DIR) + "/eval";
  EvalConfig cfg = loadEvalConfig(dir + "/config/eval.yaml");
  cfg.eval.sensing.mode = SensingMode::kFast;
  std::vector<PreparedScenario> scenarios;
  scenarios.push_back(prepareScenario(loadScenario(dir + "/scenarios/s3_straight.yaml")));
  BatchSpec spec;
  spec.methods = {Method::kProposed, Method::kBaseline1, Method::kBaseline3};
  spec.runs = SRQ_EVAL_TEST_RUNS;
  spec.seed = 42;
  spec.threads = 2;
  spec.trace_first_run = false;
  const BatchResult r = runBatch(scenarios, spec, cfg);
  const auto rows = summarizeAll(scenarios, {"proposed", "baseline1", "baseline3"}, r.runs);
  ASSERT_EQ(rows.size(), 3u);
  const SummaryRow& proposed = rows[0];
  const SummaryRow& b1 = rows[1];
  const SummaryRow& b3 = rows[2];
  EXPECT_EQ(proposed.runs, SRQ_EVAL_TEST_RUNS);
  EXPECT_LT(proposed.collision_rate, b1.collision_rate);
  EXPECT_GT(b3.traversal_time_s, proposed.traversal_time_s);
  EXPECT_GT(b3.traversal_time_s, b1.traversal_time_s);
  EXPECT_EQ(proposed.freeze_rate, 0.0);
}

}  // namespace
}  // namespace srq::eval
