#pragma once
// Fast sensing against lidar sensing, and the per-scenario profile plots.

#include <string>
#include <vector>

#include "srq/eval/batch.hpp"

namespace srq::eval {

/// Agreement of two visibility rasters: over the cells of `a` whose centre lies within range_m of
/// the sensor, the share whose VISIBLE/not-VISIBLE state equals `b` at the same point, and the
/// intersection over union of the two visible sets.
struct GridAgreement {
  std::size_t cells = 0;
  double agreement = 0.0;    ///< [0..1]
  double visible_iou = 0.0;  ///< [0..1]
  std::size_t visible_a = 0, visible_b = 0;
};
GridAgreement compareGrids(const VisibilityGrid& a, const VisibilityGrid& b,
                           const Position2d& sensor_xy_m, double range_m);

/// Runs `runs` runs of every scenario and method in both modes and the agent-free trajectory of
/// the first method through both sensors, and writes a Markdown report.
void writeSensingComparison(const std::string& file, const std::vector<PreparedScenario>& scenarios,
                            const BatchSpec& spec, const EvalConfig& config, int runs);

/// v-s and a-s plots (paper Fig. 5) of run 0 of every scenario: OUT/<scenario>_vs.png and
/// OUT/<scenario>_as.png, one curve per method, a_th = +-4 m/s^2 in magenta.
void writeScenarioPlots(const std::string& out_dir, const std::vector<PreparedScenario>& scenarios,
                        const std::vector<Method>& methods, const BatchResult& result);

}  // namespace srq::eval
