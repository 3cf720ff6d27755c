#pragma once
// Piecewise-jerk kinematics between two knots as weighted equality residuals (Zhou et al. 2020):
// with jerk j constant on [t_k, t_k + dt],
//   a1 = a0 + j dt,  v1 = v0 + a0 dt + j dt^2 / 2,  s1 = s0 + v0 dt + a0 dt^2 / 2 + j dt^3 / 6.

#include <ceres/sized_cost_function.h>

namespace srq::planning::cost {

/// Residuals (3) = weight * (x1 - Phi x0 - Gamma j) on x0 = (s, v, a)_k, j_k and x1 =
/// (s, v, a)_k+1. Linear, so the Jacobians are constant.
class KinematicResidual final : public ceres::SizedCostFunction<3, 3, 1, 3> {
 public:
  static constexpr int kS = 0;
  static constexpr int kV = 1;
  static constexpr int kA = 2;

  /// @param dt_s interval length [s] (> 0)
  /// @param weight scale of the residuals [-] (> 0; a penalty for the equality)
  static ceres::CostFunction* Create(double dt_s, double weight) {
    return new KinematicResidual(dt_s, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x0 = parameters[0];
    const double j = parameters[1][0];
    const double* x1 = parameters[2];
    const double dt = dt_s_;
    const double dt2 = dt * dt;
    const double dt3 = dt2 * dt;
    residuals[kS] = w_ * (x1[kS] - x0[kS] - x0[kV] * dt - x0[kA] * dt2 / 2.0 - j * dt3 / 6.0);
    residuals[kV] = w_ * (x1[kV] - x0[kV] - x0[kA] * dt - j * dt2 / 2.0);
    residuals[kA] = w_ * (x1[kA] - x0[kA] - j * dt);
    if (jacobians == nullptr) {
      return true;
    }
    if (jacobians[0] != nullptr) {  // d r / d x0, row-major 3 x 3
      double* J = jacobians[0];
      J[0] = -w_, J[1] = -w_ * dt, J[2] = -w_ * dt2 / 2.0;
      J[3] = 0.0, J[4] = -w_, J[5] = -w_ * dt;
      J[6] = 0.0, J[7] = 0.0, J[8] = -w_;
    }
    if (jacobians[1] != nullptr) {  // d r / d j, 3 x 1
      jacobians[1][0] = -w_ * dt3 / 6.0;
      jacobians[1][1] = -w_ * dt2 / 2.0;
      jacobians[1][2] = -w_ * dt;
    }
    if (jacobians[2] != nullptr) {  // d r / d x1 = w I
      double* J = jacobians[2];
      for (int i = 0; i < 9; ++i) J[i] = (i % 4 == 0) ? w_ : 0.0;
    }
    return true;
  }

 private:
  KinematicResidual(double dt_s, double weight) : dt_s_(dt_s), w_(weight) {}
  double dt_s_;
  double w_;
};

}  // namespace srq::planning::cost
