#pragma once
// Internal: the time-optimal braking profile in continuous time (bang-bang jerk), used for the
// infeasible start, the solver fallback and the feasibility test of planSpeedProfile().

#include <vector>

#include "srq/planning/speed_optimizer.hpp"

namespace srq::planning::detail {

/// Piecewise-constant jerk from a start state; after the last segment the vehicle stands still
/// (v = 0, a = 0). A segment that would make v negative ends the motion where v reaches 0.
class PiecewiseJerkMotion {
 public:
  struct Segment {
    double duration_s;
    double jerk_mps3;
  };
  PiecewiseJerkMotion(const PlannerState& start, std::vector<Segment> segments);
  /// State at time t >= 0.
  PlannerState at(double t_s) const;

 private:
  struct Knot {
    double t_s = 0.0;
    PlannerState x;
    double jerk_mps3 = 0.0;
    double duration_s = 0.0;
  };
  std::vector<Knot> knots_;
  PlannerState rest_;
  double rest_t_s_ = 0.0;
};

/// Jerk j_min towards a_min, hold a_min, then j_max so that a and v reach 0 together.
PiecewiseJerkMotion maxBraking(const PlannerState& start, const PlannerOptions& options);

}  // namespace srq::planning::detail
