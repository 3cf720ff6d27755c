#pragma once
// Output files of srq-eval: summary.csv, runs.csv, table1.md, table2.md (paper Tables 1 and 2
// beside ours) and the v-s / a-s plots of scenario 1 (paper Fig. 5).

#include <string>
#include <vector>

#include "srq/eval/episode.hpp"
#include "srq/eval/metrics.hpp"

namespace srq::eval {

/// Exact header of summary.csv: freeze_rate counts occlusion freezes (stopped >= 5 s under an
/// occlusion limit), timeout_rate the runs not through in time; graded_share is the share of the
/// cluster-limited time strictly between v_occ_min and v_occ_max, limited_s that time per run.
inline constexpr const char* kSummaryHeader =
    "scenario,method,runs,collision_rate,discomfort,traversal_time_s,freeze_rate,risk_time_ms,"
    "timeout_rate,graded_share,limited_s";

/// The paper's Table 1 / Table 2 entry for (paper scenario 1..5, method), if it has one.
struct PaperFigures {
  bool has_table1 = false;
  double collision_rate = 0.0;  ///< [0..1]
  double discomfort = 0.0;
  double traversal_time_s = 0.0;
  double freeze_rate = 0.0;  ///< [0..1]
  bool has_table2 = false;
  double risk_time_ms = 0.0;
};
PaperFigures paperFigures(int sc, const std::string& method);

/// One row per scenario (in order) and method (in order) with any runs.
std::vector<SummaryRow> summarizeAll(const std::vector<PreparedScenario>& scenarios,
                                     const std::vector<std::string>& methods,
                                     const std::vector<RunResult>& runs);

/// @throws IoError naming the file when it cannot be written.
void writeSummaryCsv(const std::string& file, const std::vector<SummaryRow>& rows);
void writeRunsCsv(const std::string& file, const std::vector<RunResult>& runs);
/// Table 1 layout: per scenario the methods' collision rate, discomfort, traversal time and
/// freeze rate, ours with the paper's value in brackets.
void writeTable1(const std::string& file, const std::vector<SummaryRow>& rows,
                 const std::string& note);
/// Table 2 layout: mean risk computation time per frame for proposed, baseline 2, baseline 3 per
/// scenario, the speed-up of proposed over baseline 2, ours with the paper's in brackets.
void writeTable2(const std::string& file, const std::vector<SummaryRow>& rows,
                 const std::string& note);

/// One curve of a profile plot.
struct PlotCurve {
  std::string label;
  std::vector<double> x, y;
  int bgr = 0xff0000;    ///< colour 0xBBGGRR
  bool markers = false;  ///< also draw a filled circle at every point (a single point is drawn too)
  bool line = true;      ///< join the points
};
/// A line plot as PNG (OpenCV), optional horizontal guide lines (the paper's a_th in magenta).
/// @throws IoError when the file cannot be written.
void writeLinePlot(const std::string& file, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::vector<PlotCurve>& curves,
                   const std::vector<double>& guides_y);

}  // namespace srq::eval
