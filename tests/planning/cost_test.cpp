// Tests for planning/src/cost/*.hpp: every analytic Jacobian against ceres::GradientChecker
// (numeric differentiation), plus the residual values themselves.
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "cost/kinematic_residual.hpp"
#include "cost/knot_state.hpp"
#include "cost/linear_residual.hpp"

namespace srq::planning::cost {
namespace {

/// Checks the analytic Jacobians of `cost` at `params` with ceres::GradientChecker.
void expectGradientsMatch(const ceres::CostFunction& cost, std::vector<double*> params) {
  ceres::NumericDiffOptions numeric;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  // No ProbeResults: its Eigen matrices are allocated inside libceres and freed here, which
  // AddressSanitizer reports as a mismatched aligned free in the Debug build (Eigen built with
  // different alignment settings in the distribution's libceres).
  EXPECT_TRUE(checker.Probe(params.data(), 1e-8, nullptr))
      << "analytic Jacobian differs from the numeric one";
}

double evaluate1(const ceres::CostFunction& cost, std::vector<double*> params) {
  double r = 0.0;
  EXPECT_TRUE(cost.Evaluate(params.data(), &r, nullptr));
  return r;
}

/// A deliberately wrong Jacobian (factor 2): the checker must reject it, so the checks above
/// can fail.
class WrongJacobian final : public ceres::SizedCostFunction<1, 1> {
 public:
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    r[0] = 3.0 * p[0][0];
    if (j != nullptr && j[0] != nullptr) {
      j[0][0] = 6.0;
    }
    return true;
  }
};

TEST(GradientChecker, RejectsAWrongJacobian) {
  WrongJacobian cost;
  double x = 1.0;
  std::vector<double*> params{&x};
  ceres::NumericDiffOptions numeric;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, numeric);
  EXPECT_FALSE(checker.Probe(params.data(), 1e-8, nullptr));
}

// Knot blocks are x_k = (s, v, a, j of the interval ending at k); see cost/knot_state.hpp.
using Knot = std::array<double, kKnotSize>;

TEST(AccelerationCost, ValueAndGradient) {
  std::unique_ptr<ceres::CostFunction> cost(accelerationCost(4.0));
  Knot x{12.0, 7.0, -1.5, 0.3};
  EXPECT_DOUBLE_EQ(evaluate1(*cost, {x.data()}), 2.0 * -1.5);
  expectGradientsMatch(*cost, {x.data()});
}

TEST(JerkCost, ValueAndGradient) {
  std::unique_ptr<ceres::CostFunction> cost(jerkCost(9.0));
  Knot x{1.0, 2.0, 3.0, 0.7};
  EXPECT_DOUBLE_EQ(evaluate1(*cost, {x.data()}), 3.0 * 0.7);
  expectGradientsMatch(*cost, {x.data()});
}

TEST(ReferenceSpeedCost, ValueAndGradient) {
  std::unique_ptr<ceres::CostFunction> cost(referenceSpeedCost(0.25, 10.0));
  Knot x{3.0, 8.0, 0.4, -0.2};
  EXPECT_DOUBLE_EQ(evaluate1(*cost, {x.data()}), 0.5 * (8.0 - 10.0));
  expectGradientsMatch(*cost, {x.data()});
}

TEST(SpeedLimitResidual, ValueAndGradient) {
  // v <= 20 - 0.5 s at s = 30: bound 5; v = 6 -> r = w * 1.
  std::unique_ptr<ceres::CostFunction> cost(speedLimitResidual(-0.5, 20.0, 7.0));
  Knot x{30.0, 6.0, -1.0, 0.5};
  EXPECT_DOUBLE_EQ(evaluate1(*cost, {x.data()}), 7.0);
  expectGradientsMatch(*cost, {x.data()});
}

TEST(ActiveBoundResidual, ValueAndGradient) {
  std::unique_ptr<ceres::CostFunction> accel(activeBoundResidual(kA, -4.5, 10.0));
  Knot x{1.0, 2.0, -4.0, 1.0};
  EXPECT_DOUBLE_EQ(evaluate1(*accel, {x.data()}), 10.0 * 0.5);
  expectGradientsMatch(*accel, {x.data()});
  std::unique_ptr<ceres::CostFunction> jerk(activeBoundResidual(kJ, 2.0, 3.0));
  EXPECT_DOUBLE_EQ(evaluate1(*jerk, {x.data()}), -3.0);
  expectGradientsMatch(*jerk, {x.data()});
}

TEST(KinematicResidual, ZeroOnExactPiecewiseJerkStep) {
  const double dt = 0.1;
  const double j = 1.5;
  std::unique_ptr<ceres::CostFunction> cost(KinematicResidual::Create(dt, 100.0));
  Knot x0{5.0, 10.0, -2.0, 0.0};
  Knot x1{x0[kS] + x0[kV] * dt + x0[kA] * dt * dt / 2 + j * dt * dt * dt / 6,
          x0[kV] + x0[kA] * dt + j * dt * dt / 2, x0[kA] + j * dt, j};
  std::array<double, 3> r{};
  std::vector<double*> params{x0.data(), x1.data()};
  ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), nullptr));
  for (double ri : r) {
    EXPECT_NEAR(ri, 0.0, 1e-12);
  }
  // Off the manifold: a 0.01 m/s^2 error in a1 shows up scaled by the weight.
  x1[kA] += 0.01;
  ASSERT_TRUE(cost->Evaluate(params.data(), r.data(), nullptr));
  EXPECT_NEAR(r[2], 1.0, 1e-9);
  expectGradientsMatch(*cost, params);
}

}  // namespace
}  // namespace srq::planning::cost
