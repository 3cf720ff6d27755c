#pragma once
// One closed-loop run: sensing, the method's planner at 10 Hz, ego dynamics, the shared reactive
// layer, agents and collision checks.

#include <functional>
#include <optional>
#include <vector>

#include "srq/eval/conflict.hpp"
#include "srq/eval/ego_dynamics.hpp"
#include "srq/eval/metrics.hpp"
#include "srq/eval/options.hpp"
#include "srq/eval/scenario.hpp"
#include "srq/eval/sensing.hpp"

namespace srq::eval {

/// What a method's planner sees at a frame.
struct FrameContext {
  double t_s = 0.0;
  EgoKinematics ego;
  Position2d ego_xy_m{0.0, 0.0};
  double ego_yaw_rad = 0.0;
  const VisibilityGrid* grid = nullptr;
  /// Lidar sensing: the vehicle raster (the dynamic PVS read it, `grid` is the pedestrian
  /// raster); nullptr = `grid` serves both (fast sensing).
  const VisibilityGrid* grid_vehicle = nullptr;
  /// [m] route s at which the ego centre must stop: a stop line it has not yet served
  /// (Scenario::ego.stop_line_s_m, less half the ego length and half kStopLineReachM). A rule of
  /// the road, not an occlusion limit; every method plans it as a stop point. nullopt: none in
  /// force.
  std::optional<double> stop_s_m;
};

/// A method's output for a frame: a speed profile relative to the frame time.
struct FramePlan {
  std::vector<double> t_s;     ///< [s] from the frame time, increasing, t_s[0] = 0
  std::vector<double> v_mps;   ///< [m/s]
  std::vector<double> a_mps2;  ///< [m/s^2]
  bool usable = true;          ///< false: keep following the previous plan
  double risk_ms = 0.0;        ///< [ms] wall time of the risk stage (0 when the method has none)
  /// An occlusion limit (a risk cluster's v_c or the static phantom's stop curve) is the binding
  /// part of the limit just ahead of the ego at the frame (the freeze metric's "held by an
  /// occlusion limit", paper V-B).
  bool occlusion_binding = false;
  /// A risk cluster's limit is in force just ahead of the ego (markOcclusionLimits) at the frame.
  bool cluster_limited = false;
  /// ... and it lies strictly between its law's v_occ_min and v_occ_max (the law grades).
  bool cluster_graded = false;
};

using FramePlanner = std::function<FramePlan(const FrameContext&)>;

/// A scenario with its derived geometry (conflict zones), prepared once.
struct PreparedScenario {
  Scenario scenario;
  std::vector<std::optional<ConflictZone>> agent_zones;    ///< per occluded agent
  std::vector<std::optional<ConflictZone>> vehicle_zones;  ///< per scripted vehicle
};
/// @throws ValidationError when an occluded agent's path never meets the ego route.
PreparedScenario prepareScenario(Scenario scenario);

/// The random draws of one run, shared by every method (common random numbers).
struct RunDraws {
  bool agents_enabled = true;     ///< false: the agent-free run that the replay cache is made of
  std::vector<double> speed_mps;  ///< per occluded agent
  std::vector<double> meet_offset_s;  ///< per occluded agent
};
/// Draws for run `run` of a scenario from a base seed: a SplitMix64 stream per (seed, run) so
/// that results do not depend on which thread runs which run.
RunDraws drawRun(const Scenario& scenario, unsigned long long seed, int run);
/// The per-run seed drawRun uses (reported in runs.csv).
unsigned long long runSeed(unsigned long long seed, int run);

/// The agent-free run of one method, frame by frame. While no occluded agent is detected a run
/// senses exactly what the agent-free run sensed (undetected agents do not enter the raster),
/// so its frames can be replayed instead of recomputed. Valid for fast sensing only.
struct ReplayCache {
  struct Frame {
    EgoKinematics ego;
    FramePlan plan;
  };
  std::vector<Frame> frames;
};

struct EpisodeOptions {
  bool keep_trace = false;              ///< fill RunResult::trace_*
  const ReplayCache* replay = nullptr;  ///< replay frames from here while identical
  ReplayCache* record = nullptr;        ///< record every frame here (agent-free run)
};

/// Runs one episode until collision, goal or the scenario's time limit.
/// @param sensor a fresh Sensor per run (lidar mode keeps state)
RunResult runEpisode(const PreparedScenario& prepared, const EvalOptions& options,
                     const FramePlanner& planner, const RunDraws& draws, Sensor& sensor,
                     const EpisodeOptions& episode = {});

}  // namespace srq::eval
