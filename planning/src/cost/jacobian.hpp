#pragma once
// Shared by the single-block cost terms: each touches one or two components of its parameter
// block, so its Jacobian row is zero but for those, and Ceres may ask for no Jacobian at all.

#include <algorithm>

namespace srq::planning::cost {

/// The Jacobian row of a one-residual, one-block cost, zeroed over `block_size` entries for the
/// caller to set its non-zero components; nullptr when Ceres wants no Jacobian of that block.
inline double* zeroedJacobian(double** jacobians, int block_size) {
  if (jacobians == nullptr || jacobians[0] == nullptr) {
    return nullptr;
  }
  std::fill_n(jacobians[0], block_size, 0.0);
  return jacobians[0];
}

}  // namespace srq::planning::cost
