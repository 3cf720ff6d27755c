#pragma once
// Per-run metrics and their aggregation into the paper's Table 1 / Table 2 columns (paper V-B).

#include <string>
#include <vector>

namespace srq::eval {

/// Discomfort score (paper V-B, from Yu et al. 2019) of a piecewise-constant acceleration trace:
/// (1/T) sum_k max(0, |a_k| - a_th) dt, T = n dt. 0 for an empty trace.
double discomfortPiecewiseConstant(const std::vector<double>& a_mps2, double dt_s,
                                   double a_th_mps2 = 4.0);

/// The outcome of one closed-loop run.
struct RunResult {
  std::string scenario;
  std::string method;
  int run = 0;
  unsigned long long seed = 0;
  bool collided = false;
  /// Frozen (paper V-B): the ego stood still (< 0.1 m/s) for >= 5 s while an occlusion limit
  /// held it (FramePlan::occlusion_binding), whether or not it got through later.
  bool frozen = false;
  bool timed_out = false;        ///< not through within the scenario's time limit (no collision)
  double limited_s = 0.0;        ///< [s] time with a risk cluster's limit in force at the ego
  double graded_s = 0.0;         ///< [s] ... with that limit strictly inside (v_occ_min, v_occ_max)
  bool through = false;          ///< reached goal_s_m
  double through_time_s = 0.0;   ///< [s] time at which the goal was reached (through only)
  double duration_s = 0.0;       ///< [s] simulated time until the run ended
  double discomfort = 0.0;       ///< [m/s^2] discomfort score over the run
  double risk_time_ms = 0.0;     ///< [ms] mean wall time of the risk stage per frame
  int frames = 0;                ///< sensing/planning frames
  int computed_frames = 0;       ///< frames computed (the rest replayed from the agent-free run)
  double agent_speed_mps = 0.0;  ///< [m/s] drawn speed of the (first) occluded agent
  double meet_offset_s = 0.0;    ///< [s] drawn meeting offset of the (first) occluded agent
  double release_time_s = -1.0;  ///< [s] when the first agent was released (-1: never)
  double first_detect_s = -1.0;  ///< [s] first detection of an occluded agent (-1: never)
  double min_speed_mps = 0.0;    ///< [m/s] lowest ego speed before the goal
  double max_decel_mps2 = 0.0;   ///< [m/s^2] largest deceleration
  int plan_failures = 0;         ///< frames whose plan was unusable (previous plan kept)
  /// Trace for plots (kept only when asked): route s, speed, acceleration at every step.
  std::vector<double> trace_s_m, trace_v_mps, trace_a_mps2;
};

/// One row of summary.csv.
struct SummaryRow {
  std::string scenario;
  int paper_scenario = 0;
  std::string method;
  int runs = 0;
  double collision_rate = 0.0;    ///< [0..1]
  double discomfort = 0.0;        ///< mean over runs
  double traversal_time_s = 0.0;  ///< mean over non-colliding runs; timed-out runs count the limit
  double freeze_rate = 0.0;       ///< [0..1] occlusion freezes (RunResult::frozen)
  double timeout_rate = 0.0;      ///< [0..1] runs not through within the time limit
  /// [0..1] share of the cluster-limited time spent strictly between v_occ_min and v_occ_max
  /// (sum over runs of graded_s / sum of limited_s; 0 without limited time).
  double graded_share = 0.0;
  double limited_s = 0.0;     ///< [s] mean cluster-limited time per run
  double risk_time_ms = 0.0;  ///< mean over runs of the per-frame mean
};

/// Aggregates runs of one scenario and method. Traversal time: mean over runs without a
/// collision; a timed-out run counts as time_limit_s (it had not got through by then).
SummaryRow summarize(const std::vector<RunResult>& runs, const std::string& scenario,
                     int paper_scenario, const std::string& method, double time_limit_s);

}  // namespace srq::eval
