#pragma once
// The shared reactive layer of the closed-loop simulator: what every method does once a
// real agent has been detected (after the perception + actuation delay) and would be in the
// conflict zone when the ego is. Pure functions of the ego state, the zone and the agent.

#include "srq/eval/conflict.hpp"
#include "srq/eval/ego_dynamics.hpp"
#include "srq/eval/options.hpp"

namespace srq::eval {

/// [m] distance to standstill when the ego brakes at full strength from its state x: the
/// acceleration ramps from x.a_mps2 to -emergency_decel at emergency_jerk (stepEgo with step
/// dt_s). 0 for a stopped ego.
double brakingDistance(EgoKinematics x, const EgoLimits& limits, double dt_s);

/// [s] time the ego needs to reach route s s_target_m at full throttle (max_accel reached at
/// emergency_jerk, stepEgo with step dt_s); +infinity when it takes longer than horizon_s.
double timeAtFullThrottle(EgoKinematics x, double s_target_m, const EgoLimits& limits, double dt_s,
                          double horizon_s);

/// What the reactive layer asks for one known agent.
struct Reaction {
  bool active = false;  ///< false: nothing to yield to, follow the plan
  bool go = false;      ///< true: accelerate at max_accel to clear the zone before the agent
  double a_mps2 = 0.0;  ///< [m/s^2] the command (<= 0 unless go)
};

/// The decision for one agent at u agent_u_m (path arc length) moving at agent_v_mps:
///  - nothing when the agent has passed the zone (u > u_out), the ego has (s > s_out), or the ego
///    leaves the zone time_margin_s before the agent enters it at the present speeds;
///  - a stopped ego before the zone holds (a = 0);
///  - if brakingDistance() fits before s_in: brake to stop stop_margin_m before the zone with the
///    constant deceleration v^2 / (2 d) (full braking when d <= 5 cm);
///  - otherwise (too close to stop, or already in the zone), if full throttle takes the ego out of
///    the zone (s_out) before the agent reaches u_in: go;
///  - otherwise brake at full strength (a stopped ego holds): the least bad of the rest.
/// A brake or hold from any agent wins over a go from another (the caller combines them).
Reaction reactiveCommand(const ConflictZone& zone, double agent_u_m, double agent_v_mps,
                         const EgoKinematics& ego, const ReactiveOptions& options,
                         const EgoLimits& limits, double dt_s);

}  // namespace srq::eval
