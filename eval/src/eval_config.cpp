#include "srq/eval/eval_config.hpp"

#include "srq/base/errors.hpp"
#include "srq/services/config_mapping.hpp"
#include "srq/services/config_planning.hpp"
#include "srq/services/config_risk.hpp"
#include "srq/services/yaml_section.hpp"

namespace srq::eval {
namespace {

/// Reads the section `key` of `root` into `opts` with read(section, opts), then rejects unknown
/// keys and out-of-range values ("<file>: <field> <message>").
template <typename T>
void readSection(config::Section& root, const char* key, T& opts,
                 void (*read)(config::Section&, T&)) {
  config::Section sec = root.child(key);
  read(sec, opts);
  sec.finish();
  std::string why;
  if (!opts.IsValid(&why)) {
    throw ConfigError(sec.file() + ": " + why);
  }
}

void readSim(config::Section& s, SimOptions& o) {
  s.get("step_s", o.step_s);
  s.get("replan_period_s", o.replan_period_s);
  s.get("min_timing_speed_mps", o.min_timing_speed_mps);
}

void readEgo(config::Section& s, EgoLimits& o) {
  s.get("max_accel_mps2", o.max_accel_mps2);
  s.get("emergency_decel_mps2", o.emergency_decel_mps2);
  s.get("tracking_jerk_mps3", o.tracking_jerk_mps3);
  s.get("emergency_jerk_mps3", o.emergency_jerk_mps3);
  s.get("speed_gain_per_s", o.speed_gain_per_s);
}

void readReactive(config::Section& s, ReactiveOptions& o) {
  s.get("delay_s", o.delay_s);
  s.get("time_margin_s", o.time_margin_s);
  s.get("stop_margin_m", o.stop_margin_m);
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
  readSection(root, "sim", cfg.eval.sim, readSim);
  readSection(root, "ego", cfg.eval.ego, readEgo);
  readSection(root, "reactive", cfg.eval.reactive, readReactive);
  readSection(root, "sensing", cfg.eval.sensing, readSensing);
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
