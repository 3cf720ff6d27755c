#pragma once
// Where an agent's path meets the ego route, and when to release an occluded agent so that it
// meets the ego there (paper V: occluded agents "timed so that they would meet the ego").

#include <optional>
#include <vector>

#include "srq/base/polyline.hpp"
#include "srq/risk/route.hpp"

namespace srq::eval {

/// The first region where the ego box (centre on the route at s) and the agent box (centre on its
/// path at u) overlap. s is the ego centre's route s, u the agent centre's path arc length.
struct ConflictZone {
  double s_in_m = 0.0;   ///< [m] first ego s with an overlap
  double s_out_m = 0.0;  ///< [m] last ego s of the region (capped, see computeConflictZone)
  double u_in_m = 0.0;   ///< [m] first agent u overlapping an ego s in [s_in, s_out]
  double u_out_m = 0.0;  ///< [m] last such agent u
  double sMid_m() const { return 0.5 * (s_in_m + s_out_m); }
  double uMid_m() const { return 0.5 * (u_in_m + u_out_m); }
};

/// Box sizes for the conflict test.
struct BoxSize {
  double length_m = 4.5;
  double width_m = 1.8;
};

/// Samples ego s and agent u every step_m and finds the first run of ego s (from start_s_m on)
/// whose box overlaps the agent box somewhere on its path. Merging paths overlap over a long
/// stretch: the region is capped at max_length_m of ego s.
/// @return nullopt when the paths never come close enough to overlap.
std::optional<ConflictZone> computeConflictZone(const Route& route, const BoxSize& ego,
                                                double start_s_m, const Polyline& agent_path,
                                                const BoxSize& agent, double step_m = 0.25,
                                                double max_length_m = 10.0);

/// Release of an occluded agent (paper V): it starts at u0 = u_mid - v_agent * (t_ego + offset),
/// where t_ego is the time the ego needs to reach the middle of the zone, so that without
/// reactions both would be at the zone's middle together (offset < 0: the agent is early). u0 is
/// clamped to [0, u_mid]: an agent that would have to start before its path begins starts at its
/// beginning (and arrives later).
/// @return [m] start arc length u0 on the agent path
double releaseArcLength(const ConflictZone& zone, double ego_time_to_mid_s, double agent_speed_mps,
                        double meet_offset_s);

/// Time [s] for a planned speed profile (t_s from now, v_mps; linear between knots) to cover
/// distance_m; beyond the plan's end the last speed (at least min_speed_mps) holds.
double timeToCover(const std::vector<double>& t_s, const std::vector<double>& v_mps,
                   double t_from_s, double distance_m, double min_speed_mps);

}  // namespace srq::eval
