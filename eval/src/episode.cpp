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

RunResult runEpisode(const PreparedScenario& prepared, const EvalOptions& options,
                     const FramePlanner& planner, const RunDraws& draws, Sensor& sensor,
                     const EpisodeOptions& episode) {
  const Scenario& sc = prepared.scenario;
  const SimOptions& so = options.sim;
  const EgoLimits& lim = options.ego;
  const double dt = so.step_s;
  const int steps_per_frame = std::max(1, static_cast<int>(std::lround(so.replan_period_s / dt)));
  const int max_steps = static_cast<int>(std::ceil(sc.time_limit_s / dt));
  const Polyline& route_path = sc.route.path();

  RunResult res;
  res.scenario = sc.name;
  if (!draws.speed_mps.empty()) {
    res.agent_speed_mps = draws.speed_mps.front();
    res.meet_offset_s = draws.meet_offset_s.front();
  }

  EgoKinematics ego{sc.ego.start_s_m, sc.ego.start_speed_mps, 0.0};
  res.min_speed_mps = ego.v_mps;
  std::vector<AgentState> agents(sc.agents.size());
  std::vector<double> vehicle_detect_t(sc.vehicles.size(), -1.0);
  FramePlan plan;
  double plan_t0 = 0.0;
  bool have_plan = false;
  bool replaying = episode.replay != nullptr;
  double risk_ms_sum = 0.0;
  int frames = 0;
  int computed = 0;
  std::vector<double> accel_trace;  // realised acceleration of every step (discomfort score)
  accel_trace.reserve(static_cast<std::size_t>(max_steps));
  // Fixed point detection (a frozen ego in a static world stays frozen).
  EgoKinematics prev_frame_ego{-1.0, -1.0, -1.0};
  bool prev_frame_static = false;
  bool ended = false;
  // Freeze (paper V-B): stood still while an occlusion limit holds the ego, for >= 5 s.
  constexpr double kStoppedMps = 0.1;
  constexpr double kFreezeS = 5.0;
  double held_s = 0.0;

  auto egoBox = [&](double s) {
    return boxOnPath(route_path, s, sc.ego.length_m, sc.ego.width_m, 2.0);
  };
  auto agentBox = [&](std::size_t k) {
    const OccludedAgentSpec& a = sc.agents[k];
    return boxOnPath(a.path, agents[k].u_m, a.length_m, a.width_m, a.height_m);
  };
  auto vehicleU = [&](std::size_t k, double t) {
    const ScriptedVehicle& v = sc.vehicles[k];
    return std::min(v.start_u_m + v.speed_mps * t, v.path.length_m());
  };
  auto vehicleBox = [&](std::size_t k, double t) {
    const ScriptedVehicle& v = sc.vehicles[k];
    return boxOnPath(v.path, vehicleU(k, t), v.length_m, v.width_m, v.height_m);
  };

  int step = 0;
  for (; step < max_steps && !ended; ++step) {
    const double t = step * dt;
    if (step % steps_per_frame == 0) {
      ++frames;
      const Position2d ego_xy = route_path.pointAt(ego.s_m);
      const double yaw = route_path.headingAt(ego.s_m);
      const Position3d sensor_m(ego_xy.x() + sc.ego.sensor_forward_m * std::cos(yaw),
                                ego_xy.y() + sc.ego.sensor_forward_m * std::sin(yaw),
                                sc.ego.sensor_height_m);
      WorldShapes shapes;
      for (const Occluder& o : sc.occluders) {
        shapes.statics.push_back(o.prism);
      }
      for (std::size_t k = 0; k < sc.vehicles.size(); ++k) {
        shapes.statics.push_back(toPrism(vehicleBox(k, t)));
      }
      std::vector<std::size_t> active_ids;
      for (std::size_t k = 0; k < agents.size(); ++k) {
        if (agents[k].active) {
          shapes.agents.push_back(toPrism(agentBox(k)));
          active_ids.push_back(k);
        }
      }
      // Replay while the run is indistinguishable from the agent-free run.
      bool replayed = false;
      if (replaying) {
        const auto fi = static_cast<std::size_t>(frames - 1);
        bool any_seen = false;
        for (const ConvexPrism& a : shapes.agents) {
          any_seen = any_seen || agentInLineOfSight(a, shapes.statics, sensor_m.head<2>(),
                                                    options.sensing.range_m,
                                                    options.sensing.min_block_height_m);
        }
        if (!any_seen && fi < episode.replay->frames.size() &&
            episode.replay->frames[fi].ego == ego) {
          plan = episode.replay->frames[fi].plan;
          replayed = true;
        } else {
          replaying = false;
        }
      }
      if (!replayed) {
        SensingResult sensed = sensor.sense(shapes, sensor_m, ego_xy, yaw);
        for (std::size_t i = 0; i < active_ids.size(); ++i) {
          AgentState& as = agents[active_ids[i]];
          if (sensed.agent_detected[i] && as.detect_t_s < 0.0) {
            as.detect_t_s = t;
            if (res.first_detect_s < 0.0) {
              res.first_detect_s = t;
            }
          }
        }
        FrameContext ctx;
        ctx.t_s = t;
        ctx.ego = ego;
        ctx.ego_xy_m = ego_xy;
        ctx.ego_yaw_rad = yaw;
        ctx.grid = &sensed.grid;
        ctx.grid_vehicle = sensed.grid_vehicle.cells.empty() ? nullptr : &sensed.grid_vehicle;
        FramePlan fresh = planner(ctx);
        ++computed;
        if (fresh.usable || !have_plan) {
          plan = std::move(fresh);
        } else {
          ++res.plan_failures;
          plan.risk_ms = fresh.risk_ms;
          // Keep following the previous plan from where it is now.
          const double shift = t - plan_t0;
          FramePlan kept;
          for (std::size_t k = 0; k < plan.t_s.size(); ++k) {
            if (plan.t_s[k] >= shift) {
              kept.t_s.push_back(plan.t_s[k] - shift);
              kept.v_mps.push_back(plan.v_mps[k]);
              kept.a_mps2.push_back(plan.a_mps2[k]);
            }
          }
          kept.risk_ms = fresh.risk_ms;
          plan = std::move(kept);
        }
      }
      plan_t0 = t;
      have_plan = true;
      risk_ms_sum += plan.risk_ms;
      if (episode.record != nullptr) {
        episode.record->frames.push_back({ego, plan});
      }
      // A stopped ego in a world that no longer changes (no agents on the move, scripted traffic
      // stopped) gets the same input and so the same plan every frame: if it stayed put over the
      // last frame it stays put until the time limit.
      bool world_static = true;
      for (const AgentState& as : agents) {
        world_static = world_static && !as.active;
      }
      for (std::size_t k = 0; k < sc.vehicles.size(); ++k) {
        world_static = world_static && (sc.vehicles[k].speed_mps == 0.0 ||
                                        vehicleU(k, t) >= sc.vehicles[k].path.length_m());
      }
      if (world_static && prev_frame_static && ego.v_mps == 0.0 && ego.a_mps2 == 0.0 &&
          ego == prev_frame_ego && episode.record == nullptr) {
        // The rest of the run repeats this frame: stopped under the same plan.
        const double rest_s = (max_steps - step) * dt;
        if (plan.occlusion_binding && held_s + rest_s >= kFreezeS) {
          res.frozen = true;
        }
        if (plan.cluster_limited) {
          res.limited_s += rest_s;
          res.graded_s += plan.cluster_graded ? rest_s : 0.0;
        }
        accel_trace.resize(static_cast<std::size_t>(max_steps), 0.0);  // a = 0 from here on
        step = max_steps;
        break;
      }
      prev_frame_static = world_static;
      prev_frame_ego = ego;
    }

    // Release occluded agents when the ego passes their trigger (paper V timing).
    if (draws.agents_enabled) {
      for (std::size_t k = 0; k < agents.size(); ++k) {
        if (!agents[k].released && ego.s_m >= sc.agents[k].trigger_ego_s_m) {
          const ConflictZone& z = *prepared.agent_zones[k];
          agents[k].released = true;
          agents[k].active = true;
          agents[k].v_mps = draws.speed_mps[k];
          agents[k].v_target_mps = draws.speed_mps[k];
          // "Would meet the ego": the time the ego's current plan needs to the zone's middle.
          const double t_ego = timeToCover(plan.t_s, plan.v_mps, t - plan_t0, z.sMid_m() - ego.s_m,
                                           so.min_timing_speed_mps);
          agents[k].u_m = releaseArcLength(z, t_ego, draws.speed_mps[k], draws.meet_offset_s[k]);
          if (res.release_time_s < 0.0) {
            res.release_time_s = t;
          }
        }
      }
    }

    // Method's plan, then the shared reactive layer.
    double v_plan = 0.0;
    double a_plan = 0.0;
    samplePlan(plan, t - plan_t0 + dt, v_plan, a_plan);
    double a_cmd = a_plan + lim.speed_gain_per_s * (v_plan - ego.v_mps);
    double jerk = lim.tracking_jerk_mps3;
    bool reacting = false;
    // Strongest brake or hold asked for (+inf: none); a brake for one agent wins over clearing.
    double a_brake = std::numeric_limits<double>::infinity();
    auto apply = [&](const Reaction& rc) {
      if (!rc.active) {
        return;
      }
      reacting = true;
      if (!rc.go) {
        a_brake = std::min(a_brake, rc.a_mps2);
      }
    };
    for (std::size_t k = 0; k < agents.size(); ++k) {
      const AgentState& as = agents[k];
      if (!as.active || as.detect_t_s < 0.0 || t < as.detect_t_s + options.reactive.delay_s) {
        continue;
      }
      apply(reactiveCommand(*prepared.agent_zones[k], as.u_m, as.v_mps, ego, options.reactive, lim,
                            dt));
    }
    for (std::size_t k = 0; k < sc.vehicles.size(); ++k) {
      if (!prepared.vehicle_zones[k] || sc.vehicles[k].speed_mps <= 0.0) {
        continue;
      }
      apply(reactiveCommand(*prepared.vehicle_zones[k], vehicleU(k, t), sc.vehicles[k].speed_mps,
                            ego, options.reactive, lim, dt));
    }
    if (reacting) {
      a_cmd = std::isfinite(a_brake) ? std::min(a_cmd, a_brake) : lim.max_accel_mps2;
      jerk = lim.emergency_jerk_mps3;
    }
    ego = stepEgo(ego, a_cmd, jerk, lim.emergency_decel_mps2, lim.max_accel_mps2, dt);
    accel_trace.push_back(ego.a_mps2);
    if (ego.v_mps < kStoppedMps && plan.occlusion_binding) {
      held_s += dt;
      res.frozen = res.frozen || held_s >= kFreezeS - 1e-9;
    } else {
      held_s = 0.0;
    }
    if (plan.cluster_limited) {
      res.limited_s += dt;
      res.graded_s += plan.cluster_graded ? dt : 0.0;
    }
    res.max_decel_mps2 = std::max(res.max_decel_mps2, -ego.a_mps2);
    res.min_speed_mps = std::min(res.min_speed_mps, ego.v_mps);
    if (episode.keep_trace) {
      res.trace_s_m.push_back(ego.s_m);
      res.trace_v_mps.push_back(ego.v_mps);
      res.trace_a_mps2.push_back(ego.a_mps2);
    }

    // Agents: constant speed along their path; they only avoid running into the ego from
    // behind (same direction of travel), never yield at a crossing.
    const Position2d ego_xy = route_path.pointAt(ego.s_m);
    const double ego_yaw = route_path.headingAt(ego.s_m);
    for (std::size_t k = 0; k < agents.size(); ++k) {
      AgentState& as = agents[k];
      if (!as.active) {
        continue;
      }
      const Polyline& path = sc.agents[k].path;
      const FrenetPoint fp = path.project(ego_xy);
      const double gap = fp.s_m - as.u_m - 0.5 * (sc.agents[k].length_m + sc.ego.length_m);
      // Within 60 deg: also an ego finishing a turn into the agent's lane (a merge).
      const bool same_dir = std::cos(ego_yaw - path.headingAt(fp.s_m)) > 0.5;
      if (same_dir && std::abs(fp.d_m) < 2.0 && gap > -1.0 && gap < 2.0 + 1.5 * as.v_mps) {
        as.v_mps = std::max(std::min(ego.v_mps, as.v_mps), as.v_mps - 6.0 * dt);
      } else if (as.v_mps < as.v_target_mps) {
        as.v_mps = std::min(as.v_target_mps, as.v_mps + 2.0 * dt);
      }
      as.u_m += as.v_mps * dt;
      if (as.u_m >= path.length_m()) {
        as.active = false;
      }
    }

    // Collisions (ego box against agents and scripted vehicles).
    const OrientedBox eb = egoBox(ego.s_m);
    for (std::size_t k = 0; k < agents.size() && !res.collided; ++k) {
      if (agents[k].active && boxesOverlap(eb, agentBox(k))) {
        res.collided = true;
      }
    }
    for (std::size_t k = 0; k < sc.vehicles.size() && !res.collided; ++k) {
      if (boxesOverlap(eb, vehicleBox(k, t + dt))) {
        res.collided = true;
      }
    }
    if (res.collided) {
      ended = true;
    } else if (ego.s_m >= sc.ego.goal_s_m) {
      res.through = true;
      res.through_time_s = t + dt;
      ended = true;
    }
  }
  res.duration_s = std::min(step, max_steps) * dt;
  res.timed_out = !res.collided && !res.through;
  res.frames = frames;
  res.computed_frames = computed;
  res.risk_time_ms = frames > 0 ? risk_ms_sum / frames : 0.0;
  res.discomfort = discomfortPiecewiseConstant(accel_trace, dt, 4.0);
  return res;
}

}  // namespace srq::eval
