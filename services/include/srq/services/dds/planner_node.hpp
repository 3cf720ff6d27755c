#pragma once
// The planner service's logic (srq-planner-service): rt/speed_limits + rt/ego_state in,
// rt/speed_profile out (header.stamp = the limits' stamp), counters on rt/srq/status.
//
// Every accepted limits message gets one profile, in order (RELIABLE end to end: no frame is
// dropped; a restarted planner first re-plans the TRANSIENT_LOCAL history, then resumes with the
// next limits; planning takes a few ms, so that backlog clears at once). The start
// state is s = limits.ego_s_m and the speed and acceleration of the ego state nearest the limits'
// stamp (within ego_match_s), clamped as FramePipeline does, so the profile equals
// FrameOutput::profile for the same frame. Topics are not ordered among themselves: limits that
// overtake their ego state wait for it (up to ego_wait_s of wall time, or until a newer ego state
// shows none will match), then plan from the newest ego state.
//
// With dds.planner_input: risk_map the planner reads a GridMap on dds.risk_map_topic (default
// rt/occlusion_risk/route_grid, the class layers over the route corridor; rt/occlusion_risk/grid
// or another producer's whole map work alike) and rt/occlusion_risk/stop (same stamp) instead, samples the map along the scene's route (or the
// one received on rt/srq/route) with planning::limitsFromRiskGrid, publishes those limits on
// rt/speed_limits and plans as above (ego s = the ego state projected onto the route as
// FramePipeline does). A map it cannot use (frame id not `map`, stale or out-of-order stamp, bad
// layout, NaN / negative cells, the route leaving it, no stop message within ego_wait_s) is
// rejected in one line, counted, and answered with planning::conservativeLimits; a map whose
// stop message says the frame was not assessed gets the stop limit (docs/route_sampling.md).

#include <atomic>
#include <memory>

#include "srq/planning/speed_optimizer.hpp"
#include "srq/services/config_dds.hpp"
#include "srq/services/dds/boundary.hpp"
#include "srq/services/dds/convert.hpp"

namespace srq::dds {

/// The planner start state from limits and an ego state (FramePipeline's rule: v >= 0, a clamped
/// to [a_min, a_max], non-finite a -> 0).
planning::PlannerState plannerStart(double ego_s_m, const StampedEgoState& ego,
                                    const planning::PlannerOptions& options);

class PlannerNode {
 public:
  /// @throws IoError from DDS.
  explicit PlannerNode(const services::ServiceConfig& config);
  ~PlannerNode();
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;
  PlannerNode(PlannerNode&&) = delete;  // owns the DDS entities; one per process
  PlannerNode& operator=(PlannerNode&&) = delete;

  /// Serves until `stop` is set. Returns the number of profiles published.
  std::uint64_t run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace srq::dds
