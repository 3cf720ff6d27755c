#pragma once
// Piecewise-jerk kinematics between two knots as weighted equality residuals (Zhou et al. 2020):
// with jerk j constant on [t_k, t_k + dt],
//   a1 = a0 + j dt,  v1 = v0 + a0 dt + j dt^2 / 2,  s1 = s0 + v0 dt + a0 dt^2 / 2 + j dt^3 / 6.

#include <ceres/sized_cost_function.h>

#include <array>

#include "knot_state.hpp"

namespace srq::planning::cost {

/// Residuals (3) = weight * (x1 - Phi x0 - Gamma j) for the (s, v, a) of two consecutive knot
/// blocks x0 = x_k, x1 = x_k+1 (knot_state.hpp), j being x1's jerk slot. Linear, so the
/// Jacobians are constant.
class KinematicResidual final : public ceres::SizedCostFunction<3, kKnotSize, kKnotSize> {
 public:
  /// @param dt_s interval length [s] (> 0)
  /// @param weight scale of the residuals [-] (> 0; a penalty for the equality)
  static ceres::CostFunction* Create(double dt_s, double weight) {
    return new KinematicResidual(dt_s, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x0 = parameters[0];
    const double* x1 = parameters[1];
    const double j = x1[kJ];
    const double dt = dt_s_;
    const double dt2 = dt * dt;
    const double dt3 = dt2 * dt;
    residuals[0] = w_ * (x1[kS] - x0[kS] - x0[kV] * dt - x0[kA] * dt2 / 2.0 - j * dt3 / 6.0);
    residuals[1] = w_ * (x1[kV] - x0[kV] - x0[kA] * dt - j * dt2 / 2.0);
    residuals[2] = w_ * (x1[kA] - x0[kA] - j * dt);
    if (jacobians == nullptr) {
      return true;
    }
    if (jacobians[0] != nullptr) {  // d r / d x0, row-major 3 x 4
      double* J = jacobians[0];
      const std::array<std::array<double, kKnotSize>, 3> rows = {
          {{-w_, -w_ * dt, -w_ * dt2 / 2.0, 0.0}, {0.0, -w_, -w_ * dt, 0.0}, {0.0, 0.0, -w_, 0.0}}};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < kKnotSize; ++c) {
          J[r * kKnotSize + c] = rows[r][c];
        }
      }
    }
    if (jacobians[1] != nullptr) {  // d r / d x1: w I on (s, v, a), -w Gamma on j
      double* J = jacobians[1];
      const std::array<std::array<double, kKnotSize>, 3> rows = {{{w_, 0.0, 0.0, -w_ * dt3 / 6.0},
                                                                  {0.0, w_, 0.0, -w_ * dt2 / 2.0},
                                                                  {0.0, 0.0, w_, -w_ * dt}}};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < kKnotSize; ++c) {
          J[r * kKnotSize + c] = rows[r][c];
        }
      }
    }
    return true;
  }

 private:
  KinematicResidual(double dt_s, double weight) : dt_s_(dt_s), w_(weight) {}
  double dt_s_;
  double w_;
};

}  // namespace srq::planning::cost
