// srq-eval: closed-loop evaluation of the proposed method and the three baselines on the
// scenario files (issue 8): summary.csv, runs.csv, table1.md, table2.md and the scenario-1 plots.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "srq/eval/batch.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/report.hpp"
#include "srq/eval/sensing_compare.hpp"
#include "srq/risk/errors.hpp"

namespace {

using namespace srq::eval;

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

// A one-line progress bar on a terminal, nothing otherwise (logs stay clean).
class ProgressBar {
 public:
  explicit ProgressBar(bool tty) : tty_(tty), start_(std::chrono::steady_clock::now()) {}
  void update(std::size_t done, std::size_t total) {
    if (!tty_) {
      return;
    }
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int width = 30;
    const int fill = total > 0 ? static_cast<int>(width * done / total) : width;
    const double eta = done > 0 ? el * static_cast<double>(total - done) / done : 0.0;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu runs  %.0fs  ETA %.0fs   ",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '-').c_str(), done, total, el,
                 eta);
    std::fflush(stderr);
  }
  void finish() {
    if (tty_) {
      std::fprintf(stderr, "\n");
    }
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "srq-eval: closed-loop evaluation against the paper's Table 1 and Table 2 (issue 8)"};
  std::string scenarios_dir;
  std::string out_dir;
  std::string methods_list = "proposed,baseline1,baseline2,baseline3";
  std::string config_file = SRQ_EVAL_DEFAULT_CONFIG;
  std::string sensing = "fast";
  int runs = 10;
  unsigned long long seed = 1;
  int threads = 2;
  bool no_replay = false;
  int compare_runs = 0;
  bool dump_frames = false;
  app.add_option("--scenarios", scenarios_dir, "directory of scenario *.yaml files")->required();
  app.add_option("--runs", runs, "runs per scenario and method")->check(CLI::NonNegativeNumber);
  app.add_option("--methods", methods_list,
                 "comma-separated: proposed,baseline1,baseline2,baseline3");
  app.add_option("--seed", seed, "base seed; every run's draws derive from (seed, run)");
  app.add_option("--sensing", sensing,
                 "fast (footprints into the visibility raster) or lidar "
                 "(simulated lidar through the mapping stage)")
      ->check(CLI::IsMember({"fast", "lidar"}));
  app.add_option("--config", config_file, "simulator config (eval/config/eval.yaml)");
  app.add_option("--threads", threads, "worker threads")->check(CLI::PositiveNumber);
  app.add_flag("--no-replay", no_replay,
               "recompute every frame (no replay of the agent-free run; results are identical)");
  app.add_option("--compare-sensing", compare_runs,
                 "also compare fast and lidar sensing on this many runs per scenario "
                 "(writes sensing_comparison.md)");
  app.add_flag("--dump-frames", dump_frames,
               "write agent_free_frames.csv: every frame of each method's agent-free run");
  app.add_option("--out", out_dir, "output directory")->required();
  CLI11_PARSE(app, argc, argv);

  try {
    EvalConfig cfg = loadEvalConfig(config_file);
    cfg.eval.sensing.mode = sensing == "lidar" ? SensingMode::kLidar : SensingMode::kFast;
    BatchSpec spec;
    spec.methods.clear();
    for (const std::string& m : splitList(methods_list)) {
      const auto parsed = parseMethod(m);
      if (!parsed) {
        throw srq::ConfigError("--methods: unknown method '" + m + "'");
      }
      spec.methods.push_back(*parsed);
    }
    spec.runs = runs;
    spec.seed = seed;
    spec.threads = threads;
    spec.use_replay = !no_replay;
    spec.dump_agent_free_frames = dump_frames;

    std::vector<PreparedScenario> scenarios;
    for (const std::string& f : listScenarioFiles(scenarios_dir)) {
      scenarios.push_back(prepareScenario(loadScenario(f)));
    }
    if (scenarios.empty()) {
      throw srq::InputError(scenarios_dir + ": no *.yaml scenario files");
    }
    std::filesystem::create_directories(out_dir);

    ProgressBar bar(isatty(STDERR_FILENO) != 0);
    const auto t0 = std::chrono::steady_clock::now();
    const BatchResult result =
        runBatch(scenarios, spec, cfg, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
    bar.finish();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<std::string> names;
    for (Method m : spec.methods) {
      names.emplace_back(toString(m));
    }
    const auto rows = summarizeAll(scenarios, names, result.runs);
    writeSummaryCsv(out_dir + "/summary.csv", rows);
    writeRunsCsv(out_dir + "/runs.csv", result.runs);
    writeRunsCsv(out_dir + "/agent_free_runs.csv", result.agent_free);
    if (dump_frames) {
      std::ofstream f(out_dir + "/agent_free_frames.csv");
      f << "scenario,method,t_s,s_m,v_mps,a_mps2,risk_max,cluster_risk,clusters,v_limit_here_mps,"
           "v_limit_min_ahead_mps,stop_s_m,plan_v_end_mps,plan_status,risk_ms\n";
      for (const FrameRow& r : result.frames) {
        f << r.scenario << "," << r.method << "," << r.t_s << "," << r.s_m << "," << r.v_mps << ","
          << r.a_mps2 << "," << r.risk_max << "," << r.cluster_risk << "," << r.clusters << ","
          << r.v_limit_here_mps << "," << r.v_limit_min_ahead_mps << "," << r.stop_s_m << ","
          << r.plan_v_end_mps << "," << r.plan_status << "," << r.risk_ms << "\n";
      }
    }
    std::ostringstream note;
    note << runs << " runs per scenario and method, seed " << seed << ", " << sensing
         << " sensing, config " << cfg.source << ", " << threads << " threads, " << wall_s
         << " s wall. Paper: CARLA, 500 runs.";
    writeTable1(out_dir + "/table1.md", rows, note.str());
    writeTable2(out_dir + "/table2.md", rows,
                note.str() +
                    " Risk time: wall time of assessRisk() per frame, measured inside "
                    "the runs (threads share the machine with the rest of the run).");
    writeScenarioPlots(out_dir, scenarios, spec.methods, result);
    if (compare_runs > 0) {
      writeSensingComparison(out_dir + "/sensing_comparison.md", scenarios, spec, cfg,
                             compare_runs);
    }
    std::cout << "srq-eval: " << result.runs.size() << " runs in " << wall_s << " s -> " << out_dir
              << "/summary.csv\n";
    for (const SummaryRow& r : rows) {
      std::printf(
          "%-22s %-10s runs %4d  collision %6.2f%%  discomfort %.4f  traversal %6.2fs  "
          "freeze %6.2f%%  risk %.3f ms\n",
          r.scenario.c_str(), r.method.c_str(), r.runs, 100.0 * r.collision_rate, r.discomfort,
          r.traversal_time_s, 100.0 * r.freeze_rate, r.risk_time_ms);
    }
  } catch (const srq::Error& e) {
    std::cerr << "srq-eval: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "srq-eval: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
