#pragma once
// Many runs of many scenarios and methods on worker threads, deterministic whatever the
// scheduling: every run's draws come from (seed, run) only, results are stored by index.

#include <functional>
#include <vector>

#include "srq/eval/episode.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/method.hpp"

namespace srq::eval {

struct BatchSpec {
  std::vector<Method> methods = allMethods();
  int runs = 10;                ///< runs per scenario and method
  unsigned long long seed = 1;  ///< base seed (per-run seeds derive from it)
  int threads = 2;              ///< worker threads
  /// Replay the agent-free run's frames while a run cannot differ from it (fast sensing only;
  /// exact: see ReplayCache).
  bool use_replay = true;
  /// Keep the step trace of run 0 of every scenario and method (plots).
  bool trace_first_run = true;
  /// Record a FrameRow for every frame of the agent-free runs (debugging the methods).
  bool dump_agent_free_frames = false;
};

/// One frame of an agent-free run with the method's inputs and outputs.
struct FrameRow {
  std::string scenario, method;
  double t_s = 0.0, s_m = 0.0, v_mps = 0.0, a_mps2 = 0.0;
  double risk_max = 0.0;      ///< largest route risk sample ahead
  double cluster_risk = 0.0;  ///< largest cluster total r_c
  int clusters = 0;
  double v_limit_here_mps = 0.0;       ///< combined limit at the ego
  double v_limit_min_ahead_mps = 0.0;  ///< min over the next 30 m
  double stop_s_m = -1.0;              ///< static PVS stop point (-1: none)
  double plan_v_end_mps = 0.0;         ///< plan speed at its end
  /// "s_begin;s_end;p_c;v_c;apply_begin;apply_end;" of the largest cluster, then the plan status
  std::string plan_status;
  double risk_ms = 0.0;
};

struct BatchResult {
  /// Ordered by scenario, then method (spec order), then run.
  std::vector<RunResult> runs;
  /// The agent-free run of each scenario and method (same order, one each).
  std::vector<RunResult> agent_free;
  std::vector<FrameRow> frames;  ///< dump_agent_free_frames only
};

/// @param progress called (from worker threads, serialised) with (done, total) jobs
BatchResult runBatch(const std::vector<PreparedScenario>& scenarios, const BatchSpec& spec,
                     const EvalConfig& config,
                     const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace srq::eval
