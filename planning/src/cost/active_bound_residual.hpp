#pragma once
// An inequality constraint of the PJSO that is active in the current active set, as a weighted
// equality x_i = bound (primal-dual active-set method; speed_optimizer.cpp). Inactive
// constraints get no residual, so each subproblem is a linear least-squares problem that one
// Gauss-Newton step solves exactly.

#include <ceres/sized_cost_function.h>

#include "jacobian.hpp"

namespace srq::planning::cost {

/// r = weight * (x_i - bound) on component `index` of a parameter block of size kBlockSize.
/// The sign of the residual at the subproblem's solution is the sign of the constraint's
/// multiplier: for an upper bound, r > 0 means the bound holds the solution back (keep it),
/// r < 0 means the solution would rather move inside (release it).
template <int kBlockSize>
class ActiveBoundResidual final : public ceres::SizedCostFunction<1, kBlockSize> {
 public:
  /// @param index component of the block (0 <= index < kBlockSize)
  /// @param bound the bound value the component is held at
  /// @param weight scale w (> 0)
  static ceres::CostFunction* Create(int index, double bound, double weight) {
    return new ActiveBoundResidual(index, bound, weight);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = w_ * (parameters[0][index_] - bound_);
    double* J = zeroedJacobian(jacobians, kBlockSize);
    if (J != nullptr) {
      J[index_] = w_;
    }
    return true;
  }

 private:
  ActiveBoundResidual(int index, double bound, double weight)
      : index_(index), bound_(bound), w_(weight) {}
  int index_;
  double bound_;
  double w_;
};

}  // namespace srq::planning::cost
