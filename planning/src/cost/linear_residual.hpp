#pragma once
// The linear terms of the PJSO (Zhou et al. 2020, Apollo PJSO): the comfort and reference-speed
// costs and the constraints held as weighted equalities while active (primal-dual active-set
// method; speed_optimizer.cpp). Each is one residual r = w * (c . x_k - b) on a knot block x_k
// (knot_state.hpp) with one or two non-zero coefficients, so one class evaluates them all: its
// Jacobian row is the constant w * c, and each subproblem stays a linear least-squares problem
// that one Gauss-Newton step solves exactly. Inactive constraints get no residual.

#include <ceres/sized_cost_function.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "knot_state.hpp"

namespace srq::planning::cost {

/// r = weight * (sum_t c_t x[i_t] - offset) on the knot block x_k, the i_t distinct components.
template <int kTerms>
class LinearResidual final : public ceres::SizedCostFunction<1, kKnotSize> {
 public:
  struct Term {
    int index;           ///< component of the knot block (kS, kV, kA, kJ)
    double coefficient;  ///< c_t
  };

  static ceres::CostFunction* Create(const std::array<Term, kTerms>& terms, double offset,
                                     double weight) {
    return new LinearResidual(terms, offset, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    double sum = terms_[0].coefficient * x[terms_[0].index];
    for (int t = 1; t < kTerms; ++t) {
      sum += terms_[t].coefficient * x[terms_[t].index];
    }
    residuals[0] = w_ * (sum - offset_);
    // Ceres may ask for no Jacobian at all; the row is zero but for the terms' components.
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill_n(jacobians[0], kKnotSize, 0.0);
      for (const Term& t : terms_) {
        jacobians[0][t.index] = w_ * t.coefficient;
      }
    }
    return true;
  }

 private:
  LinearResidual(const std::array<Term, kTerms>& terms, double offset, double weight)
      : terms_(terms), offset_(offset), w_(weight) {}
  std::array<Term, kTerms> terms_;
  double offset_;
  double w_;
};

/// Cost term: acceleration at one knot (ride comfort), r = sqrt(w_accel) * a_k.
/// @param weight w_accel [1/(m/s^2)^2] (>= 0)
inline ceres::CostFunction* accelerationCost(double weight) {
  return LinearResidual<1>::Create({{{kA, 1.0}}}, 0.0, std::sqrt(weight));
}

/// Cost term: jerk on the interval ending at a knot (ride comfort), r = sqrt(w_jerk) * j.
/// @param weight w_jerk [1/(m/s^3)^2] (>= 0)
inline ceres::CostFunction* jerkCost(double weight) {
  return LinearResidual<1>::Create({{{kJ, 1.0}}}, 0.0, std::sqrt(weight));
}

/// Cost term: deviation from the reference speed at one knot, r = sqrt(w_ref_speed) * (v_k -
/// v_ref_k).
/// @param weight w_ref_speed [1/(m/s)^2] (>= 0)
/// @param v_ref_mps reference speed at this knot [m/s]
inline ceres::CostFunction* referenceSpeedCost(double weight, double v_ref_mps) {
  return LinearResidual<1>::Create({{{kV, 1.0}}}, v_ref_mps, std::sqrt(weight));
}

/// Active bound x_i = bound: r = weight * (x_i - bound). The sign of the residual at the
/// subproblem's solution is the sign of the constraint's multiplier: for an upper bound, r > 0
/// means the bound holds the solution back (keep it), r < 0 means the solution would rather move
/// inside (release it).
/// @param index component of the knot block (kS, kV, kA, kJ)
/// @param bound the bound value the component is held at
/// @param weight scale w (> 0)
inline ceres::CostFunction* activeBoundResidual(int index, double bound, double weight) {
  return LinearResidual<1>::Create({{{index, 1.0}}}, bound, weight);
}

/// Active speed limit of one knot, v_k <= env(s_k), linearised at the previous solution's s:
/// v_k <= offset + slope * s_k (env is the piecewise-linear braking envelope of v_limit, so the
/// linearisation is exact while s_k stays in the same envelope segment). r = weight * (v_k -
/// slope * s_k - offset); r > 0 at the subproblem's solution: the limit holds the plan back (keep
/// it active).
/// @param slope d env / d s of the envelope segment [1/s]
/// @param offset env(s) - slope * s of that segment [m/s]
/// @param weight scale w (> 0)
inline ceres::CostFunction* speedLimitResidual(double slope, double offset, double weight) {
  return LinearResidual<2>::Create({{{kV, 1.0}, {kS, -slope}}}, offset, weight);
}

}  // namespace srq::planning::cost
