#include "srq/eval/sensing_compare.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"
#include "srq/eval/report.hpp"
#include "srq/services/palette.hpp"

namespace srq::eval {

GridAgreement compareGrids(const VisibilityGrid& a, const VisibilityGrid& b,
                           const Position2d& sensor_xy_m, double range_m) {
  GridAgreement g;
  std::size_t same = 0;
  std::size_t both = 0;
  std::size_t either = 0;
  for (int j = 0; j < a.geometry.height; ++j) {
    for (int i = 0; i < a.geometry.width; ++i) {
      const CellIndex c(i, j);
      const Position2d p = a.geometry.cellCenter(c);
      if ((p - sensor_xy_m).norm() > range_m) {
        continue;
      }
      ++g.cells;
      const bool va = a.at(c) == CellState::kVisible;
      const bool vb = b.stateAt(p) == CellState::kVisible;
      same += va == vb ? 1 : 0;
      both += va && vb ? 1 : 0;
      either += va || vb ? 1 : 0;
      g.visible_a += va ? 1 : 0;
      g.visible_b += vb ? 1 : 0;
    }
  }
  g.agreement = g.cells > 0 ? static_cast<double>(same) / static_cast<double>(g.cells) : 1.0;
  g.visible_iou = either > 0 ? static_cast<double>(both) / static_cast<double>(either) : 1.0;
  return g;
}

namespace {

/// Sums over the compared frames of one scenario's agent-free trajectory.
struct AgreementSums {
  double agree = 0.0, iou = 0.0, vis_f = 0.0, vis_l = 0.0;
  int n = 0;
};

/// The world of scenario `sc` at time `t`: `shapes` (its occluders) plus the scripted vehicles.
WorldShapes worldAt(const Scenario& sc, const WorldShapes& shapes, double t) {
  WorldShapes w = shapes;
  for (const ScriptedVehicle& v : sc.vehicles) {
    OrientedBox b;
    const double u = std::min(v.start_u_m + v.speed_mps * t, v.path.length_m());
    b.center_m = v.path.pointAt(u);
    b.yaw_rad = v.path.headingAt(u);
    b.length_m = v.length_m;
    b.width_m = v.width_m;
    b.height_m = v.height_m;
    w.statics.push_back(toPrism(b));
  }
  return w;
}

/// Fast against lidar visibility along the agent-free trajectory `af` of scenario `sc`.
AgreementSums agreementAlong(const Scenario& sc, const RunResult& af, const EvalConfig& fast,
                             const EvalConfig& lidar, const EvalConfig& config) {
  Sensor sf(fast.eval.sensing, fast.mapping);
  Sensor sl(lidar.eval.sensing, lidar.mapping);
  WorldShapes shapes;
  for (const Occluder& o : sc.occluders) {
    shapes.statics.push_back(o.prism);
  }
  const int spf =
      static_cast<int>(std::lround(config.eval.sim.replan_period_s / config.eval.sim.step_s));
  AgreementSums sums;
  for (std::size_t k = 0, frame = 0; k < af.trace_s_m.size();
       k += static_cast<std::size_t>(spf), ++frame) {
    const double su = af.trace_s_m[k];
    const double t = static_cast<double>(k + 1) * config.eval.sim.step_s;
    const WorldShapes w = worldAt(sc, shapes, t);
    const Position2d xy = sc.route.path().pointAt(su);
    const double yaw = sc.route.path().headingAt(su);
    const Position3d sensor(xy.x() + sc.ego.sensor_forward_m * std::cos(yaw),
                            xy.y() + sc.ego.sensor_forward_m * std::sin(yaw),
                            sc.ego.sensor_height_m);
    // The lidar pipeline fuses frames: feed every frame, compare every 10th.
    const SensingResult gl = sl.sense(w, sensor, xy, yaw);
    if (frame % 10 != 0) {
      continue;
    }
    const SensingResult gf = sf.sense(w, sensor, xy, yaw);
    const GridAgreement g =
        compareGrids(gf.grid, gl.grid, sensor.head<2>(), config.eval.sensing.range_m);
    sums.agree += g.agreement;
    sums.iou += g.visible_iou;
    sums.vis_f += static_cast<double>(g.visible_a);
    sums.vis_l += static_cast<double>(g.visible_b);
    ++sums.n;
  }
  return sums;
}

/// The run-metrics table: each (scenario, method) in both modes, and how many runs end alike.
void writeRunMetrics(std::ofstream& f, const std::vector<PreparedScenario>& scenarios,
                     const BatchSpec& s, const BatchResult& rf, const BatchResult& rl, int runs) {
  f << "\n## Run metrics, same draws in both modes (" << runs << " runs each)\n\n"
    << "| Scenario | Method | collisions fast | collisions lidar | traversal fast [s] | "
       "traversal lidar [s] | discomfort fast | discomfort lidar | same outcome |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> names;
  for (Method m : s.methods) {
    names.emplace_back(toString(m));
  }
  const auto sf = summarizeAll(scenarios, names, rf.runs);
  const auto sl = summarizeAll(scenarios, names, rl.runs);
  for (std::size_t i = 0; i < sf.size() && i < sl.size(); ++i) {
    int same = 0;
    int total = 0;
    for (std::size_t k = 0; k < rf.runs.size(); ++k) {
      if (rf.runs[k].scenario == sf[i].scenario && rf.runs[k].method == sf[i].method) {
        ++total;
        same +=
            (rf.runs[k].collided == rl.runs[k].collided && rf.runs[k].frozen == rl.runs[k].frozen)
                ? 1
                : 0;
      }
    }
    f << formatted("| %s | %s | %.0f | %.0f | %.2f | %.2f | %.4f | %.4f | %d/%d |\n",
                   sf[i].scenario.c_str(), sf[i].method.c_str(), sf[i].collision_rate * sf[i].runs,
                   sl[i].collision_rate * sl[i].runs, sf[i].traversal_time_s,
                   sl[i].traversal_time_s, sf[i].discomfort, sl[i].discomfort, same, total);
  }
}

}  // namespace

void writeSensingComparison(const std::string& file, const std::vector<PreparedScenario>& scenarios,
                            const BatchSpec& spec, const EvalConfig& config, int runs) {
  std::ofstream f(file);
  if (!f) {
    throw IoError(file + ": cannot open for writing");
  }
  EvalConfig fast = config;
  fast.eval.sensing.mode = SensingMode::kFast;
  EvalConfig lidar = config;
  lidar.eval.sensing.mode = SensingMode::kLidar;
  BatchSpec s = spec;
  s.runs = runs;
  s.trace_first_run = true;
  const BatchResult rf = runBatch(scenarios, s, fast);
  const BatchResult rl = runBatch(scenarios, s, lidar);
  f << "# Fast sensing vs lidar sensing\n\n"
       "Fast: occluder footprints rasterised into mapping::computeVisibility. Lidar: "
    << lidar.eval.sensing.lidar.channels << "-beam simulated lidar ("
    << lidar.eval.sensing.lidar.azimuth_step_deg
    << " deg azimuth step) through mapping::MappingPipeline (preprocess, OctoMap "
    << lidar.mapping.octomap.resolution_m << " m, visibility raster "
    << lidar.eval.sensing.resolution_m << " m).\n\n";
  f << "## Visibility agreement along the agent-free trajectory of " << toString(spec.methods[0])
    << " (every 10th frame; cells within " << config.eval.sensing.range_m << " m)\n\n"
    << "| Scenario | frames | agreement | visible IoU | visible cells fast | visible cells lidar "
       "|\n|---|---|---|---|---|---|\n";
  const std::size_t n_m = s.methods.size();
  for (std::size_t si = 0; si < scenarios.size(); ++si) {
    const Scenario& sc = scenarios[si].scenario;
    const AgreementSums a = agreementAlong(sc, rf.agent_free[si * n_m], fast, lidar, config);
    if (a.n > 0) {
      f << formatted("| %s | %d | %.3f | %.3f | %.0f | %.0f |\n", sc.name.c_str(), a.n,
                     a.agree / a.n, a.iou / a.n, a.vis_f / a.n, a.vis_l / a.n);
    }
  }
  writeRunMetrics(f, scenarios, s, rf, rl, runs);
}

void writeScenarioPlots(const std::string& out_dir, const std::vector<PreparedScenario>& scenarios,
                        const std::vector<Method>& methods, const BatchResult& result) {
  const std::size_t n_m = methods.size();
  if (n_m == 0 || scenarios.empty()) {
    return;
  }
  const std::size_t n_runs = result.runs.size() / (scenarios.size() * n_m);
  auto colourOf = [](Method m) {  // the palette's plot series, one per method
    namespace palette = services::palette;
    switch (m) {
      case Method::kProposed:
        return palette::bgrHex(palette::kSeries[0]);  // blue
      case Method::kBaseline1:
        return palette::bgrHex(palette::kSeries[1]);  // red
      case Method::kBaseline2:
        return palette::bgrHex(palette::kSeries[2]);  // green
      case Method::kBaseline3:
        return palette::bgrHex(palette::kSeries[3]);  // orange
      case Method::kProposedMemory:
        return palette::bgrHex(palette::kSeries[4]);
    }
    return 0;
  };
  for (std::size_t si = 0; si < scenarios.size(); ++si) {
    std::vector<PlotCurve> vs;
    std::vector<PlotCurve> as;
    for (std::size_t mi = 0; mi < n_m; ++mi) {
      const RunResult* r =
          n_runs > 0 ? &result.runs[(si * n_m + mi) * n_runs] : &result.agent_free[si * n_m + mi];
      if (r->trace_s_m.empty()) {
        continue;
      }
      std::string label(toString(methods[mi]));
      if (r->collided) {
        label += " (coll.)";
      } else if (r->frozen) {
        label += " (freeze)";
      }
      vs.push_back({label, r->trace_s_m, r->trace_v_mps, colourOf(methods[mi])});
      as.push_back({label, r->trace_s_m, r->trace_a_mps2, colourOf(methods[mi])});
    }
    if (vs.empty()) {
      continue;
    }
    const Scenario& sc = scenarios[si].scenario;
    const std::string title = sc.name + (n_runs > 0 ? ", run 0" : ", agent-free run");
    writeLinePlot(out_dir + "/" + sc.name + "_vs.png", title + ": v-s", "s [m]", "v [m/s]", vs, {});
    writeLinePlot(out_dir + "/" + sc.name + "_as.png", title + ": a-s", "s [m]", "a [m/s^2]", as,
                  {4.0, -4.0});
  }
}

}  // namespace srq::eval
