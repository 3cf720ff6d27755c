#include "srq/eval/report.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "srq/base/errors.hpp"
#include "srq/base/format.hpp"

namespace srq::eval {
namespace {

std::ofstream openOut(const std::string& file) {
  std::ofstream f(file);
  if (!f) {
    throw IoError(file + ": cannot open for writing");
  }
  return f;
}

std::string prettyMethod(const std::string& m) {
  static const std::map<std::string, std::string> kPretty = {
      {"proposed", "Proposed"},
      {"baseline1", "Baseline 1"},
      {"baseline2", "Baseline 2"},
      {"baseline3", "Baseline 3"},
      {"baseline3_t3", "Baseline 3 (T_pred 3 s)"}};
  const auto it = kPretty.find(m);
  return it != kPretty.end() ? it->second : m;
}

}  // namespace

PaperFigures paperFigures(int sc, const std::string& method) {
  // Paper Table 1 (CARLA, 500 runs each) and Table 2 (mean computation time).
  struct T1 {
    double col, dis, trav, frz;
  };
  static const std::map<std::pair<int, std::string>, T1> t1 = {
      {{1, "proposed"}, {0.060, 0.0251, 20.63, 0.0}},
      {{1, "baseline1"}, {0.158, 0.0663, 14.22, 0.0}},
      {{1, "baseline3"}, {0.000, 0.0237, 31.54, 0.70}},
      {{2, "proposed"}, {0.002, 0.0008, 16.82, 0.0}},
      {{2, "baseline1"}, {0.006, 0.0009, 15.00, 0.0}},
      {{2, "baseline3"}, {0.000, 0.0008, 27.31, 0.006}},
      {{3, "proposed"}, {0.014, 0.0009, 12.97, 0.0}},
      {{3, "baseline1"}, {0.086, 0.0047, 8.75, 0.0}},
      {{3, "baseline3"}, {0.000, 0.0008, 21.63, 0.0}},
      {{4, "proposed"}, {0.004, 0.0004, 17.4, 0.0}},
      {{4, "baseline1"}, {0.012, 0.0020, 11.1, 0.0}},
      {{4, "baseline3"}, {0.000, 0.0003, 27.6, 0.0}},
      {{5, "proposed"}, {0.100, 0.0065, 13.78, 0.0}},
      {{5, "baseline1"}, {0.240, 0.0186, 12.58, 0.0}},
      {{5, "baseline3"}, {0.000, 0.0012, 30.3, 0.978}},
  };
  static const std::map<std::pair<int, std::string>, double> t2 = {
      {{1, "proposed"}, 1.3029},   {{2, "proposed"}, 1.5005},   {{3, "proposed"}, 1.6467},
      {{4, "proposed"}, 2.6913},   {{1, "baseline2"}, 26.2528}, {{2, "baseline2"}, 18.6865},
      {{3, "baseline2"}, 32.0241}, {{4, "baseline2"}, 39.9024}, {{1, "baseline3"}, 1.2693},
      {{2, "baseline3"}, 1.3453},  {{3, "baseline3"}, 1.4322},  {{4, "baseline3"}, 2.3604},
  };
  PaperFigures p;
  if (auto it = t1.find({sc, method}); it != t1.end()) {
    p.has_table1 = true;
    p.collision_rate = it->second.col;
    p.discomfort = it->second.dis;
    p.traversal_time_s = it->second.trav;
    p.freeze_rate = it->second.frz;
  }
  if (auto it = t2.find({sc, method}); it != t2.end()) {
    p.has_table2 = true;
    p.risk_time_ms = it->second;
  }
  return p;
}

std::vector<SummaryRow> summarizeAll(const std::vector<PreparedScenario>& scenarios,
                                     const std::vector<std::string>& methods,
                                     const std::vector<RunResult>& runs) {
  std::vector<SummaryRow> rows;
  for (const PreparedScenario& ps : scenarios) {
    for (const std::string& m : methods) {
      SummaryRow row = summarize(runs, ps.scenario.name, ps.scenario.paper_scenario, m,
                                 ps.scenario.time_limit_s);
      if (row.runs > 0) {
        rows.push_back(row);
      }
    }
  }
  return rows;
}

void writeSummaryCsv(const std::string& file, const std::vector<SummaryRow>& rows) {
  std::ofstream f = openOut(file);
  f << kSummaryHeader << "\n";
  for (const SummaryRow& r : rows) {
    f << r.scenario << "," << r.method << "," << r.runs << ","
      << formatted("%.4f", r.collision_rate) << "," << formatted("%.5f", r.discomfort) << ","
      << formatted("%.3f", r.traversal_time_s) << "," << formatted("%.4f", r.freeze_rate) << ","
      << formatted("%.4f", r.risk_time_ms) << "," << formatted("%.4f", r.timeout_rate) << ","
      << formatted("%.4f", r.graded_share) << "," << formatted("%.3f", r.limited_s) << "\n";
  }
}

void writeRunsCsv(const std::string& file, const std::vector<RunResult>& runs) {
  std::ofstream f = openOut(file);
  f << "scenario,method,run,seed,collided,frozen,through,through_time_s,duration_s,discomfort,"
       "risk_time_ms,frames,computed_frames,agent_speed_mps,meet_offset_s,release_time_s,"
       "first_detect_s,min_speed_mps,max_decel_mps2,plan_failures,timed_out,limited_s,graded_s\n";
  for (const RunResult& r : runs) {
    f << r.scenario << "," << r.method << "," << r.run << "," << r.seed << "," << r.collided << ","
      << r.frozen << "," << r.through << "," << formatted("%.3f", r.through_time_s) << ","
      << formatted("%.3f", r.duration_s) << "," << formatted("%.5f", r.discomfort) << ","
      << formatted("%.4f", r.risk_time_ms) << "," << r.frames << "," << r.computed_frames << ","
      << formatted("%.3f", r.agent_speed_mps) << "," << formatted("%.3f", r.meet_offset_s) << ","
      << formatted("%.2f", r.release_time_s) << "," << formatted("%.2f", r.first_detect_s) << ","
      << formatted("%.3f", r.min_speed_mps) << "," << formatted("%.3f", r.max_decel_mps2) << ","
      << r.plan_failures << "," << r.timed_out << "," << formatted("%.2f", r.limited_s) << ","
      << formatted("%.2f", r.graded_s) << "\n";
  }
}

void writeTable1(const std::string& file, const std::vector<SummaryRow>& rows,
                 const std::string& note) {
  std::ofstream f = openOut(file);
  f << "# Table 1: performance comparison (ours, paper in brackets)\n\n" << note << "\n\n";
  f << "| Scenario | Method | Runs | Collision rate | Discomfort score | Traversal time | Freeze "
       "rate | Timeouts | Graded share |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const SummaryRow& r : rows) {
    const PaperFigures p = paperFigures(r.paper_scenario, r.method);
    auto cell = [&](const std::string& ours, const std::string& paper) {
      return p.has_table1 ? ours + " (" + paper + ")" : ours;
    };
    f << "| " << (r.paper_scenario > 0 ? std::to_string(r.paper_scenario) + " " : "") << r.scenario
      << " | " << prettyMethod(r.method) << " | " << r.runs << " | "
      << cell(formatted("%.2f%%", 100.0 * r.collision_rate),
              formatted("%.2f%%", 100.0 * p.collision_rate))
      << " | " << cell(formatted("%.4f", r.discomfort), formatted("%.4f", p.discomfort)) << " | "
      << cell(formatted("%.2fs", r.traversal_time_s), formatted("%.2fs", p.traversal_time_s))
      << " | "
      << cell(formatted("%.2f%%", 100.0 * r.freeze_rate),
              formatted("%.2f%%", 100.0 * p.freeze_rate))
      << " | " << formatted("%.2f%%", 100.0 * r.timeout_rate) << " | "
      << (r.limited_s > 0.0 ? formatted("%.1f%%", 100.0 * r.graded_share) + " of " +
                                  formatted("%.1fs", r.limited_s)
                            : std::string("-"))
      << " |\n";
  }
}

void writeTable2(const std::string& file, const std::vector<SummaryRow>& rows,
                 const std::string& note) {
  std::ofstream f = openOut(file);
  // Columns: scenarios in row order.
  std::vector<std::pair<std::string, int>> scen;
  for (const SummaryRow& r : rows) {
    if (scen.empty() || scen.back().first != r.scenario) {
      scen.emplace_back(r.scenario, r.paper_scenario);
    }
  }
  auto find = [&](const std::string& sc, const std::string& m) -> const SummaryRow* {
    for (const SummaryRow& r : rows) {
      if (r.scenario == sc && r.method == m) {
        return &r;
      }
    }
    return nullptr;
  };
  f << "# Table 2: mean risk computation time per frame (ours, paper in brackets)\n\n"
    << note << "\n\n| Method |";
  for (const auto& s : scen) {
    f << " " << s.first << " |";
  }
  f << "\n|---|";
  for (std::size_t i = 0; i < scen.size(); ++i) {
    f << "---|";
  }
  f << "\n";
  for (const char* m : {"proposed", "baseline2", "baseline3"}) {
    f << "| " << prettyMethod(m) << " |";
    for (const auto& s : scen) {
      const SummaryRow* r = find(s.first, m);
      const PaperFigures p = paperFigures(s.second, m);
      f << " " << (r != nullptr ? formatted("%.3f ms", r->risk_time_ms) : std::string("-"))
        << (p.has_table2 ? " (" + formatted("%.4f ms", p.risk_time_ms) + ")" : std::string())
        << " |";
    }
    f << "\n";
  }
  f << "| Speed-up baseline 2 / proposed |";
  for (const auto& s : scen) {
    const SummaryRow* a = find(s.first, "proposed");
    const SummaryRow* b = find(s.first, "baseline2");
    const PaperFigures pa = paperFigures(s.second, "proposed");
    const PaperFigures pb = paperFigures(s.second, "baseline2");
    f << " "
      << (a != nullptr && b != nullptr && a->risk_time_ms > 0.0
              ? formatted("%.1fx", b->risk_time_ms / a->risk_time_ms)
              : std::string("-"))
      << (pa.has_table2 && pb.has_table2
              ? " (" + formatted("%.1fx", pb.risk_time_ms / pa.risk_time_ms) + ")"
              : std::string())
      << " |";
  }
  f << "\n";
}

}  // namespace srq::eval
