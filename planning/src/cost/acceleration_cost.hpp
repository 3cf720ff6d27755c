#pragma once
// PJSO cost term: acceleration at one knot (ride comfort; Zhou et al. 2020, Apollo PJSO).

#include <ceres/sized_cost_function.h>

#include <cmath>

#include "jacobian.hpp"
#include "knot_state.hpp"

namespace srq::planning::cost {

/// r = sqrt(w_accel) * a_k on the knot block x_k (knot_state.hpp).
class AccelerationCost final : public ceres::SizedCostFunction<1, kKnotSize> {
 public:
  /// @param weight w_accel [1/(m/s^2)^2] (>= 0)
  static ceres::CostFunction* Create(double weight) { return new AccelerationCost(weight); }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_weight_ * parameters[0][kA];
    double* J = zeroedJacobian(jacobians, kKnotSize);
    if (J != nullptr) {
      J[kA] = sqrt_weight_;
    }
    return true;
  }

 private:
  explicit AccelerationCost(double weight) : sqrt_weight_(std::sqrt(weight)) {}
  double sqrt_weight_;
};

}  // namespace srq::planning::cost
