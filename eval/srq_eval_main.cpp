// srq-eval: closed-loop evaluation of the proposed method and the three baselines on the
// scenario files: summary.csv, runs.csv, table1.md, table2.md, agent_free_runs.csv and every
// scenario's plots.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/base/heap.hpp"
#include "srq/eval/batch.hpp"
#include "srq/eval/eval_config.hpp"
#include "srq/eval/report.hpp"
#include "srq/eval/sensing_compare.hpp"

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
    const double eta =
        done > 0 ? el * static_cast<double>(total - done) / static_cast<double>(done) : 0.0;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu runs  %.0fs  ETA %.0fs   ",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '-').c_str(), done, total, el,
                 eta);
    std::fflush(stderr);
  }
  void finish() const {
    if (tty_) {
      std::fprintf(stderr, "\n");
    }
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point start_;
};

std::vector<double> splitNumbers(const std::string& s, const std::string& option) {
  std::vector<double> out;
  for (const std::string& item : splitList(s)) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) {
        throw std::invalid_argument(item);
      }
    } catch (const std::exception&) {
      throw srq::ConfigError(option + ": '" + item + "' is not a number");
    }
  }
  if (out.empty()) {
    throw srq::ConfigError(option + ": empty list");
  }
  return out;
}

std::string fmtG(double x) { return srq::formatted("%g", x); }

/// Runs `methods` of `cfg` and renames their runs to `label` (when not empty).
std::vector<RunResult> runLabelled(const std::vector<PreparedScenario>& scenarios, BatchSpec spec,
                                   const EvalConfig& cfg, const std::vector<Method>& methods,
                                   const std::string& label) {
  spec.methods = methods;
  spec.trace_first_run = false;
  spec.dump_agent_free_frames = false;
  BatchResult r = runBatch(scenarios, spec, cfg, nullptr);
  if (!label.empty()) {
    for (RunResult& run : r.runs) {
      run.method = label;
    }
  }
  return std::move(r.runs);
}

/// Baseline 3 at a second set-based horizon T_pred (the method name gets "_t<T>").
std::string baseline3AltName(double t_pred_s) { return "baseline3_t" + fmtG(t_pred_s); }

EvalConfig withBaseline3Horizon(EvalConfig cfg, double t_pred_s) {
  cfg.method(Method::kBaseline3).risk.t_pred_s = t_pred_s;
  return cfg;
}

struct SweepPoint {
  double c_th_min = 0.0, c_th_max = 0.0, v_occ_min = 0.0;
};

/// Mean over scenarios of a method's summary rows (each scenario weighs the same, the graded
/// share too: the mean of the scenarios' shares).
SummaryRow meanOverScenarios(const std::vector<SummaryRow>& rows, const std::string& method) {
  SummaryRow m;
  m.scenario = "all";
  m.method = method;
  int n = 0;
  for (const SummaryRow& r : rows) {
    if (r.method != method) {
      continue;
    }
    ++n;
    m.runs += r.runs;
    m.collision_rate += r.collision_rate;
    m.traversal_time_s += r.traversal_time_s;
    m.freeze_rate += r.freeze_rate;
    m.timeout_rate += r.timeout_rate;
    m.discomfort += r.discomfort;
    m.graded_share += r.graded_share;
  }
  if (n > 0) {
    m.collision_rate /= n;
    m.traversal_time_s /= n;
    m.freeze_rate /= n;
    m.timeout_rate /= n;
    m.discomfort /= n;
    m.graded_share /= n;
  }
  return m;
}

/// One row of sweep.csv.
void writeSweepRow(std::ofstream& csv, int point, const SweepPoint& g, const SummaryRow& r) {
  csv << srq::formatted("%d,%g,%g,%g,%s,%s,%d,%.4f,%.3f,%.4f,%.4f,%.4f,%.5f\n", point, g.c_th_min,
                        g.c_th_max, g.v_occ_min, r.method.c_str(), r.scenario.c_str(), r.runs,
                        r.collision_rate, r.traversal_time_s, r.freeze_rate, r.timeout_rate,
                        r.graded_share, r.discomfort);
  csv.flush();
}

/// The sweep's baselines 1 and 3 (and 3 at `b3_alt_t_pred_s` when > 0), once: their rows of
/// sweep.csv (point -1) and one trade-off point each.
std::vector<PlotCurve> runSweepBaselines(const std::vector<PreparedScenario>& scenarios,
                                         const BatchSpec& spec, const EvalConfig& cfg,
                                         double b3_alt_t_pred_s, std::ofstream& csv) {
  std::vector<PlotCurve> points;
  std::vector<RunResult> runs =
      runLabelled(scenarios, spec, cfg, {Method::kBaseline1, Method::kBaseline3}, "");
  std::vector<std::string> names{"baseline1", "baseline3"};
  if (b3_alt_t_pred_s > 0.0) {
    auto alt = runLabelled(scenarios, spec, withBaseline3Horizon(cfg, b3_alt_t_pred_s),
                           {Method::kBaseline3}, baseline3AltName(b3_alt_t_pred_s));
    runs.insert(runs.end(), alt.begin(), alt.end());
    names.push_back(baseline3AltName(b3_alt_t_pred_s));
  }
  const auto rows = summarizeAll(scenarios, names, runs);
  const std::array<int, 3> colours = {0x000000, 0x00a000, 0xff8000};
  for (std::size_t k = 0; k < names.size(); ++k) {
    for (const SummaryRow& r : rows) {
      if (r.method == names[k]) {
        writeSweepRow(csv, -1, SweepPoint{}, r);
      }
    }
    const SummaryRow m = meanOverScenarios(rows, names[k]);
    writeSweepRow(csv, -1, SweepPoint{}, m);
    points.push_back(
        {names[k], {m.traversal_time_s}, {100.0 * m.collision_rate}, colours[k % 3], true});
    std::printf("sweep: %-14s collision %6.2f%%  traversal %6.2fs  freeze %5.1f%%\n",
                names[k].c_str(), 100.0 * m.collision_rate, m.traversal_time_s,
                100.0 * m.freeze_rate);
  }
  return points;
}

/// `cfg` with the proposed method's thresholds at sweep point `g` (number `i`).
/// @throws srq::ConfigError when the point's limits are not valid
EvalConfig sweepPointConfig(const EvalConfig& cfg, const SweepPoint& g, std::size_t i) {
  EvalConfig c = cfg;
  srq::planning::SpeedLimitOptions& lo = c.method(Method::kProposed).limits;
  lo.vehicle.c_th_min = g.c_th_min;
  lo.vehicle.c_th_max = g.c_th_max;
  lo.vehicle.v_occ_min_mps = g.v_occ_min;
  lo.pedestrian.v_occ_min_mps = std::min(g.v_occ_min, lo.pedestrian.v_occ_max_mps);
  std::string why;
  if (!lo.IsValid(&why)) {
    throw srq::ConfigError("--sweep point " + std::to_string(i) + ": " + why);
  }
  return c;
}

/// The Pareto front of the sweep's points (no other point has both fewer collisions and a
/// shorter traversal) as the trade-off curve.
PlotCurve paretoFront(const PlotCurve& prop) {
  std::vector<std::size_t> order(prop.x.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    order[k] = k;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return prop.x[a] < prop.x[b] || (prop.x[a] == prop.x[b] && prop.y[a] < prop.y[b]);
  });
  PlotCurve front{"proposed: front", {}, {}, 0x0000a0, false};
  for (std::size_t k : order) {
    if (front.y.empty() || prop.y[k] < front.y.back()) {
      front.x.push_back(prop.x[k]);
      front.y.push_back(prop.y[k]);
    }
  }
  return front;
}

/// The threshold sweep: the proposed method at every (c_th_min, c_th_max, v_occ_min) of the grid
/// (vehicle law's thresholds; v_occ_min of both classes), baselines 1 and 3 (two horizons) once;
/// sweep.csv (per scenario and mean over scenarios) and tradeoff.png (mean collision rate
/// against mean traversal time).
void runSweep(const std::vector<PreparedScenario>& scenarios, const BatchSpec& spec,
              const EvalConfig& cfg, const std::vector<SweepPoint>& grid, double b3_alt_t_pred_s,
              const std::string& out_dir) {
  std::ofstream csv(out_dir + "/sweep.csv");
  if (!csv) {
    throw srq::IoError(out_dir + "/sweep.csv: cannot write");
  }
  csv << "point,c_th_min,c_th_max,v_occ_min_mps,method,scenario,runs,collision_rate,"
         "traversal_time_s,freeze_rate,timeout_rate,graded_share,discomfort\n";
  PlotCurve prop{"proposed (sweep)", {}, {}, 0x0000ff, true};
  // Baselines once (their limits do not depend on the grid).
  std::vector<PlotCurve> points = runSweepBaselines(scenarios, spec, cfg, b3_alt_t_pred_s, csv);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const SweepPoint& g = grid[i];
    const EvalConfig c = sweepPointConfig(cfg, g, i);
    const auto runs = runLabelled(scenarios, spec, c, {Method::kProposed}, "");
    const auto rows = summarizeAll(scenarios, {"proposed"}, runs);
    for (const SummaryRow& r : rows) {
      writeSweepRow(csv, static_cast<int>(i), g, r);
    }
    const SummaryRow m = meanOverScenarios(rows, "proposed");
    writeSweepRow(csv, static_cast<int>(i), g, m);
    prop.x.push_back(m.traversal_time_s);
    prop.y.push_back(100.0 * m.collision_rate);
    std::printf(
        "sweep %2zu/%zu: c_th %g..%g v_occ_min %g: collision %6.2f%%  traversal %6.2fs  "
        "freeze %5.1f%%\n",
        i + 1, grid.size(), g.c_th_min, g.c_th_max, g.v_occ_min, 100.0 * m.collision_rate,
        m.traversal_time_s, 100.0 * m.freeze_rate);
    std::fflush(stdout);
  }
  // The sweep's points, and its Pareto front as the trade-off curve.
  prop.line = false;
  points.insert(points.begin(), paretoFront(prop));
  points.insert(points.begin(), prop);
  writeLinePlot(
      out_dir + "/tradeoff.png",
      "mean over scenarios, " + std::to_string(spec.runs) + " runs per point and scenario",
      "traversal time [s]", "collision [%]", points, {});
}

/// srq-eval's command line.
struct CliOptions {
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
  bool sweep = false;
  std::string sweep_c_th_min = "500,2000";
  std::string sweep_c_th_max = "20000,60000";
  std::string sweep_v_occ_min = "1.0,1.5,2.5";
  double b3_alt_t_pred_s = 3.0;
};

/// Declares srq-eval's options on `app`; parsing writes them into `o`.
void addOptions(CLI::App& app, CliOptions& o) {
  app.add_option("--scenarios", o.scenarios_dir, "directory of scenario *.yaml files")->required();
  app.add_option("--runs", o.runs, "runs per scenario and method")->check(CLI::NonNegativeNumber);
  app.add_option("--methods", o.methods_list,
                 "comma-separated: proposed,baseline1,baseline2,baseline3,proposed-memory "
                 "(proposed with the occlusion memory across frames)");
  app.add_option("--seed", o.seed, "base seed; every run's draws derive from (seed, run)");
  app.add_option("--sensing", o.sensing,
                 "fast (footprints into the visibility raster) or lidar "
                 "(simulated lidar through the mapping stage)")
      ->check(CLI::IsMember({"fast", "lidar"}));
  app.add_option("--config", o.config_file, "simulator config (eval/config/eval.yaml)");
  app.add_option("--threads", o.threads, "worker threads")->check(CLI::PositiveNumber);
  app.add_flag("--no-replay", o.no_replay,
               "recompute every frame (no replay of the agent-free run; results are identical)");
  app.add_option("--compare-sensing", o.compare_runs,
                 "also compare fast and lidar sensing on this many runs per scenario "
                 "(writes sensing_comparison.md)");
  app.add_flag("--dump-frames", o.dump_frames,
               "write agent_free_frames.csv: every frame of each method's agent-free run");
  app.add_flag("--sweep", o.sweep,
               "threshold sweep instead of the tables: the proposed method over the grid "
               "--sweep-c-th-min x --sweep-c-th-max x --sweep-v-occ-min, baselines 1 and 3 once; "
               "writes sweep.csv and tradeoff.png");
  app.add_option("--sweep-c-th-min", o.sweep_c_th_min,
                 "vehicle c_th_min values [m^3/s], comma-separated");
  app.add_option("--sweep-c-th-max", o.sweep_c_th_max,
                 "vehicle c_th_max values [m^3/s], comma-separated");
  app.add_option("--sweep-v-occ-min", o.sweep_v_occ_min,
                 "v_occ_min values [m/s] (both classes), comma-separated");
  app.add_option("--baseline3-alt-t-pred", o.b3_alt_t_pred_s,
                 "also run baseline 3 at this set-based horizon T_pred [s] (0: not)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o.out_dir, "output directory")->required();
}

/// The batch the command line asks for.
/// @throws srq::ConfigError on an unknown method in --methods
BatchSpec batchSpecOf(const CliOptions& o) {
  BatchSpec spec;
  spec.methods.clear();
  for (const std::string& m : splitList(o.methods_list)) {
    const auto parsed = parseMethod(m);
    if (!parsed) {
      throw srq::ConfigError("--methods: unknown method '" + m + "'");
    }
    spec.methods.push_back(*parsed);
  }
  spec.runs = o.runs;
  spec.seed = o.seed;
  spec.threads = o.threads;
  spec.use_replay = !o.no_replay;
  spec.dump_agent_free_frames = o.dump_frames;
  return spec;
}

/// Every scenario file of `dir`, prepared.
/// @throws srq::InputError when `dir` holds none
std::vector<PreparedScenario> loadScenarios(const std::string& dir) {
  std::vector<PreparedScenario> scenarios;
  for (const std::string& f : listScenarioFiles(dir)) {
    scenarios.push_back(prepareScenario(loadScenario(f)));
  }
  if (scenarios.empty()) {
    throw srq::InputError(dir + ": no *.yaml scenario files");
  }
  return scenarios;
}

/// --sweep: the grid of the --sweep-* lists, the sweep and its one-line report.
void runSweepMode(const CliOptions& o, const EvalConfig& cfg, const BatchSpec& spec,
                  const std::vector<PreparedScenario>& scenarios) {
  std::vector<SweepPoint> grid;
  for (double a : splitNumbers(o.sweep_c_th_min, "--sweep-c-th-min")) {
    for (double b : splitNumbers(o.sweep_c_th_max, "--sweep-c-th-max")) {
      for (double v : splitNumbers(o.sweep_v_occ_min, "--sweep-v-occ-min")) {
        grid.push_back({a, b, v});
      }
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  runSweep(scenarios, spec, cfg, grid, o.b3_alt_t_pred_s, o.out_dir);
  std::printf("srq-eval: sweep of %zu points x %d runs in %.0f s -> %s/sweep.csv, tradeoff.png\n",
              grid.size(), o.runs,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              o.out_dir.c_str());
}

/// agent_free_frames.csv: every frame of the agent-free runs (--dump-frames).
void writeFramesCsv(const std::string& file, const std::vector<FrameRow>& frames) {
  std::ofstream f(file);
  f << "scenario,method,t_s,s_m,v_mps,a_mps2,risk_max,cluster_risk,clusters,v_limit_here_mps,"
       "v_limit_min_ahead_mps,stop_s_m,plan_v_end_mps,plan_status,risk_ms\n";
  for (const FrameRow& r : frames) {
    f << r.scenario << "," << r.method << "," << r.t_s << "," << r.s_m << "," << r.v_mps << ","
      << r.a_mps2 << "," << r.risk_max << "," << r.cluster_risk << "," << r.clusters << ","
      << r.v_limit_here_mps << "," << r.v_limit_min_ahead_mps << "," << r.stop_s_m << ","
      << r.plan_v_end_mps << "," << r.plan_status << "," << r.risk_ms << "\n";
  }
}

/// The summary rows on stdout, one line per scenario and method.
void printSummary(const std::vector<SummaryRow>& rows) {
  for (const SummaryRow& r : rows) {
    std::printf(
        "%-22s %-10s runs %4d  collision %6.2f%%  discomfort %.4f  traversal %6.2fs  "
        "freeze %6.2f%%  timeout %6.2f%%  graded %5.1f%% of %.1fs  risk %.3f ms\n",
        r.scenario.c_str(), r.method.c_str(), r.runs, 100.0 * r.collision_rate, r.discomfort,
        r.traversal_time_s, 100.0 * r.freeze_rate, 100.0 * r.timeout_rate, 100.0 * r.graded_share,
        r.limited_s, r.risk_time_ms);
  }
}

/// The tables (default mode): the batch (and baseline 3 at the second horizon), summary.csv,
/// runs.csv, table1.md, table2.md, the plots and, when asked, the sensing comparison.
void runTables(const CliOptions& o, const EvalConfig& cfg, const BatchSpec& spec,
               const std::vector<PreparedScenario>& scenarios) {
  ProgressBar bar(isatty(STDERR_FILENO) != 0);
  const auto t0 = std::chrono::steady_clock::now();
  BatchResult result =
      runBatch(scenarios, spec, cfg, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  const bool has_b3 =
      std::find(spec.methods.begin(), spec.methods.end(), Method::kBaseline3) != spec.methods.end();
  if (has_b3 && o.b3_alt_t_pred_s > 0.0) {
    auto alt = runLabelled(scenarios, spec, withBaseline3Horizon(cfg, o.b3_alt_t_pred_s),
                           {Method::kBaseline3}, baseline3AltName(o.b3_alt_t_pred_s));
    result.runs.insert(result.runs.end(), alt.begin(), alt.end());
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::vector<std::string> names;
  for (Method m : spec.methods) {
    names.emplace_back(toString(m));
    if (m == Method::kBaseline3 && o.b3_alt_t_pred_s > 0.0) {
      names.push_back(baseline3AltName(o.b3_alt_t_pred_s));
    }
  }
  const auto rows = summarizeAll(scenarios, names, result.runs);
  writeSummaryCsv(o.out_dir + "/summary.csv", rows);
  writeRunsCsv(o.out_dir + "/runs.csv", result.runs);
  writeRunsCsv(o.out_dir + "/agent_free_runs.csv", result.agent_free);
  if (o.dump_frames) {
    writeFramesCsv(o.out_dir + "/agent_free_frames.csv", result.frames);
  }
  std::ostringstream note;
  note << o.runs << " runs per scenario and method, seed " << o.seed << ", " << o.sensing
       << " sensing, config " << cfg.source << ", " << o.threads << " threads, " << wall_s
       << " s wall. Paper: CARLA, 500 runs.";
  writeTable1(o.out_dir + "/table1.md", rows, note.str());
  writeTable2(o.out_dir + "/table2.md", rows,
              note.str() +
                  " Risk time: wall time of assessRisk() per frame, measured inside "
                  "the runs (threads share the machine with the rest of the run).");
  writeScenarioPlots(o.out_dir, scenarios, spec.methods, result);
  if (o.compare_runs > 0) {
    writeSensingComparison(o.out_dir + "/sensing_comparison.md", scenarios, spec, cfg,
                           o.compare_runs);
  }
  std::cout << "srq-eval: " << result.runs.size() << " runs in " << wall_s << " s -> " << o.out_dir
            << "/summary.csv\n";
  printSummary(rows);
}

/// Config, batch and scenarios from the command line, then the sweep or the tables.
void runEval(const CliOptions& o) {
  EvalConfig cfg = loadEvalConfig(o.config_file);
  cfg.eval.sensing.mode = o.sensing == "lidar" ? SensingMode::kLidar : SensingMode::kFast;
  const BatchSpec spec = batchSpecOf(o);
  const std::vector<PreparedScenario> scenarios = loadScenarios(o.scenarios_dir);
  std::filesystem::create_directories(o.out_dir);
  if (o.sweep) {
    runSweepMode(o, cfg, spec, scenarios);
  } else {
    runTables(o, cfg, spec, scenarios);
  }
}

}  // namespace

int main(int argc, char** argv) {
  srq::keepFreedHeapMemory();  // frame buffers reuse their pages (srq/base/heap.hpp)
  CLI::App app{"srq-eval: closed-loop evaluation against the paper's Table 1 and Table 2"};
  CliOptions options;
  addOptions(app, options);
  CLI11_PARSE(app, argc, argv);
  try {
    runEval(options);
  } catch (const srq::Error& e) {
    std::cerr << "srq-eval: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "srq-eval: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
