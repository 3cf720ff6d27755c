#pragma once
// The four driving methods of the paper's evaluation (V-A), as frame planners for the simulator:
//  proposed  : SRQ risk -> speed limits (IV-E) -> PJSO
//  baseline1 : PJSO with road and curvature limits only (no occlusion awareness)
//  baseline2 : particle filter risk (Yu et al. 2019; particles carried across frames,
//              risk/particles.hpp) -> the same speed limits -> PJSO
//  baseline3 : set-based risk (Koschi & Althoff 2020) -> the same speed limits -> PJSO
//  proposed-memory : proposed with the occlusion memory across frames (risk.memory on,
//                    docs/occlusion_memory.md); its options start from proposed's
// Every method shares the simulator's reactive layer.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "srq/eval/episode.hpp"
#include "srq/planning/speed_limits.hpp"
#include "srq/planning/speed_optimizer.hpp"
#include "srq/risk/ego_state.hpp"
#include "srq/risk/occlusion_memory.hpp"
#include "srq/risk/particles.hpp"
#include "srq/risk/risk_options.hpp"

namespace srq::eval {

enum class Method { kProposed, kBaseline1, kBaseline2, kBaseline3, kProposedMemory };

/// "proposed", "baseline1", "baseline2", "baseline3", "proposed-memory".
std::string_view toString(Method method);
/// Inverse of toString (every known method); nullopt otherwise.
std::optional<Method> parseMethod(std::string_view text);
/// The paper's four, in table order (the default set of a run).
std::vector<Method> allMethods();
/// The paper's four and proposed-memory.
std::vector<Method> knownMethods();

/// Whether the method's planner carries state from frame to frame (proposed-memory's occlusion
/// memory, baseline2's particle filter): its runs must see every frame (no replay).
bool hasFrameState(Method method);

/// Risk and planning parameters of one method.
struct MethodOptions {
  risk::RiskOptions risk;
  planning::SpeedLimitOptions limits;
  planning::PlannerOptions planner;
};

/// The ego state the risk stage sees at a frame (position, heading, speed, acceleration and the
/// scenario's ego box).
risk::EgoState riskEgoState(const Scenario& scenario, const FrameContext& ctx);

/// The frame planner of a method on a scenario. Not thread-safe (one per worker).
/// @throws InvalidArgument if the options are invalid.
FramePlanner makePlanner(Method method, const Scenario& scenario, const MethodOptions& options);

/// Sets plan.occlusion_binding / cluster_limited / cluster_graded from a frame's limits just
/// ahead of the ego: over [s, s + 5 m + 1 s x v] (see FramePlan); the lowest cluster limit there
/// decides cluster_graded. `stop_is_occlusion` false: the limits' stop point is a rule of the
/// road (a stop line), not the static phantom's, and does not count as an occlusion limit.
void markOcclusionLimits(const planning::SpeedLimitProfile& limits, double ego_s_m,
                         double ego_speed_mps, const planning::SpeedLimitOptions& options,
                         FramePlan& plan, bool stop_is_occlusion = true);

/// The limits and plan of one frame with their inputs, for plots and debugging. The route
/// profile is the one the limits were clustered from: sampled from the frame's painted risk map
/// (the assessed profile where the route leaves the raster; empty for baseline 1).
struct FrameDebug {
  std::vector<double> risk_s_m;
  std::vector<double> risk;             ///< vehicle + pedestrian (a summary only, never a limit)
  std::vector<double> vehicle_risk;     ///< phantom vehicle route risk density [m^2/s]
  std::vector<double> pedestrian_risk;  ///< phantom pedestrian route risk density [m^3/s]
  planning::SpeedLimitProfile limits;
  planning::SpeedProfile profile;
  /// The occlusion memory's update (proposed-memory) or the particle filter's (baseline2)
  /// included.
  double risk_ms = 0.0;
  bool rule_stop = false;  ///< the limits' stop point is the stop line's (FrameContext::stop_s_m)
};
/// What a run's planner carries from frame to frame; each method uses its own part
/// (hasFrameState): proposed-memory the occlusion memory, baseline2 the particle filter.
struct FrameState {
  risk::OcclusionMemory memory;
  risk::ParticleFilterState particles;
};
/// `state`: the run's state, the method's part updated in place on the frame's stamp ctx.t_s;
/// nullptr runs the frame memoryless (baseline2: risk::assessParticles).
FrameDebug planFrameDebug(Method method, const Scenario& scenario, const MethodOptions& options,
                          const FrameContext& ctx, FrameState* state = nullptr);

}  // namespace srq::eval
