#pragma once
// PJSO cost term: deviation from the reference speed at one knot (Zhou et al. 2020, Apollo PJSO).

#include <ceres/sized_cost_function.h>

#include <cmath>

#include "jacobian.hpp"
#include "knot_state.hpp"

namespace srq::planning::cost {

/// r = sqrt(w_ref_speed) * (v_k - v_ref_k) on the knot block x_k (knot_state.hpp).
class ReferenceSpeedCost final : public ceres::SizedCostFunction<1, kKnotSize> {
 public:
  /// @param weight w_ref_speed [1/(m/s)^2] (>= 0)
  /// @param v_ref_mps reference speed at this knot [m/s]
  static ceres::CostFunction* Create(double weight, double v_ref_mps) {
    return new ReferenceSpeedCost(weight, v_ref_mps);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_weight_ * (parameters[0][kV] - v_ref_mps_);
    double* J = zeroedJacobian(jacobians, kKnotSize);
    if (J != nullptr) {
      J[kV] = sqrt_weight_;
    }
    return true;
  }

 private:
  ReferenceSpeedCost(double weight, double v_ref_mps)
      : sqrt_weight_(std::sqrt(weight)), v_ref_mps_(v_ref_mps) {}
  double sqrt_weight_;
  double v_ref_mps_;
};

}  // namespace srq::planning::cost
