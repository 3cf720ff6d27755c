#pragma once
// PJSO cost term: jerk on one interval (ride comfort; Zhou et al. 2020, Apollo PJSO).

#include <ceres/sized_cost_function.h>

#include <cmath>

#include "jacobian.hpp"
#include "knot_state.hpp"

namespace srq::planning::cost {

/// r = sqrt(w_jerk) * j on the jerk slot of a knot block x_k (knot_state.hpp).
class JerkCost final : public ceres::SizedCostFunction<1, kKnotSize> {
 public:
  /// @param weight w_jerk [1/(m/s^3)^2] (>= 0)
  static ceres::CostFunction* Create(double weight) { return new JerkCost(weight); }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_weight_ * parameters[0][kJ];
    double* J = zeroedJacobian(jacobians, kKnotSize);
    if (J != nullptr) {
      J[kJ] = sqrt_weight_;
    }
    return true;
  }

 private:
  explicit JerkCost(double weight) : sqrt_weight_(std::sqrt(weight)) {}
  double sqrt_weight_;
};

}  // namespace srq::planning::cost
