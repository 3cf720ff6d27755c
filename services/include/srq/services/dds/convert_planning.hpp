#pragma once
// Conversions of the planning values (speed limits, speed profile) to and from srq_msgs, with
// boundary validation (ValidationError naming the field). fromSpeedLimits() rebuilds a
// SpeedLimitProfile whose vLimitAt()/minOver() equal the sender's exactly, so a planner on the
// other side of DDS plans exactly what the perception side would (see srq_msgs.idl, SpeedLimits_).

#include <string>

#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/services/dds/messages.hpp"

namespace srq::dds {

/// Reasons of SpeedLimit entries.
inline constexpr const char* kLimitRoad = "road";
inline constexpr const char* kLimitOcclusion = "occlusion";
inline constexpr const char* kLimitStop = "stop";

/// Limits of one frame as they cross DDS.
struct StampedLimits {
  HeaderValue header;
  double ego_s_m = 0.0;  ///< [m] ego route s at the frame
  planning::SpeedLimitProfile limits;
};

/// The combined limit as entries: one "road" entry per sample of the base (road and curvature)
/// limit, [s_i, s_i+1] (the planner's envelope lives on that grid), one "occlusion" entry per
/// cluster with a limit, one "stop" entry for the stop point.
/// @throws InvalidArgument if the sample arrays differ in size.
SpeedLimitsMessage toSpeedLimits(const planning::SpeedLimitProfile& limits, double ego_s_m,
                                 const HeaderValue& header);

/// The inverse: base samples at each "road" entry's s_start_m, clusters from the "occlusion"
/// entries, the stop point; v_limit_mps re-evaluated at the samples.
/// @throws ValidationError naming the field: non-finite or negative values, s_end < s_start,
/// unknown reason, road samples not strictly increasing, no road entry, more than one stop entry,
/// stop_decel_mps2 <= 0 or stop_margin_m < 0 with a stop entry, bad stamp, non-finite ego_s_m.
StampedLimits fromSpeedLimits(const msg::SpeedLimits& m);

/// A profile and its summary (status string from planning::toString).
SpeedProfileMessage toSpeedProfile(const planning::SpeedProfile& profile,
                                   const HeaderValue& header);

/// The inverse (status parsed back; unknown status strings are rejected).
/// @throws ValidationError naming the field: arrays of different lengths, non-finite values,
/// unknown status, bad stamp.
planning::SpeedProfile fromSpeedProfile(const msg::SpeedProfile& m);

}  // namespace srq::dds
