// A stop line (scenario ego.stop_line_s_m) is a rule every method obeys: the ego's front comes to
// a stand within kStopLineReachM before the line for stop_dwell_s before it ever passes the line;
// without the line the same method drives through without stopping. The stand is not an
// occlusion limit (no freeze is counted for it). Scenario s6, fast sensing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>

#include "srq/eval/batch.hpp"
#include "srq/eval/eval_config.hpp"

namespace srq::eval {
namespace {

struct Stand {
  double longest_s = 0.0;      ///< longest stand with the front within reach of the line
  bool passed_before = false;  ///< the front passed the line before such a stand was complete
  bool ever_stopped = false;   ///< any stand (< 0.1 m/s) before the goal
};

Stand standAtLine(const RunResult& r, const Scenario& sc, double dt_s) {
  Stand out;
  const double line = *sc.ego.stop_line_s_m;
  double run_s = 0.0;
  bool served = false;
  for (std::size_t i = 0; i < r.trace_s_m.size(); ++i) {
    const double front = r.trace_s_m[i] + 0.5 * sc.ego.length_m;
    const bool stopped = r.trace_v_mps[i] < 0.1;
    out.ever_stopped = out.ever_stopped || (stopped && r.trace_s_m[i] < sc.ego.goal_s_m);
    run_s = stopped && front >= line - kStopLineReachM ? run_s + dt_s : 0.0;
    out.longest_s = std::max(out.longest_s, run_s);
    served = served || run_s >= sc.ego.stop_dwell_s - 1e-9;
    out.passed_before = out.passed_before || (!served && front > line + 1e-6);
  }
  return out;
}

BatchResult agentFreeRuns(const PreparedScenario& ps, const EvalConfig& cfg) {
  BatchSpec spec;
  spec.methods = {Method::kProposed, Method::kBaseline1};
  spec.runs = 0;
  spec.seed = 1;
  spec.threads = 2;
  spec.trace_first_run = true;
  return runBatch({ps}, spec, cfg);
}

TEST(StopLine, EveryMethodStandsAtTheLineBeforeItGoesOn) {
  const std::string dir = std::string(SRQ_SOURCE_DIR) + "/eval";
  EvalConfig cfg = loadEvalConfig(dir + "/config/eval.yaml");
  cfg.eval.sensing.mode = SensingMode::kFast;
  const Scenario sc = loadScenario(dir + "/scenarios/s6_stop_line_creep.yaml");
  ASSERT_TRUE(sc.ego.stop_line_s_m.has_value());
  const BatchResult with_line = agentFreeRuns(prepareScenario(sc), cfg);
  ASSERT_EQ(with_line.agent_free.size(), 2U);
  for (const RunResult& r : with_line.agent_free) {
    ASSERT_FALSE(r.trace_s_m.empty());
    const Stand st = standAtLine(r, sc, cfg.eval.sim.step_s);
    EXPECT_GE(st.longest_s, sc.ego.stop_dwell_s - 1e-9) << r.method;
    EXPECT_FALSE(st.passed_before) << r.method;
    EXPECT_TRUE(r.through) << r.method;
    EXPECT_FALSE(r.frozen) << r.method;  // the stand is a rule, not an occlusion limit
  }
  // The same scenario without the line: baseline 1 (no occlusion awareness) never stops.
  Scenario free_sc = sc;
  free_sc.ego.stop_line_s_m.reset();
  const BatchResult without = agentFreeRuns(prepareScenario(free_sc), cfg);
  ASSERT_EQ(without.agent_free.size(), 2U);
  EXPECT_FALSE(standAtLine(without.agent_free[1], sc, cfg.eval.sim.step_s).ever_stopped);
}

}  // namespace
}  // namespace srq::eval
