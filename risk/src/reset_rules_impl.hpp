#pragma once
// The reset rules that every state carried across frames shares (the occlusion memory and the
// particle filter): the state describes one earlier frame, and it is only sound to carry it on
// when the new frame follows that one in time, in place and on the same map and route.

#include <cmath>
#include <cstdint>

#include "srq/risk/ego_state.hpp"
#include "srq/risk/occlusion_memory.hpp"
#include "srq/risk/route.hpp"

namespace srq::risk::detail {

/// Why `prev` cannot be carried on to the frame (ego, stamp_s) on the map `map_key` and `route`,
/// in order: no state, the stamp not after the state's (or not finite), a gap over max_gap_s, the
/// ego moved more than max_ego_speed_mps * dt + pose_jump_tolerance_m, another map, another
/// route; kNone when it can.
inline MemoryReset sequenceReset(const FrameSequenceState& prev, std::uint64_t map_key,
                                 const Route& route, const EgoState& ego, double stamp_s,
                                 const OcclusionMemoryOptions& o) {
  if (!prev.valid) {
    return MemoryReset::kFirstFrame;
  }
  if (!std::isfinite(stamp_s) || !(stamp_s > prev.stamp_s)) {
    return MemoryReset::kStampNotIncreasing;
  }
  const double dt = stamp_s - prev.stamp_s;
  if (dt > o.max_gap_s) {
    return MemoryReset::kStampGap;
  }
  if (!(ego.position_m - prev.ego_position_m).allFinite() ||
      (ego.position_m - prev.ego_position_m).norm() >
          o.max_ego_speed_mps * dt + o.pose_jump_tolerance_m) {
    return MemoryReset::kPoseJump;
  }
  if (map_key != prev.map_key) {
    return MemoryReset::kMapChanged;
  }
  if (route.laneIds() != prev.route) {
    return MemoryReset::kRouteChanged;
  }
  return MemoryReset::kNone;
}

/// The record of the frame (ego, stamp_s, map_key, route) for the state that describes it;
/// `carried`: the state goes on from `prev` (sequenceReset gave kNone), so one more frame counts.
inline FrameSequenceState nextSequenceState(const FrameSequenceState& prev, bool carried,
                                            std::uint64_t map_key, const Route& route,
                                            const EgoState& ego, double stamp_s) {
  FrameSequenceState next;
  next.valid = true;
  next.stamp_s = stamp_s;
  next.ego_position_m = ego.position_m;
  next.map_key = map_key;
  next.route = route.laneIds();
  next.frames = carried ? prev.frames + 1 : 0;
  return next;
}

}  // namespace srq::risk::detail
