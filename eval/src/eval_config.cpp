#include "srq/eval/eval_config.hpp"

#include "srq/base/errors.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_planning.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::eval {
namespace {

template <typename T>
void validate(const config::Section& sec, const T& opts) {
  std::string why;
  if (!opts.IsValid(&why)) {
    throw ConfigError(sec.file() + ": " + why);
  }
}

void readSim(config::Section& s, SimOptions& o) {
  s.get("step_s", o.step_s);
  s.get("replan_period_s", o.replan_period_s);
  s.get("min_timing_speed_mps", o.min_timing_speed_mps);
  s.finish();
  validate(s, o);
}

void readEgo(config::Section& s, EgoLimits& o) {
  s.get("max_accel_mps2", o.max_accel_mps2);
  s.get("emergency_decel_mps2", o.emergency_decel_mps2);
  s.get("tracking_jerk_mps3", o.tracking_jerk_mps3);
  s.get("emergency_jerk_mps3", o.emergency_jerk_mps3);
  s.get("speed_gain_per_s", o.speed_gain_per_s);
  s.finish();
  validate(s, o);
}

void readReactive(config::Section& s, ReactiveOptions& o) {
  s.get("delay_s", o.delay_s);
  s.get("time_margin_s", o.time_margin_s);
  s.get("stop_margin_m", o.stop_margin_m);
  s.finish();
  validate(s, o);
}

void readSensing(config::Section& s, SensingOptions& o) {
  if (s.has("mode")) {
    const auto m = s.require<std::string>("mode");
    if (m == "fast") {
      o.mode = SensingMode::kFast;
    } else if (m == "lidar") {
      o.mode = SensingMode::kLidar;
    } else {
      s.fail("mode", "must be fast or lidar");
    }
  }
  s.get("grid_size_m", o.grid_size_m);
  s.get("resolution_m", o.resolution_m);
  s.get("range_m", o.range_m);
  s.get("min_block_height_m", o.min_block_height_m);
  config::Section l = s.child("lidar");
  l.get("channels", o.lidar.channels);
  l.get("min_elevation_deg", o.lidar.min_elevation_deg);
  l.get("max_elevation_deg", o.lidar.max_elevation_deg);
  l.get("azimuth_step_deg", o.lidar.azimuth_step_deg);
  l.get("max_range_m", o.lidar.max_range_m);
  l.get("min_hits_to_detect", o.lidar.min_hits_to_detect);
  l.finish();
  s.finish();
  validate(s, o);
}

void readMethodSections(config::Section& sec, MethodOptions& m) {
  {
    config::Section r = sec.child("risk");
    config::readRiskOptions(r, m.risk);
  }
  {
    config::Section p = sec.child("planning");
    config::readPlanningOptions(p, m.limits, m.planner);
  }
}

}  // namespace

EvalConfig readEvalConfig(config::Section& root) {
  EvalConfig cfg;
  cfg.source = root.file();
  {
    config::Section s = root.child("sim");
    readSim(s, cfg.eval.sim);
  }
  {
    config::Section s = root.child("ego");
    readEgo(s, cfg.eval.ego);
  }
  {
    config::Section s = root.child("reactive");
    readReactive(s, cfg.eval.reactive);
  }
  {
    config::Section s = root.child("sensing");
    readSensing(s, cfg.eval.sensing);
  }
  {
    config::Section s = root.child("mapping");
    config::readMappingOptions(s, cfg.mapping);
  }
  // Shared risk and planning sections, then each method's overrides on a copy.
  MethodOptions shared;
  readMethodSections(root, shared);
  config::Section methods = root.child("methods");
  for (Method m : allMethods()) {
    cfg.method(m) = shared;
    config::Section ms = methods.child(std::string(toString(m)));
    readMethodSections(ms, cfg.method(m));
    ms.finish();
  }
  {
    // proposed-memory: proposed (its thresholds included) with the occlusion memory on.
    MethodOptions& pm = cfg.method(Method::kProposedMemory);
    pm = cfg.method(Method::kProposed);
    pm.risk.memory.enabled = true;
    config::Section ms = methods.child(std::string(toString(Method::kProposedMemory)));
    readMethodSections(ms, pm);
    ms.finish();
  }
  methods.finish();
  root.finish();
  return cfg;
}

EvalConfig loadEvalConfig(const std::string& file) {
  config::Section root = config::Section::fromFile(file);
  return readEvalConfig(root);
}

}  // namespace srq::eval
