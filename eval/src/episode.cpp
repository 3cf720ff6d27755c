#include "srq/eval/episode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "srq/base/errors.hpp"
#include "srq/eval/reactive.hpp"

namespace srq::eval {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from the top 53 bits (same on every platform, unlike std distributions).
double uniform01(std::uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
}

OrientedBox boxOnPath(const Polyline& path, double u, double length, double width, double height) {
  OrientedBox b;
  b.center_m = path.pointAt(u);
  b.yaw_rad = path.headingAt(u);
  b.length_m = length;
  b.width_m = width;
  b.height_m = height;
  return b;
}

// Plan value at time tau (linear between knots, ends held).
void samplePlan(const FramePlan& plan, double tau, double& v, double& a) {
  if (plan.t_s.empty()) {
    v = 0.0;
    a = 0.0;
    return;
  }
  if (tau <= plan.t_s.front()) {
    v = plan.v_mps.front();
    a = plan.a_mps2.front();
    return;
  }
  if (tau >= plan.t_s.back()) {
    v = plan.v_mps.back();
    a = 0.0;
    return;
  }
  const auto it = std::upper_bound(plan.t_s.begin(), plan.t_s.end(), tau);
  const std::size_t k = static_cast<std::size_t>(it - plan.t_s.begin()) - 1;
  const double w = (tau - plan.t_s[k]) / (plan.t_s[k + 1] - plan.t_s[k]);
  v = plan.v_mps[k] + w * (plan.v_mps[k + 1] - plan.v_mps[k]);
  a = plan.a_mps2[k] + w * (plan.a_mps2[k + 1] - plan.a_mps2[k]);
}

struct AgentState {
  bool released = false;
  bool active = false;  // released and still on its path
  double u_m = 0.0;
  double v_mps = 0.0;
  double v_target_mps = 0.0;
  double detect_t_s = -1.0;  // first detection
};

}  // namespace

unsigned long long runSeed(unsigned long long seed, int run) {
  std::uint64_t st = seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(run) + 1;
  return splitmix64(st);
}

RunDraws drawRun(const Scenario& scenario, unsigned long long seed, int run) {
  RunDraws d;
  std::uint64_t st = runSeed(seed, run);
  for (const OccludedAgentSpec& a : scenario.agents) {
    d.speed_mps.push_back(a.speed_min_mps + (a.speed_max_mps - a.speed_min_mps) * uniform01(st));
    d.meet_offset_s.push_back(a.meet_offset_min_s +
                              (a.meet_offset_max_s - a.meet_offset_min_s) * uniform01(st));
  }
  return d;
}

PreparedScenario prepareScenario(Scenario scenario) {
  PreparedScenario p;
  const BoxSize ego{scenario.ego.length_m, scenario.ego.width_m};
  for (const OccludedAgentSpec& a : scenario.agents) {
    auto z = computeConflictZone(scenario.route, ego, scenario.ego.start_s_m, a.path,
                                 BoxSize{a.length_m, a.width_m});
    if (!z) {
      throw ValidationError(scenario.source + ": occluded agent '" + a.name +
                            "' never meets the ego route");
    }
    p.agent_zones.push_back(z);
  }
  for (const ScriptedVehicle& v : scenario.vehicles) {
    p.vehicle_zones.push_back(computeConflictZone(scenario.route, ego, scenario.ego.start_s_m,
                                                  v.path, BoxSize{v.length_m, v.width_m}));
  }
  p.scenario = std::move(scenario);
  return p;
}

namespace {

// A plan that keeps following `plan` from `shift_s` after its frame time on (its knots from
// there, re-timed to the new frame).
FramePlan shiftedPlan(const FramePlan& plan, double shift_s, double risk_ms) {
  FramePlan kept;
  for (std::size_t k = 0; k < plan.t_s.size(); ++k) {
    if (plan.t_s[k] >= shift_s) {
      kept.t_s.push_back(plan.t_s[k] - shift_s);
      kept.v_mps.push_back(plan.v_mps[k]);
      kept.a_mps2.push_back(plan.a_mps2[k]);
    }
  }
  kept.risk_ms = risk_ms;
  return kept;
}

/// The reactive layer's requests of one step, merged: the strongest brake or hold wins, and a
/// brake for one agent wins over clearing for another.
struct ReactionMerge {
  bool reacting = false;
  double a_brake_mps2 = std::numeric_limits<double>::infinity();  // +inf: no brake or hold

  void add(const Reaction& rc) {
    if (!rc.active) {
      return;
    }
    reacting = true;
    if (!rc.go) {
      a_brake_mps2 = std::min(a_brake_mps2, rc.a_mps2);
    }
  }
};

/// Acceleration command and jerk limit of one step.
struct EgoCommand {
  double a_mps2 = 0.0;
  double jerk_mps3 = 0.0;
};

/// One closed-loop run (runEpisode) as named steps over its state: a frame (sense, plan or
/// replay, detect a settled world), the release of occluded agents, the ego's step under the
/// plan and the reactive layer, the agents' step and the end checks.
class Episode {
 public:
  Episode(const PreparedScenario& prepared, const EvalOptions& options, const FramePlanner& planner,
          const RunDraws& draws, Sensor& sensor, const EpisodeOptions& episode);

  /// Steps until collision, goal or the time limit; the run's result.
  RunResult run();

 private:
  // Freeze (paper V-B): stood still while an occlusion limit holds the ego, for >= 5 s.
  static constexpr double kStoppedMps = 0.1;
  static constexpr double kFreezeS = 5.0;

  /// Ego footprint at arc length `s` of the route.
  OrientedBox egoBox(double s) const;
  /// Occluded agent `k` at its current arc length.
  OrientedBox agentBox(std::size_t k) const;
  /// Arc length of scripted vehicle `k` at time `t` (held at its path's end).
  double vehicleU(std::size_t k, double t) const;
  /// Scripted vehicle `k` at time `t`.
  OrientedBox vehicleBox(std::size_t k, double t) const;

  /// A planning frame at `step`; true when the rest of the run repeats it (the run is scored to
  /// its end and stops).
  bool frame(int step, double t);
  /// The world at time `t`: occluders and scripted vehicles as statics, active agents as agents
  /// (their indices in `active_ids`).
  WorldShapes frameShapes(double t, std::vector<std::size_t>& active_ids) const;
  /// Replays the agent-free run's frame while the run is indistinguishable from it; false (and
  /// no replay from here on) otherwise.
  bool replayFrame(const WorldShapes& shapes, const Position3d& sensor_m);
  /// Senses, notes first detections and asks the method for a fresh plan.
  void planFrame(const WorldShapes& shapes, const std::vector<std::size_t>& active_ids,
                 const Position3d& sensor_m, const Position2d& ego_xy, double yaw, double t);
  /// Takes a fresh plan, or keeps following the previous one when the fresh one is unusable.
  void adoptPlan(FramePlan fresh, double t);
  /// True when the world no longer changes: no agent on the move, scripted traffic stopped.
  bool worldStatic(double t) const;
  /// Detects the fixed point (a frozen ego in a static world stays frozen); true: the rest of
  /// the run has been scored.
  bool settled(int step, double t);
  /// Scores the steps from `step` to the time limit as repeats of a stopped frame.
  void scoreRest(int step);
  /// Releases occluded agents when the ego passes their trigger (paper V timing).
  void releaseAgents(double t);
  /// The method's plan, then the shared reactive layer.
  EgoCommand command(double t) const;
  /// Advances the ego by one step and scores it.
  void advanceEgo(double t);
  /// The stop line still to be served: the route s where the ego centre must stop.
  std::optional<double> stopLineHold() const;
  /// Counts the ego's stand at the stop line after a step; served once it stood stop_dwell_s
  /// with its front within kStopLineReachM of the line (or once its front passed the line).
  void serveStopLine();
  /// Advances the active occluded agents by one step.
  void moveAgents();
  /// Collision and goal checks after the step from `t`.
  void checkEnd(double t);
  /// Fills the run's totals after its last step.
  RunResult finish(int step);

  const PreparedScenario& prepared_;
  const Scenario& sc_;
  const EvalOptions& options_;
  const SimOptions& so_;
  const EgoLimits& lim_;
  const FramePlanner& planner_;
  const RunDraws& draws_;
  Sensor& sensor_;
  const EpisodeOptions& episode_;
  const double dt_;
  const int steps_per_frame_;
  const int max_steps_;
  const Polyline& route_path_;

  RunResult res_;
  EgoKinematics ego_;
  std::vector<AgentState> agents_;
  FramePlan plan_;
  double plan_t0_ = 0.0;
  bool have_plan_ = false;
  bool replaying_;
  double risk_ms_sum_ = 0.0;
  int frames_ = 0;
  int computed_ = 0;
  std::vector<double> accel_trace_;  // realised acceleration of every step (discomfort score)
  // Fixed point detection (a frozen ego in a static world stays frozen).
  EgoKinematics prev_frame_ego_{-1.0, -1.0, -1.0};
  bool prev_frame_static_ = false;
  bool ended_ = false;
  double held_s_ = 0.0;
  bool stop_line_served_ = false;
  double stop_line_stood_s_ = 0.0;
};

Episode::Episode(const PreparedScenario& prepared, const EvalOptions& options,
                 const FramePlanner& planner, const RunDraws& draws, Sensor& sensor,
                 const EpisodeOptions& episode)
    : prepared_(prepared),
      sc_(prepared.scenario),
      options_(options),
      so_(options.sim),
      lim_(options.ego),
      planner_(planner),
      draws_(draws),
      sensor_(sensor),
      episode_(episode),
      dt_(so_.step_s),
      steps_per_frame_(std::max(1, static_cast<int>(std::lround(so_.replan_period_s / dt_)))),
      max_steps_(static_cast<int>(std::ceil(sc_.time_limit_s / dt_))),
      route_path_(sc_.route.path()),
      ego_{sc_.ego.start_s_m, sc_.ego.start_speed_mps, 0.0},
      agents_(sc_.agents.size()),
      replaying_(episode.replay != nullptr) {
  res_.scenario = sc_.name;
  if (!draws_.speed_mps.empty()) {
    res_.agent_speed_mps = draws_.speed_mps.front();
    res_.meet_offset_s = draws_.meet_offset_s.front();
  }
  res_.min_speed_mps = ego_.v_mps;
  accel_trace_.reserve(static_cast<std::size_t>(max_steps_));
}

OrientedBox Episode::egoBox(double s) const {
  return boxOnPath(route_path_, s, sc_.ego.length_m, sc_.ego.width_m, 2.0);
}

OrientedBox Episode::agentBox(std::size_t k) const {
  const OccludedAgentSpec& a = sc_.agents[k];
  return boxOnPath(a.path, agents_[k].u_m, a.length_m, a.width_m, a.height_m);
}

double Episode::vehicleU(std::size_t k, double t) const {
  const ScriptedVehicle& v = sc_.vehicles[k];
  return std::min(v.start_u_m + v.speed_mps * t, v.path.length_m());
}

OrientedBox Episode::vehicleBox(std::size_t k, double t) const {
  const ScriptedVehicle& v = sc_.vehicles[k];
  return boxOnPath(v.path, vehicleU(k, t), v.length_m, v.width_m, v.height_m);
}

RunResult Episode::run() {
  int step = 0;
  for (; step < max_steps_ && !ended_; ++step) {
    const double t = step * dt_;
    if (step % steps_per_frame_ == 0 && frame(step, t)) {
      step = max_steps_;
      break;
    }
    releaseAgents(t);
    advanceEgo(t);
    moveAgents();
    checkEnd(t);
  }
  return finish(step);
}

bool Episode::frame(int step, double t) {
  ++frames_;
  const Position2d ego_xy = route_path_.pointAt(ego_.s_m);
  const double yaw = route_path_.headingAt(ego_.s_m);
  const Position3d sensor_m(ego_xy.x() + sc_.ego.sensor_forward_m * std::cos(yaw),
                            ego_xy.y() + sc_.ego.sensor_forward_m * std::sin(yaw),
                            sc_.ego.sensor_height_m);
  std::vector<std::size_t> active_ids;
  const WorldShapes shapes = frameShapes(t, active_ids);
  if (!replayFrame(shapes, sensor_m)) {
    planFrame(shapes, active_ids, sensor_m, ego_xy, yaw, t);
  }
  plan_t0_ = t;
  have_plan_ = true;
  risk_ms_sum_ += plan_.risk_ms;
  if (episode_.record != nullptr) {
    episode_.record->frames.push_back({ego_, plan_});
  }
  return settled(step, t);
}

WorldShapes Episode::frameShapes(double t, std::vector<std::size_t>& active_ids) const {
  WorldShapes shapes;
  for (const Occluder& o : sc_.occluders) {
    shapes.statics.push_back(o.prism);
  }
  for (std::size_t k = 0; k < sc_.vehicles.size(); ++k) {
    shapes.statics.push_back(toPrism(vehicleBox(k, t)));
  }
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    if (agents_[k].active) {
      shapes.agents.push_back(toPrism(agentBox(k)));
      active_ids.push_back(k);
    }
  }
  return shapes;
}

bool Episode::replayFrame(const WorldShapes& shapes, const Position3d& sensor_m) {
  if (!replaying_) {
    return false;
  }
  const auto fi = static_cast<std::size_t>(frames_ - 1);
  bool any_seen = false;
  for (const ConvexPrism& a : shapes.agents) {
    any_seen = any_seen ||
               agentInLineOfSight(a, shapes.statics, sensor_m.head<2>(), options_.sensing.range_m,
                                  options_.sensing.min_block_height_m);
  }
  if (!any_seen && fi < episode_.replay->frames.size() && episode_.replay->frames[fi].ego == ego_) {
    plan_ = episode_.replay->frames[fi].plan;
    return true;
  }
  replaying_ = false;
  return false;
}

void Episode::planFrame(const WorldShapes& shapes, const std::vector<std::size_t>& active_ids,
                        const Position3d& sensor_m, const Position2d& ego_xy, double yaw,
                        double t) {
  SensingResult sensed = sensor_.sense(shapes, sensor_m, ego_xy, yaw);
  for (std::size_t i = 0; i < active_ids.size(); ++i) {
    AgentState& as = agents_[active_ids[i]];
    if (sensed.agent_detected[i] && as.detect_t_s < 0.0) {
      as.detect_t_s = t;
      if (res_.first_detect_s < 0.0) {
        res_.first_detect_s = t;
      }
    }
  }
  FrameContext ctx;
  ctx.t_s = t;
  ctx.ego = ego_;
  ctx.ego_xy_m = ego_xy;
  ctx.ego_yaw_rad = yaw;
  ctx.grid = &sensed.grid;
  ctx.grid_vehicle = sensed.grid_vehicle.cells.empty() ? nullptr : &sensed.grid_vehicle;
  ctx.stop_s_m = stopLineHold();
  adoptPlan(planner_(ctx), t);
}

void Episode::adoptPlan(FramePlan fresh, double t) {
  ++computed_;
  if (fresh.usable || !have_plan_) {
    plan_ = std::move(fresh);
    return;
  }
  ++res_.plan_failures;
  // Keep following the previous plan from where it is now.
  plan_ = shiftedPlan(plan_, t - plan_t0_, fresh.risk_ms);
}

bool Episode::worldStatic(double t) const {
  bool world_static = true;
  for (const AgentState& as : agents_) {
    world_static = world_static && !as.active;
  }
  for (std::size_t k = 0; k < sc_.vehicles.size(); ++k) {
    world_static = world_static && (sc_.vehicles[k].speed_mps == 0.0 ||
                                    vehicleU(k, t) >= sc_.vehicles[k].path.length_m());
  }
  return world_static;
}

bool Episode::settled(int step, double t) {
  // A stopped ego in a world that no longer changes (no agents on the move, scripted traffic
  // stopped) gets the same input and so the same plan every frame: if it stayed put over the
  // last frame it stays put until the time limit.
  const bool world_static = worldStatic(t);
  if (world_static && prev_frame_static_ && !stopLineHold() && ego_.v_mps == 0.0 &&
      ego_.a_mps2 == 0.0 && ego_ == prev_frame_ego_ && episode_.record == nullptr) {
    scoreRest(step);
    return true;
  }
  prev_frame_static_ = world_static;
  prev_frame_ego_ = ego_;
  return false;
}

void Episode::scoreRest(int step) {
  // The rest of the run repeats this frame: stopped under the same plan.
  const double rest_s = (max_steps_ - step) * dt_;
  if (plan_.occlusion_binding && held_s_ + rest_s >= kFreezeS) {
    res_.frozen = true;
  }
  if (plan_.cluster_limited) {
    res_.limited_s += rest_s;
    res_.graded_s += plan_.cluster_graded ? rest_s : 0.0;
  }
  accel_trace_.resize(static_cast<std::size_t>(max_steps_), 0.0);  // a = 0 from here on
}

void Episode::releaseAgents(double t) {
  if (!draws_.agents_enabled) {
    return;
  }
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    if (!agents_[k].released && ego_.s_m >= sc_.agents[k].trigger_ego_s_m) {
      const ConflictZone& z = *prepared_.agent_zones[k];
      agents_[k].released = true;
      agents_[k].active = true;
      agents_[k].v_mps = draws_.speed_mps[k];
      agents_[k].v_target_mps = draws_.speed_mps[k];
      // "Would meet the ego": the time the ego's current plan needs to the zone's middle.
      const double t_ego = timeToCover(plan_.t_s, plan_.v_mps, t - plan_t0_, z.sMid_m() - ego_.s_m,
                                       so_.min_timing_speed_mps);
      agents_[k].u_m = releaseArcLength(z, t_ego, draws_.speed_mps[k], draws_.meet_offset_s[k]);
      if (res_.release_time_s < 0.0) {
        res_.release_time_s = t;
      }
    }
  }
}

EgoCommand Episode::command(double t) const {
  double v_plan = 0.0;
  double a_plan = 0.0;
  samplePlan(plan_, t - plan_t0_ + dt_, v_plan, a_plan);
  EgoCommand cmd{a_plan + lim_.speed_gain_per_s * (v_plan - ego_.v_mps), lim_.tracking_jerk_mps3};
  ReactionMerge merge;
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    const AgentState& as = agents_[k];
    if (!as.active || as.detect_t_s < 0.0 || t < as.detect_t_s + options_.reactive.delay_s) {
      continue;
    }
    merge.add(reactiveCommand(*prepared_.agent_zones[k], as.u_m, as.v_mps, ego_, options_.reactive,
                              lim_, dt_));
  }
  for (std::size_t k = 0; k < sc_.vehicles.size(); ++k) {
    if (!prepared_.vehicle_zones[k] || sc_.vehicles[k].speed_mps <= 0.0) {
      continue;
    }
    merge.add(reactiveCommand(*prepared_.vehicle_zones[k], vehicleU(k, t),
                              sc_.vehicles[k].speed_mps, ego_, options_.reactive, lim_, dt_));
  }
  if (merge.reacting) {
    cmd.a_mps2 = std::isfinite(merge.a_brake_mps2) ? std::min(cmd.a_mps2, merge.a_brake_mps2)
                                                   : lim_.max_accel_mps2;
    cmd.jerk_mps3 = lim_.emergency_jerk_mps3;
  }
  return cmd;
}

void Episode::advanceEgo(double t) {
  const EgoCommand cmd = command(t);
  ego_ =
      stepEgo(ego_, cmd.a_mps2, cmd.jerk_mps3, lim_.emergency_decel_mps2, lim_.max_accel_mps2, dt_);
  accel_trace_.push_back(ego_.a_mps2);
  serveStopLine();
  if (ego_.v_mps < kStoppedMps && plan_.occlusion_binding) {
    held_s_ += dt_;
    res_.frozen = res_.frozen || held_s_ >= kFreezeS - 1e-9;
  } else {
    held_s_ = 0.0;
  }
  if (plan_.cluster_limited) {
    res_.limited_s += dt_;
    res_.graded_s += plan_.cluster_graded ? dt_ : 0.0;
  }
  res_.max_decel_mps2 = std::max(res_.max_decel_mps2, -ego_.a_mps2);
  res_.min_speed_mps = std::min(res_.min_speed_mps, ego_.v_mps);
  if (episode_.keep_trace) {
    res_.trace_s_m.push_back(ego_.s_m);
    res_.trace_v_mps.push_back(ego_.v_mps);
    res_.trace_a_mps2.push_back(ego_.a_mps2);
  }
}

std::optional<double> Episode::stopLineHold() const {
  if (!sc_.ego.stop_line_s_m || stop_line_served_) {
    return std::nullopt;
  }
  // The front aims half the reach before the line: a stop a few centimetres long still counts.
  return *sc_.ego.stop_line_s_m - 0.5 * sc_.ego.length_m - 0.5 * kStopLineReachM;
}

void Episode::serveStopLine() {
  if (!sc_.ego.stop_line_s_m || stop_line_served_) {
    return;
  }
  const double front_m = ego_.s_m + 0.5 * sc_.ego.length_m;
  const double line_m = *sc_.ego.stop_line_s_m;
  if (ego_.v_mps < kStoppedMps && front_m >= line_m - kStopLineReachM) {
    stop_line_stood_s_ += dt_;
  } else {
    stop_line_stood_s_ = 0.0;
  }
  stop_line_served_ = stop_line_stood_s_ >= sc_.ego.stop_dwell_s - 1e-9 || front_m > line_m;
}

void Episode::moveAgents() {
  // Agents: constant speed along their path; they only avoid running into the ego from
  // behind (same direction of travel), never yield at a crossing.
  const Position2d ego_xy = route_path_.pointAt(ego_.s_m);
  const double ego_yaw = route_path_.headingAt(ego_.s_m);
  for (std::size_t k = 0; k < agents_.size(); ++k) {
    AgentState& as = agents_[k];
    if (!as.active) {
      continue;
    }
    const Polyline& path = sc_.agents[k].path;
    const FrenetPoint fp = path.project(ego_xy);
    const double gap = fp.s_m - as.u_m - 0.5 * (sc_.agents[k].length_m + sc_.ego.length_m);
    // Within 60 deg: also an ego finishing a turn into the agent's lane (a merge).
    const bool same_dir = std::cos(ego_yaw - path.headingAt(fp.s_m)) > 0.5;
    if (same_dir && std::abs(fp.d_m) < 2.0 && gap > -1.0 && gap < 2.0 + 1.5 * as.v_mps) {
      as.v_mps = std::max(std::min(ego_.v_mps, as.v_mps), as.v_mps - 6.0 * dt_);
    } else if (as.v_mps < as.v_target_mps) {
      as.v_mps = std::min(as.v_target_mps, as.v_mps + 2.0 * dt_);
    }
    as.u_m += as.v_mps * dt_;
    if (as.u_m >= path.length_m()) {
      as.active = false;
    }
  }
}

void Episode::checkEnd(double t) {
  // Collisions (ego box against agents and scripted vehicles).
  const OrientedBox eb = egoBox(ego_.s_m);
  for (std::size_t k = 0; k < agents_.size() && !res_.collided; ++k) {
    if (agents_[k].active && boxesOverlap(eb, agentBox(k))) {
      res_.collided = true;
    }
  }
  for (std::size_t k = 0; k < sc_.vehicles.size() && !res_.collided; ++k) {
    if (boxesOverlap(eb, vehicleBox(k, t + dt_))) {
      res_.collided = true;
    }
  }
  if (res_.collided) {
    ended_ = true;
  } else if (ego_.s_m >= sc_.ego.goal_s_m) {
    res_.through = true;
    res_.through_time_s = t + dt_;
    ended_ = true;
  }
}

RunResult Episode::finish(int step) {
  res_.duration_s = std::min(step, max_steps_) * dt_;
  res_.timed_out = !res_.collided && !res_.through;
  res_.frames = frames_;
  res_.computed_frames = computed_;
  res_.risk_time_ms = frames_ > 0 ? risk_ms_sum_ / frames_ : 0.0;
  res_.discomfort = discomfortPiecewiseConstant(accel_trace_, dt_, 4.0);
  return std::move(res_);
}

}  // namespace

RunResult runEpisode(const PreparedScenario& prepared, const EvalOptions& options,
                     const FramePlanner& planner, const RunDraws& draws, Sensor& sensor,
                     const EpisodeOptions& episode) {
  return Episode(prepared, options, planner, draws, sensor, episode).run();
}

}  // namespace srq::eval
