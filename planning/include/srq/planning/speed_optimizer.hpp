#pragma once
// Piecewise-jerk speed optimisation (PJSO) along a fixed path with Ceres, after Zhou et al. 2020
// (Apollo's piecewise-jerk speed optimizer), with the speed limits of paper IV-E as hard
// constraints. Pure functions over value types: no I/O, no clocks (callers time the solve).
//
// Method (planning/src/speed_optimizer.cpp). One parameter block (s, v, a, j) per knot; the
// piecewise-jerk kinematics are stiff weighted equality residuals, and the returned profile is
// the exact integration of the optimised (bound-clamped) jerks, its difference from the solver's
// states reported. The limit v <= v_limit(s) is imposed as v_k <= env(s_k), env being the
// braking envelope of v_limit at limit_decel_mps2 (env <= v_limit, so the ego is at or under a
// limit when it reaches it), linearised at the previous solution's s. The inequalities (limit,
// v >= 0, a and j bounds) are handled by an active-set loop: each outer iteration solves one
// linear least-squares subproblem (active bounds as equalities) with Ceres, re-linearises the
// limit at the new s and updates the active set (semi-smooth Newton on a moderately penalised
// problem for the state constraints; primal-dual rule for the jerk bounds); where the converged
// penalty leaves more slack than bound_margin the bounds are shifted inward and the solve
// repeated. Acceptance is checked on the returned profile: v_k <= v_limit(s_k) +
// limit_tolerance_mps at every knot, bounds held, kinematic residual within tolerance; else the
// braking fallback with kSolverFailure.

#include <optional>
#include <string>
#include <vector>

#include "srq/base/errors.hpp"
#include "srq/planning/discomfort.hpp"
#include "srq/planning/speed_limits.hpp"

namespace srq::planning {

/// Parameters of planSpeedProfile(). Cost per knot k:
///   w_accel a_k^2 + w_jerk j_k^2 + w_ref_speed (v_k - min(v_ref, limit_k))^2.
/// w_accel >= 2 sqrt(w_ref_speed * w_jerk) makes the speed response to a step in v_ref
/// (over)damped, so the plan approaches v_ref without overshoot (LQR of a double integrator).
struct PlannerOptions : Validatable<PlannerOptions> {
  double dt_s = 0.1;         ///< [s] knot spacing (Apollo's PJSO uses 0.1 s too)
  double horizon_s = 8.0;    ///< [s] planning horizon; round(horizon_s / dt_s) intervals
  double w_accel = 2.5;      ///< [1/(m/s^2)^2] weight of acceleration (ride comfort)
  double w_jerk = 1.0;       ///< [1/(m/s^3)^2] weight of jerk (ride comfort)
  double w_ref_speed = 1.0;  ///< [1/(m/s)^2] weight of deviation from the reference speed
  double a_min_mps2 = -4.5;  ///< [m/s^2] deceleration bound (Apollo longitudinal accel lower bound)
  double a_max_mps2 = 2.0;   ///< [m/s^2] acceleration bound (comfortable; Apollo max_acceleration)
  double j_min_mps3 = -4.0;  ///< [m/s^3] jerk lower bound (Apollo longitudinal jerk lower bound)
  double j_max_mps3 = 2.0;   ///< [m/s^3] jerk upper bound (Apollo longitudinal jerk upper bound)
  double v_ref_mps = 13.89;  ///< [m/s] default reference (cruise) speed (50 km/h)
  /// [m/s^2] deceleration of the braking envelope of v_limit that the plan stays under, so it
  /// slows down for a limit ahead at no more than this (comfortable braking; tuning). If the
  /// start is above that envelope, the full bound |a_min| is used instead.
  double limit_decel_mps2 = 2.0;
  /// [m/s] the plan is accepted when v_k <= v_limit(s_k) + this at every knot.
  double limit_tolerance_mps = 0.05;
  /// [-] outer iterations: each solves one equality-constrained subproblem with Ceres, then
  /// updates the active set of the bounds and re-linearises the s-dependent limit at the new s.
  int max_outer_iterations = 40;
  /// [-] outer iterations during which active jerk bounds may be released (primal-dual rule);
  /// afterwards they are only added, which keeps the jerk active set from cycling.
  int plain_outer_iterations = 10;
  int max_solver_iterations = 5;  ///< [-] Ceres iterations per (linear) subproblem
  /// [-] scale of the kinematic equality residuals (a penalty; the result is re-integrated
  /// exactly from the optimised jerks, and the difference verified and reported).
  double kinematic_weight = 1e5;
  /// [-] scale of the residuals that hold active jerk bounds as equalities.
  double constraint_weight = 1e3;
  /// [-] scale of the regularised (Moreau-Yosida) penalty of the state constraints (speed limit,
  /// v >= 0, acceleration bounds); moderate so the active set converges, the remaining
  /// violation removed by shifting the bounds (augmented-Lagrangian repair).
  double state_constraint_weight = 30.0;
  /// [m/s, m/s^2] the speed limit and acceleration bounds are tightened by this inside the
  /// solve; the regularised penalty's slack must stay within it (else the bounds are shifted and
  /// the solve repeated), so the returned profile meets the untightened bounds.
  double bound_margin = 0.02;
  /// [m, m/s, m/s^2] the optimiser's final states may differ from the exact integration of its
  /// jerks by at most this (larger means the subproblem was infeasible: braking fallback).
  double kinematic_tolerance = 1e-2;

  /// Number of intervals N; the plan has N + 1 knots.
  int numIntervals() const;
  /// The first field out of its documented range, or nullopt.
  std::optional<FieldError> Validate() const;
};

/// The ego's longitudinal state along the route at t = 0.
struct PlannerState {
  double s_m = 0.0;     ///< [m] route s
  double v_mps = 0.0;   ///< [m/s] speed (>= 0)
  double a_mps2 = 0.0;  ///< [m/s^2] acceleration
};

enum class PlanStatus {
  kOk,  ///< optimised plan meeting every limit within limit_tolerance_mps
  /// the start cannot meet a limit any more (too fast, too close). If only cluster limits are
  /// out of reach, the profile is the optimised plan to them from where full braking meets
  /// them; otherwise (a stop point, a road limit) the best braking profile at the jerk and
  /// deceleration bounds. max_limit_violation_mps says by how much the start exceeds them.
  kInfeasibleStart,
  /// the optimiser did not reach a plan meeting the limits; the profile is the braking fallback
  kSolverFailure,
};

/// "ok", "infeasible_start", "solver_failure".
const char* toString(PlanStatus status);

/// What happened in planSpeedProfile(): callers check usable before publishing.
struct PlannerSummary {
  PlanStatus status = PlanStatus::kSolverFailure;
  std::string termination;   ///< Ceres termination of the last solve, or why none ran
  int iterations = 0;        ///< Ceres iterations summed over all solves
  int outer_iterations = 0;  ///< solves of the s-dependent limit loop
  double final_cost = 0.0;   ///< comfort + reference cost of the returned profile (no penalties)
  /// [m/s] max over knots of v_k - v_limit(s_k) (<= 0 when every limit holds)
  double max_limit_violation_mps = 0.0;
  /// [m/s^2 or m/s^3] max violation of the acceleration and jerk bounds by the returned profile
  double max_bound_violation = 0.0;
  /// max |optimiser state - exact integration of its jerks| over knots (s [m], v [m/s],
  /// a [m/s^2]); the returned profile itself is integrated exactly
  double max_kinematic_residual = 0.0;
  /// kOk and kInfeasibleStart profiles are usable (the latter is the best braking); a
  /// kSolverFailure profile (the braking fallback) is not.
  bool usable = false;
};

/// A piecewise-jerk speed profile: knots t_k = k dt (k = 0..N), jerk j_k constant on
/// [t_k, t_k+1] (j_mps3[N] = 0), s, v, a integrated exactly from the start state. Exception: the
/// braking profile (kInfeasibleStart, kSolverFailure) samples the continuous time-optimal stop,
/// whose jerk switches inside intervals; its j_k is the mean jerk over the interval, and at
/// standstill a drops to 0 (max_kinematic_residual reports the mismatch).
struct SpeedProfile {
  std::vector<double> t_s;
  std::vector<double> s_m;
  std::vector<double> v_mps;
  std::vector<double> a_mps2;
  std::vector<double> j_mps3;
  PlannerSummary summary;
};

/// A planner start from a measured ego state: speed floored at 0, acceleration clamped to
/// [a_min, a_max] (0 when not finite). Accelerations derived from recorded poses are noisy and the
/// start must lie inside the planner's own bounds; s is taken as given.
PlannerState startFromMeasured(double s_m, double v_mps, double a_mps2,
                               const PlannerOptions& options);

/// Plans the speed along the route (paper IV-E "Planning"): minimise acceleration, jerk and
/// deviation from min(v_ref, limit) subject to a and j bounds, v >= 0 and v_k <= v_limit(s_k) at
/// every knot (through the braking envelope, see the method note above). s is optimised too: the
/// limit is re-linearised at each solution's s until the active set and the lines settle. First
/// checks the braking profile: if even it violates a limit, the start is kInfeasibleStart; the
/// cluster limits it cannot meet are then held from where full braking meets them and the plan
/// is made to those, or, if a stop point or road limit is out of reach or that plan fails, the
/// braking profile is returned.
/// @throws InvalidArgument on invalid options, a non-finite start, v0 < 0 or v_ref < 0.
SpeedProfile planSpeedProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                              double v_ref_mps, const PlannerOptions& options);

/// The best braking profile: jerk at j_min down to a_min, hold, then ease off at j_max so that
/// a and v reach 0 together; standstill afterwards. Summary filled (status kInfeasibleStart if
/// it violates a limit, else kOk).
SpeedProfile brakingProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                            const PlannerOptions& options);

/// Baseline for scale in the benchmark: one constant deceleration (the smallest that meets every
/// limit ahead, at most |a_min|) down to the most restrictive limit, then constant speed; constant
/// speed min(v0, v_ref) if no limit needs braking. No jerk bound (a jumps).
SpeedProfile constantDecelerationProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                                         double v_ref_mps, const PlannerOptions& options);

}  // namespace srq::planning
