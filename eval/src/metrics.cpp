#include "srq/eval/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace srq::eval {

double discomfortPiecewiseConstant(const std::vector<double>& a_mps2, double dt_s,
                                   double a_th_mps2) {
  if (a_mps2.empty()) {
    return 0.0;
  }
  double sum = 0.0;
  for (double a : a_mps2) {
    sum += std::max(0.0, std::abs(a) - a_th_mps2);
  }
  // (1/T) sum(...) dt with T = n dt: the dt cancels.
  (void)dt_s;
  return sum / static_cast<double>(a_mps2.size());
}

SummaryRow summarize(const std::vector<RunResult>& runs, const std::string& scenario,
                     int paper_scenario, const std::string& method, double time_limit_s) {
  SummaryRow row;
  row.scenario = scenario;
  row.paper_scenario = paper_scenario;
  row.method = method;
  int n = 0;
  int collisions = 0;
  int freezes = 0;
  int timeouts = 0;
  double limited = 0.0;
  double graded = 0.0;
  int traversal_n = 0;
  double traversal = 0.0;
  double discomfort = 0.0;
  double risk_ms = 0.0;
  for (const RunResult& r : runs) {
    if (r.scenario != scenario || r.method != method) {
      continue;
    }
    ++n;
    collisions += r.collided ? 1 : 0;
    freezes += r.frozen ? 1 : 0;
    timeouts += r.timed_out ? 1 : 0;
    limited += r.limited_s;
    graded += r.graded_s;
    discomfort += r.discomfort;
    risk_ms += r.risk_time_ms;
    if (!r.collided) {
      traversal += r.timed_out ? time_limit_s : r.through_time_s;
      ++traversal_n;
    }
  }
  row.runs = n;
  if (n > 0) {
    row.collision_rate = static_cast<double>(collisions) / n;
    row.freeze_rate = static_cast<double>(freezes) / n;
    row.timeout_rate = static_cast<double>(timeouts) / n;
    row.limited_s = limited / n;
    row.discomfort = discomfort / n;
    row.risk_time_ms = risk_ms / n;
  }
  row.traversal_time_s = traversal_n > 0 ? traversal / traversal_n : 0.0;
  row.graded_share = limited > 0.0 ? graded / limited : 0.0;
  return row;
}

}  // namespace srq::eval
