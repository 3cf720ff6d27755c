#pragma once
// The speed limit of one knot, v_k <= env(s_k), linearised at the previous solution's s:
//   v_k <= offset + slope * s_k
// (env is the piecewise-linear braking envelope of v_limit, so the linearisation is exact while
// s_k stays in the same envelope segment). Held as a weighted equality while active
// (primal-dual active-set method; speed_optimizer.cpp).

#include <ceres/sized_cost_function.h>

#include "jacobian.hpp"
#include "knot_state.hpp"

namespace srq::planning::cost {

/// r = weight * (v_k - slope * s_k - offset) on the knot block x_k (knot_state.hpp).
/// r > 0 at the subproblem's solution: the limit holds the plan back (keep it active).
class SpeedLimitResidual final : public ceres::SizedCostFunction<1, kKnotSize> {
 public:
  /// @param slope d env / d s of the envelope segment [1/s]
  /// @param offset env(s) - slope * s of that segment [m/s]
  /// @param weight scale w (> 0)
  static ceres::CostFunction* Create(double slope, double offset, double weight) {
    return new SpeedLimitResidual(slope, offset, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    residuals[0] = w_ * (x[kV] - slope_ * x[kS] - offset_);
    double* J = zeroedJacobian(jacobians, kKnotSize);
    if (J != nullptr) {
      J[kS] = -w_ * slope_;
      J[kV] = w_;
    }
    return true;
  }

 private:
  SpeedLimitResidual(double slope, double offset, double weight)
      : slope_(slope), offset_(offset), w_(weight) {}
  double slope_;
  double offset_;
  double w_;
};

}  // namespace srq::planning::cost
