#include "srq/eval/batch.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

namespace srq::eval {

namespace {

/// The FrameRow of one agent-free frame from the method's debug output.
FrameRow frameRowOf(Method m, const Scenario& sc, const FrameContext& ctx, const FrameDebug& d) {
  FrameRow r;
  r.scenario = sc.name;
  r.method = std::string(toString(m));
  r.t_s = ctx.t_s;
  r.s_m = ctx.ego.s_m;
  r.v_mps = ctx.ego.v_mps;
  r.a_mps2 = ctx.ego.a_mps2;
  for (std::size_t k = 0; k < d.risk_s_m.size(); ++k) {
    if (d.risk_s_m[k] >= ctx.ego.s_m) {
      r.risk_max = std::max(r.risk_max, d.risk[k]);
    }
  }
  for (const auto& c : d.limits.clusters) {
    if (c.total_risk > r.cluster_risk) {
      r.cluster_risk = c.total_risk;
      r.plan_status = std::to_string(c.s_begin_m) + ";" + std::to_string(c.s_end_m) + ";" +
                      std::to_string(c.weighted_s_m) + ";" + std::to_string(c.v_limit_mps) + ";" +
                      std::to_string(c.apply_begin_m) + ";" + std::to_string(c.apply_end_m) + ";";
    }
  }
  r.clusters = static_cast<int>(d.limits.clusters.size());
  r.v_limit_here_mps = d.limits.vLimitAt(ctx.ego.s_m);
  r.v_limit_min_ahead_mps = d.limits.minOver(ctx.ego.s_m, ctx.ego.s_m + 30.0);
  r.stop_s_m = d.limits.stop_s_m ? *d.limits.stop_s_m : -1.0;
  r.plan_v_end_mps = d.profile.v_mps.empty() ? 0.0 : d.profile.v_mps.back();
  r.plan_status += planning::toString(d.profile.summary.status);
  r.risk_ms = d.risk_ms;
  return r;
}

/// A planner of method `m` through planFrameDebug that also appends a FrameRow per frame to
/// `rows` (its plans carry no occlusion marks: markOcclusionLimits is not applied).
FramePlanner recordingPlanner(Method m, const PreparedScenario& ps, const EvalConfig& config,
                              std::vector<FrameRow>& rows) {
  auto state = std::make_shared<FrameState>();
  return [&rows, m, &ps, &config, state](const FrameContext& ctx) {
    const FrameDebug d = planFrameDebug(m, ps.scenario, config.method(m), ctx, state.get());
    rows.push_back(frameRowOf(m, ps.scenario, ctx, d));
    FramePlan plan;
    plan.t_s = d.profile.t_s;
    plan.v_mps = d.profile.v_mps;
    plan.a_mps2 = d.profile.a_mps2;
    plan.usable = d.profile.summary.usable;
    plan.risk_ms = d.risk_ms;
    return plan;
  };
}

/// One batch (runBatch) as named steps: the jobs of a phase on the worker threads, the
/// agent-free job of a (scenario, method) and the job of a run.
class Batch {
 public:
  Batch(const std::vector<PreparedScenario>& scenarios, const BatchSpec& spec,
        const EvalConfig& config, const std::function<void(std::size_t, std::size_t)>& progress)
      : scenarios_(scenarios),
        spec_(spec),
        config_(config),
        progress_(progress),
        n_m_(spec.methods.size()),
        n_runs_(static_cast<std::size_t>(std::max(0, spec.runs))),
        replay_(spec.use_replay && config.eval.sensing.mode == SensingMode::kFast),
        total_(scenarios.size() * n_m_ * (1 + n_runs_)),
        caches_(scenarios.size() * n_m_) {
    out_.agent_free.resize(scenarios.size() * n_m_);
    out_.runs.resize(scenarios.size() * n_m_ * n_runs_);
  }

  /// Phase 1: agent-free runs (they also fill the replay caches); phase 2: the runs.
  BatchResult run() {
    runPhase(out_.agent_free.size(), [this](std::size_t j) { agentFreeJob(j); });
    runPhase(out_.runs.size(), [this](std::size_t j) { runJob(j); });
    return std::move(out_);
  }

 private:
  /// Counts a finished job and reports progress.
  void report();
  /// Runs `job(0 .. jobs-1)` on the worker threads; rethrows the first job's exception.
  void runPhase(std::size_t jobs, const std::function<void(std::size_t)>& job);
  /// The agent-free run of (scenario, method) `j`, recorded into its replay cache.
  void agentFreeJob(std::size_t j);
  /// Run `j` (scenario, method, run), replayed from its agent-free run where possible.
  void runJob(std::size_t j);

  const std::vector<PreparedScenario>& scenarios_;
  const BatchSpec& spec_;
  const EvalConfig& config_;
  const std::function<void(std::size_t, std::size_t)>& progress_;
  const std::size_t n_m_;
  const std::size_t n_runs_;
  const bool replay_;
  const std::size_t total_;  ///< jobs: agent-free runs and runs
  BatchResult out_;
  std::vector<ReplayCache> caches_;
  std::atomic<std::size_t> done_{0};
  std::mutex progress_mutex_;
  std::exception_ptr error_;
  std::mutex error_mutex_;
  std::mutex frames_mutex_;
};

void Batch::report() {
  const std::size_t d = ++done_;
  if (progress_) {
    std::lock_guard<std::mutex> lock(progress_mutex_);
    progress_(d, total_);
  }
}

void Batch::runPhase(std::size_t jobs, const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t j = next++; j < jobs; j = next++) {
      {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (error_) {
          return;
        }
      }
      try {
        job(j);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) {
          error_ = std::current_exception();
        }
      }
      report();
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::max(1, spec_.threads);
  for (int i = 1; i < threads; ++i) {
    pool.emplace_back(worker);
  }
  worker();
  for (auto& th : pool) {
    th.join();
  }
  if (error_) {
    std::rethrow_exception(error_);
  }
}

void Batch::agentFreeJob(std::size_t j) {
  const PreparedScenario& ps = scenarios_[j / n_m_];
  const Method m = spec_.methods[j % n_m_];
  // makePlanner also checks the method's options, so it runs when frames are recorded too.
  FramePlanner planner = makePlanner(m, ps.scenario, config_.method(m));
  std::vector<FrameRow> rows;
  if (spec_.dump_agent_free_frames) {
    planner = recordingPlanner(m, ps, config_, rows);
  }
  Sensor sensor(config_.eval.sensing, config_.mapping);
  RunDraws draws;
  draws.agents_enabled = false;
  EpisodeOptions eo;
  eo.record = replay_ ? &caches_[j] : nullptr;
  eo.keep_trace = spec_.trace_first_run;
  RunResult r = runEpisode(ps, config_.eval, planner, draws, sensor, eo);
  r.method = std::string(toString(m));
  r.run = -1;
  out_.agent_free[j] = std::move(r);
  if (!rows.empty()) {
    std::lock_guard<std::mutex> lock(frames_mutex_);
    out_.frames.insert(out_.frames.end(), rows.begin(), rows.end());
  }
}

void Batch::runJob(std::size_t j) {
  const std::size_t sm = j / std::max<std::size_t>(n_runs_, 1);
  const int run = static_cast<int>(j % std::max<std::size_t>(n_runs_, 1));
  const PreparedScenario& ps = scenarios_[sm / n_m_];
  const Method m = spec_.methods[sm % n_m_];
  const FramePlanner planner = makePlanner(m, ps.scenario, config_.method(m));
  Sensor sensor(config_.eval.sensing, config_.mapping);
  const RunDraws draws = drawRun(ps.scenario, spec_.seed, run);
  EpisodeOptions eo;
  // A planner with state across frames (proposed-memory's occlusion memory, baseline2's
  // particle filter) must see every frame itself, so its runs are never replayed.
  eo.replay = replay_ && !hasFrameState(m) ? &caches_[sm] : nullptr;
  eo.keep_trace = spec_.trace_first_run && run == 0;
  RunResult r = runEpisode(ps, config_.eval, planner, draws, sensor, eo);
  r.method = std::string(toString(m));
  r.run = run;
  r.seed = runSeed(spec_.seed, run);
  out_.runs[j] = std::move(r);
}

}  // namespace

BatchResult runBatch(const std::vector<PreparedScenario>& scenarios, const BatchSpec& spec,
                     const EvalConfig& config,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  return Batch(scenarios, spec, config, progress).run();
}

}  // namespace srq::eval
