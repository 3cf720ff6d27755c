#include "srq/eval/batch.hpp"

#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

namespace srq::eval {

BatchResult runBatch(const std::vector<PreparedScenario>& scenarios, const BatchSpec& spec,
                     const EvalConfig& config,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t n_sc = scenarios.size();
  const std::size_t n_m = spec.methods.size();
  const std::size_t n_runs = static_cast<std::size_t>(std::max(0, spec.runs));
  const bool replay = spec.use_replay && config.eval.sensing.mode == SensingMode::kFast;
  BatchResult out;
  out.agent_free.resize(n_sc * n_m);
  out.runs.resize(n_sc * n_m * n_runs);
  std::vector<ReplayCache> caches(n_sc * n_m);
  const std::size_t total = out.agent_free.size() + out.runs.size();
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::exception_ptr error;
  std::mutex error_mutex;
  std::mutex frames_mutex;

  auto report = [&] {
    const std::size_t d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(d, total);
    }
  };
  // Phase 1: agent-free runs (they also fill the replay caches); phase 2: the runs.
  auto runPhase = [&](std::size_t jobs, const std::function<void(std::size_t)>& job) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t j = next++; j < jobs; j = next++) {
        {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (error) {
            return;
          }
        }
        try {
          job(j);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) {
            error = std::current_exception();
          }
        }
        report();
      }
    };
    std::vector<std::thread> pool;
    const int threads = std::max(1, spec.threads);
    for (int i = 1; i < threads; ++i) {
      pool.emplace_back(worker);
    }
    worker();
    for (auto& th : pool) {
      th.join();
    }
    if (error) {
      std::rethrow_exception(error);
    }
  };

  runPhase(n_sc * n_m, [&](std::size_t j) {
    const PreparedScenario& ps = scenarios[j / n_m];
    const Method m = spec.methods[j % n_m];
    FramePlanner planner = makePlanner(m, ps.scenario, config.method(m));
    std::vector<FrameRow> rows;
    if (spec.dump_agent_free_frames) {
      auto memory = std::make_shared<risk::OcclusionMemory>();
      planner = [&rows, m, &ps, &config, memory](const FrameContext& ctx) {
        const FrameDebug d = planFrameDebug(m, ps.scenario, config.method(m), ctx,
                                            m == Method::kProposedMemory ? memory.get() : nullptr);
        FrameRow r;
        r.scenario = ps.scenario.name;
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
                            std::to_string(c.weighted_s_m) + ";" + std::to_string(c.v_limit_mps) +
                            ";" + std::to_string(c.apply_begin_m) + ";" +
                            std::to_string(c.apply_end_m) + ";";
          }
        }
        r.clusters = static_cast<int>(d.limits.clusters.size());
        r.v_limit_here_mps = d.limits.vLimitAt(ctx.ego.s_m);
        r.v_limit_min_ahead_mps = d.limits.minOver(ctx.ego.s_m, ctx.ego.s_m + 30.0);
        r.stop_s_m = d.limits.stop_s_m ? *d.limits.stop_s_m : -1.0;
        r.plan_v_end_mps = d.profile.v_mps.empty() ? 0.0 : d.profile.v_mps.back();
        r.plan_status += planning::toString(d.profile.summary.status);
        r.risk_ms = d.risk_ms;
        rows.push_back(r);
        FramePlan plan;
        plan.t_s = d.profile.t_s;
        plan.v_mps = d.profile.v_mps;
        plan.a_mps2 = d.profile.a_mps2;
        plan.usable = d.profile.summary.usable;
        plan.risk_ms = d.risk_ms;
        return plan;
      };
    }
    Sensor sensor(config.eval.sensing, config.mapping);
    RunDraws draws;
    draws.agents_enabled = false;
    EpisodeOptions eo;
    eo.record = replay ? &caches[j] : nullptr;
    eo.keep_trace = spec.trace_first_run;
    RunResult r = runEpisode(ps, config.eval, planner, draws, sensor, eo);
    r.method = std::string(toString(m));
    r.run = -1;
    out.agent_free[j] = std::move(r);
    if (!rows.empty()) {
      std::lock_guard<std::mutex> lock(frames_mutex);
      out.frames.insert(out.frames.end(), rows.begin(), rows.end());
    }
  });
  runPhase(out.runs.size(), [&](std::size_t j) {
    const std::size_t sm = j / std::max<std::size_t>(n_runs, 1);
    const int run = static_cast<int>(j % std::max<std::size_t>(n_runs, 1));
    const PreparedScenario& ps = scenarios[sm / n_m];
    const Method m = spec.methods[sm % n_m];
    const FramePlanner planner = makePlanner(m, ps.scenario, config.method(m));
    Sensor sensor(config.eval.sensing, config.mapping);
    const RunDraws draws = drawRun(ps.scenario, spec.seed, run);
    EpisodeOptions eo;
    // A planner with state across frames (proposed-memory's occlusion memory) must see every
    // frame itself, so its runs are never replayed.
    eo.replay = replay && m != Method::kProposedMemory ? &caches[sm] : nullptr;
    eo.keep_trace = spec.trace_first_run && run == 0;
    RunResult r = runEpisode(ps, config.eval, planner, draws, sensor, eo);
    r.method = std::string(toString(m));
    r.run = run;
    r.seed = runSeed(spec.seed, run);
    out.runs[j] = std::move(r);
  });
  return out;
}

}  // namespace srq::eval
