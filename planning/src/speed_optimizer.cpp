// Piecewise-jerk speed optimisation with Ceres (paper IV-E "Planning"; Zhou et al. 2020, Apollo).
//
// Formulation. Knots t_k = k dt, k = 0..N. Parameters: the knot states x_k = (s, v, a) (x_0 is
// the start, held constant) and the interval jerks j_k. Residuals: the piecewise-jerk kinematics
// as weighted equalities (KinematicResidual), and the costs sqrt(w) a_k, sqrt(w) j_k,
// sqrt(w) (v_k - min(v_ref, limit_k)). Every inequality is a bound on one parameter, so Ceres
// keeps it exactly: j_k in [j_min, j_max], a_k in [a_min, a_max], 0 <= v_k <= limit_k. The limit
// of knot k depends on s_k, which is optimised too: it is fixed to the minimum of v_limit over
// [s_k, s_k+1] of the previous solution, and the solve repeated until v_k <= v_limit(s_k) holds
// at every knot of the new solution (outer loop). The returned profile is integrated exactly from
// the optimised jerks; its difference from the optimiser's states (the penalty slack of the
// equalities) is verified and reported, and the bounds are tightened by bound_margin inside the
// solve so the integrated profile still meets them.
#include "srq/planning/speed_optimizer.hpp"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "braking_profile.hpp"
#include "cost/kinematic_residual.hpp"
#include "cost/linear_residual.hpp"
#include "srq/base/errors.hpp"

namespace srq::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finitePositive(double x) { return std::isfinite(x) && x > 0.0; }

void validate(const PlannerState& start, double v_ref_mps, const PlannerOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw InvalidArgument("planner options: " + why);
  }
  if (!std::isfinite(start.s_m) || !std::isfinite(start.v_mps) || !std::isfinite(start.a_mps2)) {
    throw InvalidArgument("planner start state is not finite");
  }
  if (start.v_mps < 0.0) {
    std::ostringstream msg;
    msg << "planner start speed v0 = " << start.v_mps << " m/s is negative";
    throw InvalidArgument(msg.str());
  }
  if (!std::isfinite(v_ref_mps) || v_ref_mps < 0.0) {
    std::ostringstream msg;
    msg << "planner reference speed v_ref = " << v_ref_mps << " m/s must be finite and >= 0";
    throw InvalidArgument(msg.str());
  }
}

SpeedProfile emptyProfile(int n_knots) {
  SpeedProfile p;
  const auto n = static_cast<std::size_t>(n_knots);
  p.t_s.resize(n);
  p.s_m.resize(n);
  p.v_mps.resize(n);
  p.a_mps2.resize(n);
  p.j_mps3.assign(n, 0.0);
  return p;
}

/// s, v, a of the knots integrated exactly from the start and the jerks j[0..N-1].
SpeedProfile integrateJerks(const PlannerState& start, const std::vector<double>& jerk, double dt) {
  const int n = static_cast<int>(jerk.size());
  SpeedProfile p = emptyProfile(n + 1);
  double s = start.s_m;
  double v = start.v_mps;
  double a = start.a_mps2;
  for (int k = 0; k <= n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    p.t_s[i] = k * dt;
    p.s_m[i] = s;
    p.v_mps[i] = v;
    p.a_mps2[i] = a;
    if (k == n) {
      break;
    }
    const double j = jerk[i];
    p.j_mps3[i] = j;
    s += v * dt + a * dt * dt / 2.0 + j * dt * dt * dt / 6.0;
    v += a * dt + j * dt * dt / 2.0;
    a += j * dt;
  }
  return p;
}

/// Lower / upper acceleration bound of knot k: the option bounds, widened where a start outside
/// them cannot be brought back in time with the jerk bounds.
double accelLower(const PlannerState& start, const PlannerOptions& o, double t) {
  return std::min(o.a_min_mps2, start.a_mps2 + o.j_max_mps3 * t);
}
double accelUpper(const PlannerState& start, const PlannerOptions& o, double t) {
  return std::max(o.a_max_mps2, start.a_mps2 + o.j_min_mps3 * t);
}

/// Max over knots k >= first of v_k - v_limit(s_k).
double limitViolation(const SpeedProfile& p, const SpeedLimitProfile& limits, std::size_t first) {
  double worst = -kInf;
  for (std::size_t k = first; k < p.v_mps.size(); ++k) {
    worst = std::max(worst, p.v_mps[k] - limits.vLimitAt(p.s_m[k]));
  }
  return worst;
}

/// Max violation of the a, j and v >= 0 bounds.
double boundViolation(const SpeedProfile& p, const PlannerState& start, const PlannerOptions& o) {
  double worst = 0.0;
  for (std::size_t k = 1; k < p.v_mps.size(); ++k) {
    const double t = p.t_s[k];
    worst = std::max(worst, accelLower(start, o, t) - p.a_mps2[k]);
    worst = std::max(worst, p.a_mps2[k] - accelUpper(start, o, t));
    worst = std::max(worst, -p.v_mps[k]);
  }
  for (std::size_t k = 0; k + 1 < p.j_mps3.size(); ++k) {
    worst = std::max(worst, o.j_min_mps3 - p.j_mps3[k]);
    worst = std::max(worst, p.j_mps3[k] - o.j_max_mps3);
  }
  return worst;
}

/// The braking envelope of v_limit: env(s) = min over s' >= s of sqrt(v_limit(s')^2 +
/// 2 a (s' - s)), on the limit's sample grid (each sample taking the minimum of v_limit up to
/// the next one). Between samples it is linear where it falls and holds the lower value where it
/// rises, so env <= v_limit everywhere and the planner's constraint v_k <= env(s_k) implies
/// v_k <= v_limit(s_k), and the ego is at or under every limit when it reaches it, having braked
/// at no more than a (the lead-in rule for cluster limits, paper IV-E).
class SpeedEnvelope {
 public:
  struct Piece {
    double value;   ///< env(s) [m/s]
    double slope;   ///< d env / d s on the segment [1/s]
    double offset;  ///< value - slope * s [m/s]
  };

  SpeedEnvelope(const SpeedLimitProfile& limits, double decel_mps2) : limits_(&limits) {
    const std::size_t m = limits.s_m.size();
    env_.assign(m, kInf);
    for (std::size_t i = m; i-- > 0;) {
      const double s1 = i + 1 < m ? limits.s_m[i + 1] : limits.s_m[i];
      double v = limits.minOver(limits.s_m[i], s1);
      if (i + 1 < m && std::isfinite(env_[i + 1])) {
        v = std::min(
            v, std::sqrt(env_[i + 1] * env_[i + 1] + 2.0 * decel_mps2 * (s1 - limits.s_m[i])));
      }
      env_[i] = v;
    }
  }

  Piece at(double s) const {
    const std::vector<double>& g = limits_->s_m;
    const std::size_t m = g.size();
    if (m < 2) {
      const double v = limits_->vLimitAt(s);
      return {v, 0.0, v};
    }
    if (s <= g.front()) {
      return {env_.front(), 0.0, env_.front()};
    }
    if (s >= g.back()) {
      return {env_.back(), 0.0, env_.back()};
    }
    const auto it = std::upper_bound(g.begin(), g.end(), s);
    const std::size_t i = static_cast<std::size_t>(it - g.begin()) - 1;
    const double e0 = env_[i];
    const double e1 = env_[i + 1];
    if (!(e1 < e0) || !std::isfinite(e0)) {
      return {e0, 0.0, e0};
    }
    const double slope = (e1 - e0) / (g[i + 1] - g[i]);
    const double value = e0 + slope * (s - g[i]);
    return {value, slope, value - slope * s};
  }

 private:
  const SpeedLimitProfile* limits_;
  std::vector<double> env_;
};

double referenceAt(double v_ref, double lim) { return std::min(v_ref, lim); }

/// 1/2 sum of the squared comfort and reference residuals of a profile (Ceres' cost convention),
/// the reference of knot k being min(v_ref, v_limit(s_k)).
double profileCost(const SpeedProfile& p, const SpeedLimitProfile& limits, double v_ref,
                   const PlannerOptions& o) {
  double c = 0.0;
  for (std::size_t k = 1; k < p.v_mps.size(); ++k) {
    const double dv = p.v_mps[k] - referenceAt(v_ref, limits.vLimitAt(p.s_m[k]));
    c += o.w_accel * p.a_mps2[k] * p.a_mps2[k] + o.w_ref_speed * dv * dv;
  }
  for (std::size_t k = 0; k + 1 < p.j_mps3.size(); ++k) {
    c += o.w_jerk * p.j_mps3[k] * p.j_mps3[k];
  }
  return 0.5 * c;
}

/// A cheap limit-aware initial guess: track min(v_ref, envelope ahead) with a first-order speed
/// controller under the a and j bounds. Exact kinematics.
SpeedProfile initialGuess(const SpeedEnvelope& env, const PlannerState& start, double v_ref,
                          const PlannerOptions& o) {
  const int n = o.numIntervals();
  const double dt = o.dt_s;
  constexpr double kSpeedGain = 1.0;  // [1/s] first-order speed tracking
  std::vector<double> jerk(static_cast<std::size_t>(n), 0.0);
  double s = start.s_m;
  double v = start.v_mps;
  double a = start.a_mps2;
  for (int k = 0; k < n; ++k) {
    // Look one second ahead so the tracking lag does not carry the guess over the envelope.
    const double target = std::min(v_ref, env.at(s + v * 1.0).value);
    const double a_des = std::clamp(kSpeedGain * (target - v), o.a_min_mps2, o.a_max_mps2);
    double j = std::clamp((a_des - a) / dt, o.j_min_mps3, o.j_max_mps3);
    // Do not roll backwards: ease off so that v stays >= 0 at the next knot.
    if (v + a * dt + j * dt * dt / 2.0 < 0.0) {
      j = std::clamp(-2.0 * (v + a * dt) / (dt * dt), o.j_min_mps3, o.j_max_mps3);
    }
    jerk[static_cast<std::size_t>(k)] = j;
    s += v * dt + a * dt * dt / 2.0 + j * dt * dt * dt / 6.0;
    v += a * dt + j * dt * dt / 2.0;
    a += j * dt;
  }
  return integrateJerks(start, jerk, dt);
}

/// Active-set state of one constraint pair (lower/upper bound of one quantity).
enum class Active : signed char { kFree = 0, kLower = -1, kUpper = 1 };

/// Bounds of the subproblem's constrained quantities, already tightened by bound_margin.
struct SubproblemBounds {
  std::vector<SpeedEnvelope::Piece> limit;  ///< per knot: v <= offset + slope s (index 0 unused)
  std::vector<double> a_lo, a_hi;           ///< per knot (index 0 unused)
  double j_lo = 0.0;
  double j_hi = 0.0;
  /// Per-knot shifts of the regularised state constraints into the feasible side (the
  /// augmented-Lagrangian repair): v <= offset - shift_limit, v >= shift_v, a in
  /// [a_lo + shift_a_lo, a_hi - shift_a_hi].
  std::vector<double> shift_limit, shift_v, shift_a_lo, shift_a_hi;
};

struct ActiveSet {
  std::vector<Active> limit, v_nonneg, a, j;
};

struct SolveResult {
  int iterations = 0;
  std::string termination;
  bool ceres_ok = false;
};

/// The equality-constrained linear least-squares subproblem: costs, kinematics, and every
/// active bound held as an equality. One ceres::Problem lives across the outer iterations; only
/// the residual blocks of bounds whose state or value changed are removed and re-added. Solved by
/// Ceres (for a linear problem the first Gauss-Newton step is the exact minimiser).
class Subproblem {
 public:
  Subproblem(std::vector<std::array<double, 3>>& states, std::vector<double>& jerk,
             const PlannerOptions& o)
      : states_(states), jerk_(jerk), o_(o), problem_(problemOptions()) {
    const std::size_t n = jerk.size();
    x_.assign(n + 1, std::array<double, cost::kKnotSize>{});
    load();
    for (std::size_t k = 0; k <= n; ++k) {
      problem_.AddParameterBlock(x_[k].data(), cost::kKnotSize);
    }
    problem_.SetParameterBlockConstant(x_[0].data());
    for (std::size_t k = 0; k < n; ++k) {
      problem_.AddResidualBlock(cost::KinematicResidual::Create(o.dt_s, o.kinematic_weight),
                                nullptr, x_[k].data(), x_[k + 1].data());
      problem_.AddResidualBlock(cost::jerkCost(o.w_jerk), nullptr, x_[k + 1].data());
      problem_.AddResidualBlock(cost::accelerationCost(o.w_accel), nullptr, x_[k + 1].data());
    }
    ref_.assign(n + 1, Block{});
    limit_.assign(n + 1, Block{});
    v_nonneg_.assign(n + 1, Block{});
    a_.assign(n + 1, Block{});
    j_.assign(n, Block{});
    so_.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so_.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    so_.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    // Linear problem: with an (almost) unbounded trust region the first LM step is the
    // Gauss-Newton step, its exact minimiser.
    so_.initial_trust_region_radius = 1e16;
    so_.max_trust_region_radius = 1e16;
    so_.jacobi_scaling = false;
    so_.max_num_iterations = o.max_solver_iterations;
    so_.num_threads = 1;
    so_.logging_type = ceres::SILENT;
    so_.minimizer_progress_to_stdout = false;
    so_.function_tolerance = 1e-10;
    so_.gradient_tolerance = 1e-12;
    so_.parameter_tolerance = 1e-10;
  }

  /// Makes the residual blocks match the bounds and active set, then solves.
  SolveResult solve(const SubproblemBounds& bounds, const ActiveSet& active, double v_ref) {
    const std::size_t n = jerk_.size();
    const double w_c = o_.constraint_weight;
    const double w_s = o_.state_constraint_weight;
    load();
    for (std::size_t k = 0; k < n; ++k) {
      const Active st = active.j[k];
      const double b = st == Active::kUpper ? bounds.j_hi : bounds.j_lo;
      sync(j_[k], st != Active::kFree, b, 0.0, [&] {
        return problem_.AddResidualBlock(cost::activeBoundResidual(cost::kJ, b, w_c), nullptr,
                                         x_[k + 1].data());
      });
    }
    for (std::size_t k = 1; k <= n; ++k) {
      double* x = x_[k].data();
      const SpeedEnvelope::Piece& lim = bounds.limit[k];
      const double v_ref_k = referenceAt(v_ref, lim.value);
      sync(ref_[k], true, v_ref_k, 0.0, [&] {
        return problem_.AddResidualBlock(cost::referenceSpeedCost(o_.w_ref_speed, v_ref_k), nullptr,
                                         x);
      });
      const double offset = lim.offset - bounds.shift_limit[k];
      sync(limit_[k], active.limit[k] != Active::kFree, offset, lim.slope, [&] {
        return problem_.AddResidualBlock(cost::speedLimitResidual(lim.slope, offset, w_s), nullptr,
                                         x);
      });
      const bool v_on = active.limit[k] == Active::kFree && active.v_nonneg[k] != Active::kFree;
      sync(v_nonneg_[k], v_on, bounds.shift_v[k], 0.0, [&] {
        return problem_.AddResidualBlock(
            cost::activeBoundResidual(cost::kV, bounds.shift_v[k], w_s), nullptr, x);
      });
      const Active sa = active.a[k];
      const double ba = sa == Active::kUpper ? bounds.a_hi[k] - bounds.shift_a_hi[k]
                                             : bounds.a_lo[k] + bounds.shift_a_lo[k];
      const double side = sa == Active::kUpper ? 1.0 : -1.0;
      sync(a_[k], sa != Active::kFree, ba, side, [&] {
        return problem_.AddResidualBlock(cost::activeBoundResidual(cost::kA, ba, w_s), nullptr, x);
      });
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so_, &problem_, &summary);
    store();
    SolveResult r;
    r.iterations = static_cast<int>(summary.iterations.size()) - 1;
    r.termination = ceres::TerminationTypeToString(summary.termination_type);
    r.ceres_ok = summary.IsSolutionUsable();
    return r;
  }

 private:
  /// A residual block that is present with parameters (p0, p1), or absent.
  struct Block {
    ceres::ResidualBlockId id = nullptr;
    double p0 = 0.0;
    double p1 = 0.0;
  };

  /// Outer-loop variables -> knot blocks (x_k = s, v, a of knot k and the jerk ending there).
  void load() {
    for (std::size_t k = 0; k < x_.size(); ++k) {
      x_[k] = {states_[k][0], states_[k][1], states_[k][2], k == 0 ? 0.0 : jerk_[k - 1]};
    }
  }
  /// Knot blocks -> outer-loop variables.
  void store() {
    for (std::size_t k = 0; k < x_.size(); ++k) {
      states_[k] = {x_[k][cost::kS], x_[k][cost::kV], x_[k][cost::kA]};
      if (k > 0) {
        jerk_[k - 1] = x_[k][cost::kJ];
      }
    }
  }

  static ceres::Problem::Options problemOptions() {
    ceres::Problem::Options po;
    po.enable_fast_removal = true;
    return po;
  }

  /// Removes / (re-)adds a block so it is present iff `on`, with parameters (p0, p1).
  template <typename Add>
  void sync(Block& b, bool on, double p0, double p1, Add add) {
    if (b.id != nullptr && (!on || b.p0 != p0 || b.p1 != p1)) {
      problem_.RemoveResidualBlock(b.id);
      b.id = nullptr;
    }
    if (on && b.id == nullptr) {
      b.id = add();
      b.p0 = p0;
      b.p1 = p1;
    }
  }

  std::vector<std::array<double, 3>>& states_;
  std::vector<double>& jerk_;
  const PlannerOptions& o_;
  std::vector<std::array<double, cost::kKnotSize>> x_;
  ceres::Problem problem_;
  ceres::Solver::Options so_;
  std::vector<Block> ref_, limit_, v_nonneg_, a_, j_;
};

/// Primal-dual active-set update of one bound pair at value x. Returns true if it changed.
/// A free constraint becomes active when violated; an active one is released when the solution
/// lies strictly inside (its multiplier has the wrong sign) and releases are still allowed.
bool updateActive(Active& state, double x, double lo, double hi, bool allow_release) {
  constexpr double kAddTolerance = 1e-9;       // violation that activates a bound
  constexpr double kReleaseTolerance = 1e-12;  // inside by this much: the multiplier flipped
  const Active before = state;
  switch (state) {
    case Active::kFree:
      if (x > hi + kAddTolerance) {
        state = Active::kUpper;
      } else if (x < lo - kAddTolerance) {
        state = Active::kLower;
      }
      break;
    case Active::kUpper:
      if (allow_release && x < hi - kReleaseTolerance) {
        state = Active::kFree;
      }
      break;
    case Active::kLower:
      if (allow_release && x > lo + kReleaseTolerance) {
        state = Active::kFree;
      }
      break;
  }
  return state != before;
}

void finishSummary(SpeedProfile& p, const SpeedLimitProfile& limits, const PlannerState& start,
                   double v_ref, const PlannerOptions& o) {
  p.summary.max_limit_violation_mps = limitViolation(p, limits, 0);
  p.summary.max_bound_violation = boundViolation(p, start, o);
  p.summary.final_cost = profileCost(p, limits, v_ref, o);
}

/// The envelope planSpeedProfile plans under: the comfortable deceleration's, or the full
/// bound's if the start is already above the comfortable envelope (the braking profile showed
/// the limits can still be met).
SpeedEnvelope plannerEnvelope(const SpeedLimitProfile& limits, const PlannerState& start,
                              const PlannerOptions& options) {
  SpeedEnvelope envelope(limits, options.limit_decel_mps2);
  if (start.v_mps > envelope.at(start.s_m).value - options.bound_margin) {
    envelope = SpeedEnvelope(limits, -options.a_min_mps2);
  }
  return envelope;
}

/// The outer loop of planSpeedProfile as named steps on the state they share: the optimiser's
/// knot states and jerks, the bounds with their shifts, the active set, and the one Subproblem
/// kept across the iterations (semi-smooth Newton on the regularised problem with an
/// augmented-Lagrangian repair).
class OuterLoop {
 public:
  /// Warm-starts the variables from `guess` and activates the guess's violations.
  OuterLoop(const SpeedLimitProfile& limits, const PlannerState& start, double v_ref_mps,
            const PlannerOptions& options, SpeedEnvelope envelope, const SpeedProfile& guess)
      : limits_(limits),
        start_(start),
        v_ref_mps_(v_ref_mps),
        options_(options),
        margin_(options.bound_margin),
        n_(static_cast<std::size_t>(options.numIntervals())),
        envelope_(std::move(envelope)),
        states_(knotStates(guess)),
        jerk_(guess.j_mps3.begin(), guess.j_mps3.end() - 1),
        subproblem_(states_, jerk_, options) {
    initBounds();
    linearise(true);
    initActiveSet();
    updateActiveSet(false);  // the guess's violations start active
  }
  OuterLoop(const OuterLoop&) = delete;
  OuterLoop& operator=(const OuterLoop&) = delete;
  OuterLoop(OuterLoop&&) = delete;
  OuterLoop& operator=(OuterLoop&&) = delete;
  ~OuterLoop() = default;

  /// Runs the outer iterations until convergence, a solver failure or the iteration limit.
  void run() {
    for (outer_ = 1; outer_ <= options_.max_outer_iterations; ++outer_) {
      if (!iterate()) {
        break;
      }
    }
  }

  /// The plan: the optimised jerks (clamped to their bounds) integrated exactly, the last
  /// exactly feasible iterate if the loop did not settle within the tolerances, or `braking`
  /// flagged as a solver failure.
  SpeedProfile result(SpeedProfile braking) {
    double kin_worst = 0.0;
    SpeedProfile current = exactProfile(&kin_worst);
    outer_ = std::min(outer_, options_.max_outer_iterations);
    summarise(current, kin_worst);
    bool within = current.summary.max_limit_violation_mps <= options_.limit_tolerance_mps &&
                  current.summary.max_bound_violation <= options_.limit_tolerance_mps &&
                  kin_worst <= options_.kinematic_tolerance;
    if ((!converged_ || !within) && best_) {
      // Not settled (or settled slightly outside): fall back to the last exactly feasible iterate.
      current = std::move(*best_);
      summarise(current, best_kin_);
      kin_worst = best_kin_;
      termination_ += ", returned the feasible iterate of solve " + std::to_string(best_outer_);
      within = true;
      converged_ = false;
      failed_ = false;
    }
    failed_ = failed_ || kin_worst > options_.kinematic_tolerance;
    if (!failed_ && within) {
      std::ostringstream msg;
      msg << (converged_ ? "converged" : "not settled") << " after " << outer_
          << " Ceres subproblem solves, " << repairs_ << " repair rounds (last: " << termination_
          << ")";
      current.summary.termination = msg.str();
      current.summary.status = PlanStatus::kOk;
      current.summary.usable = true;
      return current;
    }
    // The braking profile meets every limit (checked by the caller): return it, flagged.
    braking.summary.status = PlanStatus::kSolverFailure;
    braking.summary.usable = false;
    braking.summary.iterations = iterations_;
    braking.summary.outer_iterations = outer_;
    std::ostringstream msg;
    msg << "solver failure (" << termination_ << ", limit violation "
        << current.summary.max_limit_violation_mps << " m/s, bound violation "
        << current.summary.max_bound_violation << ", kinematic residual " << kin_worst
        << "): braking fallback";
    braking.summary.termination = msg.str();
    return braking;
  }

 private:
  static constexpr int kRepairEvery = 8;  // [solves] unconditional repair while cycling

  static std::vector<std::array<double, 3>> knotStates(const SpeedProfile& p) {
    std::vector<std::array<double, 3>> states(p.s_m.size());
    for (std::size_t k = 0; k < states.size(); ++k) {
      states[k] = {p.s_m[k], p.v_mps[k], p.a_mps2[k]};
    }
    return states;
  }

  void initBounds() {
    bounds_.limit.resize(n_ + 1);
    bounds_.a_lo.resize(n_ + 1);
    bounds_.a_hi.resize(n_ + 1);
    bounds_.j_lo = options_.j_min_mps3;
    bounds_.j_hi = options_.j_max_mps3;
    for (std::size_t k = 1; k <= n_; ++k) {
      const double t = static_cast<double>(k) * options_.dt_s;
      bounds_.a_lo[k] = accelLower(start_, options_, t) + margin_;
      bounds_.a_hi[k] = accelUpper(start_, options_, t) - margin_;
    }
  }

  void initActiveSet() {
    bounds_.shift_limit.assign(n_ + 1, 0.0);
    bounds_.shift_v.assign(n_ + 1, 0.0);
    bounds_.shift_a_lo.assign(n_ + 1, 0.0);
    bounds_.shift_a_hi.assign(n_ + 1, 0.0);
    active_ = ActiveSet{
        std::vector<Active>(n_ + 1, Active::kFree), std::vector<Active>(n_ + 1, Active::kFree),
        std::vector<Active>(n_ + 1, Active::kFree), std::vector<Active>(n_, Active::kFree)};
  }

  /// One outer iteration: solve, keep the iterate if it is exactly feasible, re-linearise the
  /// s-dependent limits at the new s, update the active set and repair. False when the loop
  /// ends (converged or solver failure).
  bool iterate() {
    const SolveResult r = subproblem_.solve(bounds_, active_, v_ref_mps_);
    iterations_ += r.iterations;
    termination_ = r.termination;
    if (!r.ceres_ok) {
      failed_ = true;
      return false;
    }
    keepIfFeasible();
    const bool relinearised = linearise(false);
    const int changed = updateActiveSet(outer_ <= options_.plain_outer_iterations);
    if (changed != 0 && primalFeasible()) {
      // Every untightened bound holds at the new s: the remaining active-set changes would only
      // refine optimality (release bounds), so stop here (feasible, near-optimal).
      converged_ = true;
      return false;
    }
    if (changed == 0 && !relinearised) {
      // Converged for these shifts: done if the unshifted bounds hold (the regularisation's
      // slack is within the margin they were tightened by).
      if (repair() <= margin_) {
        converged_ = true;
        return false;
      }
      ++repairs_;
      updateActiveSet(true);
    } else if (outer_ % kRepairEvery == 0 && !best_) {
      // Cycling without a feasible iterate (an arc along the envelope): shift the violated
      // bounds inward anyway, which moves the cycle into the feasible side.
      if (repair() > margin_) {
        ++repairs_;
        updateActiveSet(true);
      }
    }
    return true;
  }

  /// Remembers the current iterate if it meets every limit and bound exactly: the answer if
  /// the loop ends without settling (cycling active sets on constrained arcs).
  void keepIfFeasible() {
    double kin = 0.0;
    SpeedProfile p = exactProfile(&kin);
    if (kin <= options_.kinematic_tolerance && limitViolation(p, limits_, 1) <= 0.0 &&
        boundViolation(p, start_, options_) <= 1e-9) {
      best_ = std::move(p);
      best_kin_ = kin;
      best_outer_ = outer_;
    }
  }

  /// Linearises each knot's limit at s (exact within the envelope segment); true if any
  /// changed. A knot keeps its line while that line is within a quarter margin of the envelope
  /// at the new s (the margin absorbs it), which saves solves when a knot merely crosses a
  /// sample.
  bool linearise(bool force) {
    bool changed = false;
    for (std::size_t k = 1; k <= n_; ++k) {
      const double s_k = states_[k][0];
      SpeedEnvelope::Piece p = envelope_.at(s_k);
      p.value -= margin_;
      p.offset -= margin_;
      SpeedEnvelope::Piece& q = bounds_.limit[k];
      if (force || std::abs(q.offset + q.slope * s_k - p.value) > 0.25 * margin_) {
        changed = changed || !force;
        q = p;
      } else {
        q.value = q.offset + q.slope * s_k;
      }
    }
    return changed;
  }

  /// Semi-smooth Newton on the regularised problem: a state constraint is in the active set
  /// exactly when the current iterate violates its (shifted) bound; a jerk bound follows the
  /// primal-dual rule (released when its multiplier changes sign, in the first iterations
  /// only). Returns the number of changes.
  int updateActiveSet(bool allow_release) {
    int changed = 0;
    for (std::size_t k = 1; k <= n_; ++k) {
      const SpeedEnvelope::Piece& lim = bounds_.limit[k];
      const double g = states_[k][1] - lim.slope * states_[k][0];
      changed += static_cast<int>(
          updateActive(active_.limit[k], g, -kInf, lim.offset - bounds_.shift_limit[k], true));
      changed += static_cast<int>(
          updateActive(active_.v_nonneg[k], states_[k][1], bounds_.shift_v[k], kInf, true));
      changed += static_cast<int>(updateActive(active_.a[k], states_[k][2],
                                               bounds_.a_lo[k] + bounds_.shift_a_lo[k],
                                               bounds_.a_hi[k] - bounds_.shift_a_hi[k], true));
    }
    for (std::size_t k = 0; k < n_; ++k) {
      changed += static_cast<int>(
          updateActive(active_.j[k], jerk_[k], bounds_.j_lo, bounds_.j_hi, allow_release));
    }
    return changed;
  }

  /// Augmented-Lagrangian repair: where the converged regularised solution still violates a
  /// state bound, shift that bound inward by the violation and solve again. Returns the worst
  /// violation before shifting.
  double repair() {
    double worst = 0.0;
    auto shift = [&](double violation, double& sh) {
      if (violation > margin_) {
        sh += violation;
        worst = std::max(worst, violation);
      }
    };
    for (std::size_t k = 1; k <= n_; ++k) {
      const SpeedEnvelope::Piece& lim = bounds_.limit[k];
      shift(states_[k][1] - lim.slope * states_[k][0] - lim.offset, bounds_.shift_limit[k]);
      shift(-states_[k][1], bounds_.shift_v[k]);
      shift(bounds_.a_lo[k] - states_[k][2], bounds_.shift_a_lo[k]);
      shift(states_[k][2] - bounds_.a_hi[k], bounds_.shift_a_hi[k]);
    }
    return worst;
  }

  /// True when the current solution meets every bound before tightening by the margin: the
  /// envelope (so v <= v_limit), v >= 0, and the acceleration bounds.
  bool primalFeasible() const {
    for (std::size_t k = 1; k <= n_; ++k) {
      const SpeedEnvelope::Piece& lim = bounds_.limit[k];
      if (states_[k][1] > lim.value + margin_ || states_[k][1] < -margin_ ||
          states_[k][2] < bounds_.a_lo[k] - margin_ || states_[k][2] > bounds_.a_hi[k] + margin_) {
        return false;
      }
    }
    return std::ranges::all_of(
        jerk_, [&](double j) { return j >= bounds_.j_lo - 1e-6 && j <= bounds_.j_hi + 1e-6; });
  }

  /// The profile of the current solver state: its jerks (clamped to their bounds) integrated
  /// exactly; *kin receives the largest difference from the solver's states.
  SpeedProfile exactProfile(double* kin) const {
    std::vector<double> clamped(jerk_);
    for (double& j : clamped) {
      j = std::clamp(j, options_.j_min_mps3, options_.j_max_mps3);
    }
    SpeedProfile p = integrateJerks(start_, clamped, options_.dt_s);
    *kin = 0.0;
    for (std::size_t k = 0; k <= n_; ++k) {
      *kin =
          std::max({*kin, std::abs(states_[k][0] - p.s_m[k]), std::abs(states_[k][1] - p.v_mps[k]),
                    std::abs(states_[k][2] - p.a_mps2[k])});
      // Round-off can leave a stopped plan at v = -1e-12: that is standstill.
      if (p.v_mps[k] < 0.0 && p.v_mps[k] > -margin_) {
        p.v_mps[k] = 0.0;
      }
    }
    return p;
  }

  void summarise(SpeedProfile& p, double kin) const {
    finishSummary(p, limits_, start_, v_ref_mps_, options_);
    p.summary.iterations = iterations_;
    p.summary.outer_iterations = outer_;
    p.summary.max_kinematic_residual = kin;
  }

  const SpeedLimitProfile& limits_;
  const PlannerState& start_;
  double v_ref_mps_;
  const PlannerOptions& options_;
  double margin_;
  std::size_t n_;
  SpeedEnvelope envelope_;
  // The optimiser's variables; subproblem_ keeps references to them.
  std::vector<std::array<double, 3>> states_;
  std::vector<double> jerk_;
  SubproblemBounds bounds_;
  ActiveSet active_;
  Subproblem subproblem_;
  int iterations_ = 0;
  int outer_ = 0;
  int repairs_ = 0;
  std::string termination_ = "not run";
  bool converged_ = false;
  bool failed_ = false;
  std::optional<SpeedProfile> best_;
  double best_kin_ = 0.0;
  int best_outer_ = 0;
};

/// Route s at which the full-braking motion has slowed to v (its standstill s if v <= 0),
/// sampled every 10 ms.
double brakedToSpeedAt(const detail::PiecewiseJerkMotion& motion, double v_mps) {
  constexpr double kStepS = 0.01;
  constexpr double kMaxS = 120.0;  // longer than any stop from a road speed
  PlannerState x = motion.at(0.0);
  for (double t = kStepS; x.v_mps > v_mps && x.v_mps > 0.0 && t <= kMaxS; t += kStepS) {
    x = motion.at(t);
  }
  return x.s_m;
}

/// The limits with every cluster limit that the start can no longer meet held from where full
/// braking meets it, plus one knot of travel (the plan's jerk switches only at knots); nullopt
/// if no cluster was out of reach. A cluster limit appears where risk appears, which can be at
/// or just ahead of the ego (a hidden region that opens up beside it): the vehicle cannot be at
/// v_c before the brakes get it there, and the limit asks for v_c, not for a standstill.
std::optional<SpeedLimitProfile> clusterLimitsFromBrakingReach(const SpeedLimitProfile& limits,
                                                               const PlannerState& start,
                                                               const PlannerOptions& options) {
  const detail::PiecewiseJerkMotion motion = detail::maxBraking(start, options);
  const double margin_m = start.v_mps * options.dt_s;
  SpeedLimitProfile moved = limits;
  bool changed = false;
  for (RiskCluster& c : moved.clusters) {
    if (!c.hasLimit() || c.apply_end_m < start.s_m || start.v_mps <= c.v_limit_mps) {
      continue;
    }
    const double s_meet = brakedToSpeedAt(motion, c.v_limit_mps) + margin_m;
    if (s_meet > c.apply_begin_m) {
      // Beyond the cluster's end the limit still holds at its end: the braking check then fails
      // and the caller keeps the braking profile.
      c.apply_begin_m = std::min(s_meet, c.apply_end_m);
      changed = true;
    }
  }
  if (!changed) {
    return std::nullopt;
  }
  return moved;
}

}  // namespace

int PlannerOptions::numIntervals() const {
  return std::max(1, static_cast<int>(std::lround(horizon_s / dt_s)));
}

std::optional<FieldError> PlannerOptions::Validate() const {
  if (!finitePositive(dt_s)) {
    return FieldError{"dt_s", "must be > 0"};
  }
  if (!finitePositive(horizon_s) || horizon_s < dt_s) {
    return FieldError{"horizon_s", "must be >= dt_s"};
  }
  if (horizon_s / dt_s > 10000.0) {
    return FieldError{"horizon_s", "/ dt_s must be <= 10000 knots"};
  }
  if (!std::isfinite(w_accel) || w_accel < 0.0) {
    return FieldError{"w_accel", "must be >= 0"};
  }
  if (!std::isfinite(w_jerk) || w_jerk < 0.0) {
    return FieldError{"w_jerk", "must be >= 0"};
  }
  if (!std::isfinite(w_ref_speed) || w_ref_speed < 0.0) {
    return FieldError{"w_ref_speed", "must be >= 0"};
  }
  if (!std::isfinite(a_min_mps2) || a_min_mps2 >= 0.0) {
    return FieldError{"a_min_mps2", "must be < 0"};
  }
  if (!std::isfinite(a_max_mps2) || a_max_mps2 <= 0.0) {
    return FieldError{"a_max_mps2", "must be > 0"};
  }
  if (!std::isfinite(j_min_mps3) || j_min_mps3 >= 0.0) {
    return FieldError{"j_min_mps3", "must be < 0"};
  }
  if (!std::isfinite(j_max_mps3) || j_max_mps3 <= 0.0) {
    return FieldError{"j_max_mps3", "must be > 0"};
  }
  if (!std::isfinite(v_ref_mps) || v_ref_mps < 0.0) {
    return FieldError{"v_ref_mps", "must be >= 0"};
  }
  if (!finitePositive(limit_decel_mps2)) {
    return FieldError{"limit_decel_mps2", "must be > 0"};
  }
  if (!std::isfinite(limit_tolerance_mps) || limit_tolerance_mps < 0.0) {
    return FieldError{"limit_tolerance_mps", "must be >= 0"};
  }
  if (max_outer_iterations < 1) {
    return FieldError{"max_outer_iterations", "must be >= 1"};
  }
  if (plain_outer_iterations < 0) {
    return FieldError{"plain_outer_iterations", "must be >= 0"};
  }
  if (max_solver_iterations < 1) {
    return FieldError{"max_solver_iterations", "must be >= 1"};
  }
  if (!finitePositive(kinematic_weight)) {
    return FieldError{"kinematic_weight", "must be > 0"};
  }
  if (!std::isfinite(bound_margin) || bound_margin < 0.0 ||
      2.0 * bound_margin >= std::min(-a_min_mps2, a_max_mps2)) {
    return FieldError{"bound_margin", "must be >= 0 and small against the acceleration bounds"};
  }
  if (!finitePositive(constraint_weight)) {
    return FieldError{"constraint_weight", "must be > 0"};
  }
  if (!finitePositive(state_constraint_weight)) {
    return FieldError{"state_constraint_weight", "must be > 0"};
  }
  if (!finitePositive(kinematic_tolerance)) {
    return FieldError{"kinematic_tolerance", "must be > 0"};
  }
  return std::nullopt;
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kInfeasibleStart:
      return "infeasible_start";
    case PlanStatus::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

SpeedProfile brakingProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                            const PlannerOptions& options) {
  validate(start, 0.0, options);
  const detail::PiecewiseJerkMotion motion = detail::maxBraking(start, options);
  const int n = options.numIntervals();
  SpeedProfile p = emptyProfile(n + 1);
  for (int k = 0; k <= n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double t = k * options.dt_s;
    const PlannerState x = k == 0 ? start : motion.at(t);
    p.t_s[i] = t;
    p.s_m[i] = x.s_m;
    p.v_mps[i] = x.v_mps;
    p.a_mps2[i] = x.a_mps2;
  }
  // Jerk switches inside intervals: j_k is the mean jerk over [t_k, t_k+1] (within the bounds).
  for (std::size_t k = 0; k + 1 < p.t_s.size(); ++k) {
    p.j_mps3[k] = (p.a_mps2[k + 1] - p.a_mps2[k]) / options.dt_s;
  }
  finishSummary(p, limits, start, 0.0, options);
  // Kinematic mismatch of the knot samples against piecewise-constant mean jerks.
  const SpeedProfile integrated =
      integrateJerks(start, {p.j_mps3.begin(), p.j_mps3.end() - 1}, options.dt_s);
  double kin = 0.0;
  for (std::size_t k = 0; k < p.s_m.size(); ++k) {
    kin = std::max(
        {kin, std::abs(integrated.s_m[k] - p.s_m[k]), std::abs(integrated.v_mps[k] - p.v_mps[k])});
  }
  p.summary.max_kinematic_residual = kin;
  p.summary.termination = "braking profile (no optimisation)";
  p.summary.status = p.summary.max_limit_violation_mps > options.limit_tolerance_mps
                         ? PlanStatus::kInfeasibleStart
                         : PlanStatus::kOk;
  p.summary.usable = true;
  return p;
}

PlannerState startFromMeasured(double s_m, double v_mps, double a_mps2,
                               const PlannerOptions& options) {
  PlannerState start;
  start.s_m = s_m;
  start.v_mps = std::max(0.0, v_mps);
  start.a_mps2 =
      std::clamp(std::isfinite(a_mps2) ? a_mps2 : 0.0, options.a_min_mps2, options.a_max_mps2);
  return start;
}

SpeedProfile planSpeedProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                              double v_ref_mps, const PlannerOptions& options) {
  validate(start, v_ref_mps, options);
  SpeedProfile braking = brakingProfile(limits, start, options);
  if (braking.summary.status == PlanStatus::kInfeasibleStart) {
    // Only cluster limits out of reach: plan to them from where full braking meets them rather
    // than stopping. A stop point or a road limit out of reach keeps the braking profile, and so
    // does a plan that fails (the recursion moves nothing twice, so it ends).
    if (const auto moved = clusterLimitsFromBrakingReach(limits, start, options)) {
      SpeedProfile plan = planSpeedProfile(*moved, start, v_ref_mps, options);
      if (plan.summary.status == PlanStatus::kOk) {
        plan.summary.status = PlanStatus::kInfeasibleStart;
        plan.summary.max_limit_violation_mps = limitViolation(plan, limits, 0);
        plan.summary.termination =
            "infeasible start: cluster limits held from where full braking meets them; " +
            plan.summary.termination;
        return plan;
      }
    }
    braking.summary.termination = "infeasible start: even the braking profile violates a limit";
    return braking;
  }
  // Already stopping: v reaches 0 before a can return to 0 under j_max, so every plan ends in
  // standstill within the first interval(s); piecewise jerk cannot represent that, the braking
  // profile (easing off at j_max, then standstill) is the plan.
  if (start.v_mps > 0.0 && start.a_mps2 < 0.0 &&
      start.v_mps < start.a_mps2 * start.a_mps2 / (2.0 * options.j_max_mps3)) {
    braking.summary.termination = "stopping: v reaches 0 while a < 0; eases off to standstill";
    return braking;
  }
  const SpeedEnvelope envelope = plannerEnvelope(limits, start, options);
  OuterLoop loop(limits, start, v_ref_mps, options, envelope,
                 initialGuess(envelope, start, v_ref_mps, options));
  loop.run();
  return loop.result(std::move(braking));
}

SpeedProfile constantDecelerationProfile(const SpeedLimitProfile& limits, const PlannerState& start,
                                         double v_ref_mps, const PlannerOptions& options) {
  validate(start, v_ref_mps, options);
  const int n = options.numIntervals();
  const double dt = options.dt_s;
  const double v0 = start.v_mps;
  const double reach_m = v0 * n * dt;
  // The smallest constant deceleration that meets every sampled limit within reach.
  double decel = 0.0;
  double floor_v = v0;
  for (std::size_t i = 0; i < limits.s_m.size(); ++i) {
    const double d = limits.s_m[i] - start.s_m;
    if (d < 0.0 || d > reach_m) {
      continue;
    }
    const double lim = limits.v_limit_mps[i];
    if (lim < v0) {
      floor_v = std::min(floor_v, lim);
      if (d > 0.0) {
        decel = std::max(decel, (v0 * v0 - lim * lim) / (2.0 * d));
      }
    }
  }
  decel = std::min(decel, -options.a_min_mps2);
  if (decel <= 0.0) {
    floor_v = v0;
  }
  const double t_switch = decel > 0.0 ? (v0 - floor_v) / decel : 0.0;
  SpeedProfile p = emptyProfile(n + 1);
  for (int k = 0; k <= n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double t = k * dt;
    const double tb = std::min(t, t_switch);
    p.t_s[i] = t;
    p.v_mps[i] = v0 - decel * tb;
    p.s_m[i] = start.s_m + v0 * tb - 0.5 * decel * tb * tb + floor_v * (t - tb);
    p.a_mps2[i] = t < t_switch ? -decel : 0.0;
  }
  for (std::size_t k = 0; k + 1 < p.t_s.size(); ++k) {
    p.j_mps3[k] = (p.a_mps2[k + 1] - p.a_mps2[k]) / dt;
  }
  p.summary.max_limit_violation_mps = limitViolation(p, limits, 0);
  p.summary.termination = "constant deceleration baseline";
  p.summary.status = PlanStatus::kOk;
  p.summary.usable = true;
  return p;
}

}  // namespace srq::planning
