#pragma once
// PJSO cost term: acceleration at one knot (ride comfort; Zhou et al. 2020, Apollo PJSO).

#include <ceres/sized_cost_function.h>

#include <cmath>

namespace srq::planning::cost {

/// r = sqrt(w_accel) * a_k on the knot state x_k = (s, v, a).
class AccelerationCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  static constexpr int kStateIndexA = 2;  ///< index of a in the knot state (s, v, a)

  /// @param weight w_accel [1/(m/s^2)^2] (>= 0)
  static ceres::CostFunction* Create(double weight) { return new AccelerationCost(weight); }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = sqrt_weight_ * parameters[0][kStateIndexA];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = 0.0;
      jacobians[0][1] = 0.0;
      jacobians[0][kStateIndexA] = sqrt_weight_;
    }
    return true;
  }

 private:
  explicit AccelerationCost(double weight) : sqrt_weight_(std::sqrt(weight)) {}
  double sqrt_weight_;
};

}  // namespace srq::planning::cost
