// Small closed-loop run with a fixed seed: asserts direction only.
//  * proposed collides less than baseline 1 (summed over the scenarios run),
//  * baseline 3 takes the longest (mean traversal time, frozen runs counted at the time limit).
// Fast sensing; N is smaller under the sanitizers (SRQ_EVAL_TEST_RUNS).
#include <gtest/gtest.h>

#include "srq/eval/batch.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/report.hpp"

#ifndef SRQ_EVAL_TEST_RUNS
// NOLINTNEXTLINE(cppcoreguidelines-macro-usage): -D overridable (fewer runs under the sanitizers)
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

// proposed-memory is proposed (its thresholds) with the occlusion memory on; the paper's four stay
// the default set; its runs do not depend on the replay of the agent-free run (never replayed).
TEST(EvalDirectionTest, ProposedMemoryIsProposedWithTheMemoryOn) {
  const std::string dir = std::string(SRQ_SOURCE_DIR) + "/eval";
  EvalConfig cfg = loadEvalConfig(dir + "/config/eval.yaml");
  ASSERT_EQ(parseMethod("proposed-memory"), Method::kProposedMemory);
  EXPECT_EQ(toString(Method::kProposedMemory), "proposed-memory");
  EXPECT_EQ(allMethods().size(), 4U);
  const MethodOptions& p = cfg.method(Method::kProposed);
  const MethodOptions& pm = cfg.method(Method::kProposedMemory);
  EXPECT_FALSE(p.risk.memory.enabled);
  EXPECT_TRUE(pm.risk.memory.enabled);
  EXPECT_EQ(pm.limits.vehicle.c_th_min, p.limits.vehicle.c_th_min);
  EXPECT_EQ(pm.limits.vehicle.c_th_max, p.limits.vehicle.c_th_max);
  EXPECT_EQ(pm.limits.pedestrian.v_occ_min_mps, p.limits.pedestrian.v_occ_min_mps);
  EXPECT_EQ(pm.risk.t_pred_s, p.risk.t_pred_s);

  cfg.eval.sensing.mode = SensingMode::kFast;
  std::vector<PreparedScenario> scenarios;
  scenarios.push_back(prepareScenario(loadScenario(dir + "/scenarios/s1_left_turn.yaml")));
  BatchSpec spec;
  spec.methods = {Method::kProposedMemory};
  spec.runs = 3;
  spec.seed = 7;
  spec.threads = 2;
  spec.trace_first_run = false;
  const BatchResult a = runBatch(scenarios, spec, cfg);
  spec.use_replay = false;
  const BatchResult b = runBatch(scenarios, spec, cfg);
  ASSERT_EQ(a.runs.size(), 3U);
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].method, "proposed-memory");
    EXPECT_EQ(a.runs[i].duration_s, b.runs[i].duration_s);
    EXPECT_EQ(a.runs[i].computed_frames, a.runs[i].frames);  // every frame planned
    EXPECT_EQ(a.runs[i].collided, b.runs[i].collided);
  }
}

}  // namespace
}  // namespace srq::eval
